"""Atomic file writes: a reader sees the old complete file or the new one, never a part.

Every writer of the package that replaces a file goes through :func:`atomic_path`: the
content is written to a temporary file in the same directory (so the final rename never
crosses a file system), flushed and ``fsync``-ed, moved over the target with
:func:`os.replace`, and the directory entry is synced. If anything fails, including a
``KeyboardInterrupt`` in the middle of the write, the temporary file is removed and the
target is left as it was. A process killed outright (``SIGKILL``) can leave a hidden
``.NAME.*`` temporary file behind, never a truncated ``NAME``.

Temporary files get the permissions of a normal file (``0o666`` minus the umask), not the
owner-only mode of :func:`tempfile.mkstemp`, so the final file looks like any other the user
writes.

* :func:`atomic_path` - a context manager yielding a temporary path, for libraries that
  write to a file name (NetCDF, meshio, imageio);
* :func:`atomic_write` - call ``write(fh)`` on an open temporary file;
* :func:`atomic_write_bytes`, :func:`atomic_write_text` - write given content;
* :func:`write_netcdf_atomic` - an :class:`xarray.Dataset` as NetCDF-4.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "atomic_path",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "make_temp",
    "write_netcdf_atomic",
]


def _named(exc: OSError, what: str, path: Path) -> OSError:
    """``exc`` again (same errno, so the same subclass) with a message naming ``path``."""
    reason = exc.strerror or str(exc)
    return OSError(exc.errno, f"cannot {what} {str(path)!r}: {reason}")


def make_temp(path: str | Path, suffix: str = ".tmp") -> Path:
    """A new empty temporary file next to ``path``, with the permissions of a normal file.

    Parameters
    ----------
    path : str or Path
        The final file; the temporary one is ``.NAME.XXXXXXXX{suffix}`` in its directory.
    suffix : str
        Ending of the temporary name (some libraries choose the format by it).

    Returns
    -------
    Path
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)
    return Path(tmp)


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path; on a clean exit it replaces ``path`` atomically.

    Parameters
    ----------
    path : str or Path
        Final file name; its directory is created if missing.
    suffix : str, optional
        Ending of the temporary name (default: the suffix of ``path``, or ``".tmp"``).

    Yields
    ------
    Path
        An empty file next to ``path``, to be written by name. After the ``with`` block it
        is fsync-ed and renamed to ``path``; if the block raises, it is deleted and ``path``
        is untouched.

    Raises
    ------
    OSError
        If the directory, the temporary file or the rename fails (the message names
        ``path``).

    Examples
    --------
    >>> with atomic_path("out/mesh.vtu") as tmp:  # doctest: +SKIP
    ...     meshio.write(tmp, mesh, file_format="vtu")
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = make_temp(path, (path.suffix or ".tmp") if suffix is None else suffix)
    except OSError as exc:
        raise _named(exc, "create a temporary file for", path) from exc
    try:
        yield tmp
        try:
            _fsync_file(tmp)
            os.replace(tmp, path)
        except OSError as exc:
            raise _named(exc, "write", path) from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def atomic_write(path: str | Path, write: Callable[[IO[Any]], None], binary: bool = True) -> Path:
    """Write a file atomically: ``write(fh)`` into a temporary file, fsync, then rename.

    Parameters
    ----------
    path : str or Path
        Final file name; its directory is created if missing.
    write : callable
        Called with an open file object (binary unless ``binary=False``; text is UTF-8).
    binary : bool
        Open the temporary file in binary mode.

    Returns
    -------
    Path
        ``path``. If ``write`` raises, the temporary file is removed and ``path`` is
        untouched.
    """
    path = Path(path)
    with atomic_path(path, ".tmp") as tmp:
        with open(tmp, "wb") if binary else open(tmp, "w", encoding="utf-8") as fh:
            write(fh)
            fh.flush()
    return path


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(path, lambda fh: fh.write(data))


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(path, lambda fh: fh.write(text), binary=False)


def write_netcdf_atomic(ds: xr.Dataset, path: str | Path, engine: str = "h5netcdf") -> Path:
    """Write ``ds`` to NetCDF atomically (temporary file in the same directory, rename).

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset.
    path : str or Path
        Final file name.
    engine : str
        xarray engine: ``"h5netcdf"`` (NetCDF-4) or ``"scipy"`` (NetCDF-3).

    Returns
    -------
    Path
    """
    path = Path(path)
    with atomic_path(path, ".nc") as tmp:
        ds.to_netcdf(tmp, engine=engine)
    return path
