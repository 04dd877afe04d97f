"""Atomic, self-describing checkpoints of a run (NumPy ``.npz``).

A checkpoint is a mapping of names to NumPy arrays, Python scalars (``int``, ``float``,
``bool``, ``str``, ``None``), nested mappings and lists of these. Everything is stored
bit-exactly: arrays keep their dtype and shape, floats are stored as ``float64`` 0-d arrays,
and the type of every entry is recorded so :func:`load_checkpoint` returns the same Python
types. A JSON header (``__meta__``) holds the format version, the package version, the
creation time and the type tags; no pickles are written or read.

Writes are atomic (:func:`monolayer.io.atomic.atomic_write`: a temporary file in the same
directory, flushed and ``fsync``-ed, then moved over the old checkpoint with
:func:`os.replace`). A crash at any moment leaves either the old or the new complete
checkpoint, never a partial one. ``atomic_write`` and ``make_temp`` are re-exported here for
older imports.

:class:`CheckpointSchedule` decides when to write: every ``N`` steps or every ``M`` seconds
of wall-clock time, whichever comes first.
"""

from __future__ import annotations

import datetime as _dt
import json
import time
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from monolayer._version import __version__
from monolayer.io.atomic import atomic_write, make_temp

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "CheckpointError",
    "CheckpointSchedule",
    "save_checkpoint",
    "load_checkpoint",
    "atomic_write",
    "make_temp",
]

#: Format name stored in every checkpoint header.
FORMAT = "monolayer-checkpoint"
#: Format version; :func:`load_checkpoint` refuses newer major versions.
FORMAT_VERSION = 1

_META = "__meta__"
_SEP = "/"


class CheckpointError(RuntimeError):
    """A checkpoint could not be written or read (the message names the file and cause)."""


# --- flattening -------------------------------------------------------------------------------
def _flatten(value: Any, key: str, arrays: dict[str, np.ndarray], types: dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        names = []
        for k, v in value.items():
            if not isinstance(k, str) or _SEP in k or not k:
                raise CheckpointError(
                    f"checkpoint keys must be non-empty strings without "
                    f"{_SEP!r}, got {k!r} in {key or 'state'!r}"
                )
            names.append(k)
            _flatten(v, f"{key}{_SEP}{k}" if key else k, arrays, types)
        types[key] = {"dict": names}
    elif isinstance(value, list | tuple):
        kind = "list" if isinstance(value, list) else "tuple"
        for i, v in enumerate(value):
            _flatten(v, f"{key}{_SEP}{i}", arrays, types)
        types[key] = {kind: len(value)}
    elif value is None:
        types[key] = "none"
    elif isinstance(value, bool | np.bool_):
        arrays[key] = np.array(bool(value))
        types[key] = "bool"
    elif isinstance(value, int | np.integer) and not isinstance(value, bool):
        arrays[key] = np.array(int(value), dtype=np.int64)
        types[key] = "int"
    elif isinstance(value, float | np.floating):
        arrays[key] = np.array(value, dtype=np.float64 if isinstance(value, float) else None)
        types[key] = "float"
    elif isinstance(value, str):
        arrays[key] = np.array(value)
        types[key] = "str"
    elif isinstance(value, np.ndarray):
        if value.dtype.kind == "O":
            raise CheckpointError(f"checkpoint entry {key!r} is an object array")
        arrays[key] = value
        types[key] = "array"
    else:
        raise CheckpointError(
            f"checkpoint entry {key!r} has unsupported type {type(value).__name__}"
        )


def _unflatten(key: str, arrays: Mapping[str, np.ndarray], types: Mapping[str, Any]) -> Any:
    tag = types[key]
    if isinstance(tag, dict):
        ((kind, spec),) = tag.items()
        if kind == "dict":
            return {k: _unflatten(f"{key}{_SEP}{k}" if key else k, arrays, types) for k in spec}
        items = [_unflatten(f"{key}{_SEP}{i}", arrays, types) for i in range(spec)]
        return items if kind == "list" else tuple(items)
    if tag == "none":
        return None
    arr = arrays[key]
    if tag == "bool":
        return bool(arr)
    if tag == "int":
        return int(arr)
    if tag == "float":
        return float(arr) if arr.dtype == np.float64 else arr[()]
    if tag == "str":
        return str(arr)
    return arr


# --- public API -------------------------------------------------------------------------------
def save_checkpoint(
    path: str | Path, state: Mapping[str, Any], metadata: Mapping[str, Any] | None = None
) -> Path:
    """Write ``state`` to ``path`` atomically (temp file, fsync, :func:`os.replace`).

    Parameters
    ----------
    path : str or Path
        Checkpoint file (``.npz``).
    state : mapping
        Names to arrays, scalars, strings, ``None``, nested mappings or lists of these.
    metadata : mapping, optional
        JSON-serialisable extra header entries (e.g. the run configuration).

    Returns
    -------
    Path
        The checkpoint path.

    Raises
    ------
    CheckpointError
        If an entry cannot be stored exactly, or the file cannot be written (the previous
        checkpoint, if any, is then left intact).
    """
    arrays: dict[str, np.ndarray] = {}
    types: dict[str, Any] = {}
    _flatten(dict(state), "", arrays, types)
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "monolayer_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "types": types,
        "metadata": dict(metadata or {}),
    }
    try:
        header = json.dumps(meta)
    except TypeError as exc:
        raise CheckpointError(f"checkpoint metadata is not JSON-serialisable: {exc}") from None
    payload = {f"d{_SEP}{k}": v for k, v in arrays.items()}
    payload[_META] = np.array(header)

    try:
        return atomic_write(path, lambda fh: np.savez(fh, allow_pickle=False, **payload))
    except OSError as exc:
        raise CheckpointError(f"cannot write checkpoint {str(path)!r}: {exc}") from exc


def load_checkpoint(path: str | Path, with_metadata: bool = False) -> Any:
    """Read a checkpoint written by :func:`save_checkpoint`.

    Parameters
    ----------
    path : str or Path
        Checkpoint file.
    with_metadata : bool
        Also return the header (format and package version, creation time, ``metadata``).

    Returns
    -------
    dict or (dict, dict)
        The state, with the same Python types and bit-identical arrays; and the header if
        ``with_metadata``.

    Raises
    ------
    CheckpointError
        If the file is missing, truncated, not a checkpoint, or of a newer format.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {str(path)!r}")
    with open(path, "rb") as fh:
        magic = fh.read(4)
    if magic != b"PK\x03\x04":  # every .npz is a zip archive
        what = "empty" if not magic else "not an .npz archive"
        raise CheckpointError(f"checkpoint {str(path)!r} is unreadable ({what})")
    try:
        # the file is opened here so that it is closed even when the archive is truncated
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:
            if not hasattr(data, "files") or _META not in data.files:
                raise CheckpointError(f"{str(path)!r} is not a monolayer checkpoint (no header)")
            meta = json.loads(str(data[_META]))
            arrays = {name[2:]: data[name] for name in data.files if name.startswith(f"d{_SEP}")}
    except CheckpointError:
        raise
    except ValueError as exc:
        # never suggest allow_pickle: a checkpoint holds no Python objects
        what = "holds Python objects" if "pickle" in str(exc) else f"is unreadable ({exc})"
        raise CheckpointError(f"{str(path)!r} is not a monolayer checkpoint: it {what}") from None
    except (OSError, zipfile.BadZipFile, EOFError, KeyError) as exc:
        raise CheckpointError(f"checkpoint {str(path)!r} is unreadable: {exc}") from None
    if not isinstance(meta, dict):
        raise CheckpointError(f"{str(path)!r} is not a monolayer checkpoint (bad header)")
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"{str(path)!r} is not a monolayer checkpoint")
    if int(meta.get("format_version", 0)) > FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint {str(path)!r} has format version {meta['format_version']}, newer "
            f"than this monolayer ({FORMAT_VERSION}); upgrade the package"
        )
    try:
        state = _unflatten("", arrays, meta["types"])
    except KeyError as exc:
        raise CheckpointError(f"checkpoint {str(path)!r} is incomplete: missing {exc}") from None
    if with_metadata:
        header = {k: v for k, v in meta.items() if k != "types"}
        return state, header
    return state


class CheckpointSchedule:
    """Decide when to checkpoint: every ``every_steps`` steps or ``every_seconds`` wall time.

    Either criterion may be ``None`` (off). The wall-clock interval is measured from the
    construction (or the last :meth:`mark`), with ``clock`` (``time.monotonic``) so tests
    can inject a fake clock.

    Parameters
    ----------
    every_steps : int, optional
        Checkpoint when ``step`` is a multiple of this (``step >= 1``).
    every_seconds : float, optional
        Checkpoint when this much wall time has passed since the last checkpoint.
    clock : callable
        Returns the current time in seconds.

    Notes
    -----
    Called as ``schedule(sim)`` it reads ``sim.n_steps`` and, when due, marks itself, so it
    can be used as a :mod:`monolayer.freeboundary.schedules` schedule.
    """

    def __init__(
        self,
        every_steps: int | None = None,
        every_seconds: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if every_steps is not None and (int(every_steps) != every_steps or every_steps < 1):
            raise ValueError(f"every_steps must be an integer >= 1, got {every_steps!r}")
        if every_seconds is not None and not every_seconds > 0:
            raise ValueError(f"every_seconds must be > 0, got {every_seconds!r}")
        self.every_steps = None if every_steps is None else int(every_steps)
        self.every_seconds = None if every_seconds is None else float(every_seconds)
        self.clock = clock
        self._last_time = clock()
        self._last_step: int | None = None

    def due(self, step: int) -> bool:
        """Whether a checkpoint is due after accepted step number ``step``."""
        if step == self._last_step:
            return False
        if self.every_steps is not None and step >= 1 and step % self.every_steps == 0:
            return True
        return (
            self.every_seconds is not None and self.clock() - self._last_time >= self.every_seconds
        )

    def mark(self, step: int) -> None:
        """Record that a checkpoint was written after step ``step``."""
        self._last_step = int(step)
        self._last_time = self.clock()

    def __call__(self, sim: Any) -> bool:
        step = int(sim.n_steps)
        if self.due(step):
            self.mark(step)
            return True
        return False

    def __repr__(self) -> str:
        return (
            f"CheckpointSchedule(every_steps={self.every_steps}, "
            f"every_seconds={self.every_seconds})"
        )
