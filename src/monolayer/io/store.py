"""A directory of result files keyed by a hash of the inputs that produced them.

Both the sweep records (:class:`monolayer.sweep.store.ResultStore`, one JSON file per job)
and the figure run cache (:class:`monolayer.figures.cache.RunCache`, one NetCDF file per
run) are a :class:`HashStore`: the key is a hex digest of everything that determines a
result (:func:`content_key`), the file is ``ROOT/KEY{suffix}`` (or
``ROOT/KE/KEY{suffix}`` with ``fanout=2``, which keeps directories small), every write is
atomic (:func:`monolayer.io.atomic.atomic_path`), and a missing, foreign or damaged file
reads as "not there", so the result is simply computed again.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any, TypeVar

from monolayer.io.atomic import atomic_path, atomic_write_text

__all__ = ["HashStore", "content_key"]

T = TypeVar("T")


def content_key(payload: Mapping[str, Any], length: int = 24) -> str:
    """Hex SHA-256 digest of ``payload`` as canonical JSON (sorted keys, no spaces).

    Parameters
    ----------
    payload : mapping
        JSON-serialisable description of a computation (its kind, all its inputs, the
        package version, ...).
    length : int
        Number of hex digits kept (24 digits: 96 bits).

    Returns
    -------
    str
    """
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:length]


class HashStore:
    """Files ``ROOT/[KE/]KEY{suffix}``, written atomically, read leniently.

    Parameters
    ----------
    root : path
        Directory of the files (created on the first write).
    suffix : str
        File ending, e.g. ``".json"`` or ``".nc"``.
    fanout : int
        Put each file in a subdirectory named by the first ``fanout`` characters of its key
        (0: all files directly in ``root``).
    """

    def __init__(self, root: str | os.PathLike[str], suffix: str, fanout: int = 0) -> None:
        if fanout < 0:
            raise ValueError(f"fanout must be >= 0, got {fanout!r}")
        self.root = Path(root)
        self.suffix = suffix
        self.fanout = int(fanout)

    def __repr__(self) -> str:
        return f"HashStore({str(self.root)!r}, suffix={self.suffix!r}, fanout={self.fanout})"

    def path(self, key: str) -> Path:
        """File of the entry ``key``."""
        if not key or os.sep in key or key.startswith("."):
            raise ValueError(f"invalid store key {key!r}")
        name = f"{key}{self.suffix}"
        return self.root / key[: self.fanout] / name if self.fanout else self.root / name

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def keys(self) -> Iterator[str]:
        """Keys of the entries on disk (temporary files of unfinished writes excluded)."""
        pattern = f"*/*{self.suffix}" if self.fanout else f"*{self.suffix}"
        for path in sorted(self.root.glob(pattern)):
            if not path.name.startswith("."):
                yield path.name[: len(path.name) - len(self.suffix)]

    def read(self, key: str, load: Callable[[Path], T]) -> T | None:
        """``load(path)`` of the entry, or ``None`` if it is missing or ``load`` raises.

        A file that cannot be read or parsed (foreign, damaged, an older layout) is treated
        as absent; ``load`` may also raise to reject an entry that does not match.
        """
        path = self.path(key)
        if not path.is_file():
            return None
        try:
            return load(path)
        except Exception:  # noqa: BLE001 - a broken entry is computed again
            return None

    def write(self, key: str, write: Callable[[Path], object]) -> Path:
        """Create or replace the entry atomically: ``write(tmp)`` writes a temporary file.

        Returns
        -------
        Path
            The entry's file. If ``write`` raises, an existing entry is left intact.
        """
        path = self.path(key)
        with atomic_path(path, ".tmp") as tmp:
            write(tmp)
        return path

    def write_json(self, key: str, record: Mapping[str, Any]) -> Path:
        """Store ``record`` as indented JSON with sorted keys (atomically)."""
        text = json.dumps(record, indent=1, sort_keys=True) + "\n"
        return self.write(key, lambda tmp: tmp.write_text(text, encoding="utf-8"))

    def read_json(self, key: str) -> Any:
        """The JSON content of the entry, or ``None`` (missing or not JSON)."""
        return self.read(key, lambda p: json.loads(p.read_text(encoding="utf-8")))

    def write_text(self, name: str, text: str) -> Path:
        """A side file ``ROOT/name`` (provenance, a README), written atomically."""
        return atomic_write_text(self.root / name, text)
