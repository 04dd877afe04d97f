"""Per-job result files: one JSON record per job, keyed by a hash of the job's full inputs.

Layout of a sweep directory ``DIR``::

    DIR/sweep.toml            the sweep file as last run (provenance)
    DIR/jobs/ab/abcd....json  one record per job, named by its key
    DIR/results.nc            the assembled dataset (see :mod:`monolayer.sweep.dataset`)

A job's key is the SHA-256 of its kind, its complete inputs (every parameter, defaults and
resolution included) and the package version, so a result is reused only for exactly the
same computation, by any sweep that writes to the same directory. The records are a
:class:`monolayer.io.store.HashStore`: written atomically (a temporary file in the same
directory, fsync-ed, then :func:`os.replace`), so a reader sees either no record or a whole
one, whatever happens to the writer.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from monolayer._version import __version__
from monolayer.io.atomic import atomic_write_text
from monolayer.io.store import HashStore, content_key

__all__ = ["ResultStore", "job_key", "package_version"]

DONE = "done"
FAILED = "failed"
PENDING = "pending"


def package_version() -> str:
    """The installed ``monolayer`` version (part of every job key)."""
    return str(__version__)


def job_key(kind: str, inputs: Mapping[str, Any], version: str | None = None) -> str:
    """Key of one job: a hex digest of ``(kind, inputs, version)``.

    Parameters
    ----------
    kind : str
        Kind name.
    inputs : mapping
        The complete point (every parameter of the kind, defaults included).
    version : str, optional
        Package version; defaults to the installed one.

    Returns
    -------
    str
        24 hex digits (96 bits) of :func:`monolayer.io.store.content_key`.
    """
    payload = {
        "kind": kind,
        "inputs": {name: inputs[name] for name in sorted(inputs)},
        "version": package_version() if version is None else version,
    }
    return content_key(payload, 24)


class ResultStore:
    """Directory of per-job records (a :class:`~monolayer.io.store.HashStore` of JSON files).

    Parameters
    ----------
    root : path
        The sweep directory ``DIR``; records go to ``DIR/jobs``.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)
        self.jobs = self.root / "jobs"
        self._files = HashStore(self.jobs, ".json", fanout=2)

    def __repr__(self) -> str:
        return f"ResultStore({str(self.root)!r})"

    def path(self, key: str) -> Path:
        """File of the record with ``key``."""
        return self._files.path(key)

    def read(self, key: str) -> dict[str, Any] | None:
        """The record stored under ``key``, or ``None`` if there is none (or it is unreadable)."""
        record = self._files.read_json(key)  # a foreign or damaged file: the job is not done
        return record if isinstance(record, dict) and record.get("key") == key else None

    def status(self, key: str) -> str:
        """``"done"``, ``"failed"`` or ``"pending"``."""
        record = self.read(key)
        return PENDING if record is None else str(record.get("status", PENDING))

    def write(self, record: Mapping[str, Any]) -> Path:
        """Write ``record`` (which holds its ``key``) atomically; returns the file path."""
        return self._files.write_json(str(record["key"]), record)

    def read_many(self, keys: Iterable[str]) -> Iterator[tuple[str, dict[str, Any] | None]]:
        """``(key, record or None)`` for each key."""
        for key in keys:
            yield key, self.read(key)

    def write_text(self, name: str, text: str) -> Path:
        """Write a small text file ``DIR/name`` atomically (used for ``sweep.toml``)."""
        return atomic_write_text(self.root / name, text)
