"""Time series of a free-boundary run: diagnostics and edge curves at the output times.

The dataset (NetCDF-4 through ``h5netcdf``, read with :mod:`xarray`) has coordinate ``t``
(output times) and dimension ``point``:

* one variable per diagnostic of the solver (``L1``, ``L_mean``, ``area``, ...) on ``t``;
* ``edge_x``, ``edge_y`` on ``(t, point)``: the ordered edge points from the mirror
  :math:`x = 0` to :math:`x = \\pi/k`, padded with NaN to the longest curve (remeshing
  changes the point count), and ``edge_n`` on ``t``: the number of valid points
  (:func:`pad_edges`, :func:`unpad_edges`);
* attributes: parameters, numerics, package version, and ``status``/``message`` once the run
  has stopped (``status = "running"`` before).

:class:`TimeseriesRecorder` creates the file once, atomically, with ``t`` and ``point`` as
unlimited dimensions, and then appends each new output time in place (one record per
:meth:`~TimeseriesRecorder.append`, O(1) per output instead of a rewrite of the whole
history). The file is opened, extended and closed for each record, so between appends it is
complete and closed: a run killed at any moment outside the few milliseconds of an append
leaves a readable file holding every output time written so far, and no lock is held, so
other processes can read the file during the run. On resume it is reloaded and truncated to
the checkpoint time.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from monolayer.io.atomic import atomic_path, write_netcdf_atomic

__all__ = [
    "timeseries_dataset",
    "edges_from_dataset",
    "pad_edges",
    "unpad_edges",
    "write_netcdf_atomic",
    "TimeseriesRecorder",
]

_EDGE_VARS = ("edge_x", "edge_y", "edge_n")
_LONG_NAMES = {
    "t": "time",
    "edge_x": "edge x, NaN-padded beyond edge_n",
    "edge_y": "edge y, NaN-padded beyond edge_n",
    "edge_n": "number of edge points",
}
#: HDF5 chunk shapes of the appendable file (records along t, points along point).
_CHUNK_1D = (1024,)
_CHUNK_2D = (32, 64)


def _attr(value: Any) -> Any:
    """A NetCDF-safe attribute value (numbers, strings, 1-D numeric arrays)."""
    if value is None:
        return "None"
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.number):
        return value
    if isinstance(value, list | tuple | np.ndarray):
        arr = np.asarray(value)
        if arr.dtype.kind in "iuf" and arr.ndim == 1:
            return arr
    return str(value)


def pad_edges(
    curves: Sequence[ArrayLike], n_points: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Edge curves of different lengths as NaN-padded arrays.

    Parameters
    ----------
    curves : sequence of T (N_i, 2) arrays
        Edge points.
    n_points : int, optional
        Width of the padded arrays (default: the longest curve; must not be shorter).

    Returns
    -------
    x, y : (T, N) arrays
        Coordinates, NaN beyond each curve's length.
    n : (T,) int64 array
        Number of points of each curve.
    """
    pts = [np.asarray(c, dtype=float).reshape(-1, 2) for c in curves]
    counts = np.array([len(c) for c in pts], dtype=np.int64)
    longest = int(counts.max()) if len(counts) else 0
    width = longest if n_points is None else int(n_points)
    if width < longest:
        raise ValueError(f"n_points = {width} is shorter than the longest curve ({longest})")
    x = np.full((len(pts), width), np.nan)
    y = np.full((len(pts), width), np.nan)
    for i, c in enumerate(pts):
        x[i, : len(c)] = c[:, 0]
        y[i, : len(c)] = c[:, 1]
    return x, y, counts


def unpad_edges(x: ArrayLike, y: ArrayLike, n: ArrayLike) -> list[NDArray[np.float64]]:
    """Inverse of :func:`pad_edges`: the ``(n_i, 2)`` curves of padded ``x``, ``y``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return [np.column_stack([x[i, :m], y[i, :m]]) for i, m in enumerate(np.asarray(n, int))]


def timeseries_dataset(
    times: Sequence[float] | NDArray[np.float64],
    diagnostics: Mapping[str, Sequence[float] | NDArray[np.float64]],
    edges: Sequence[ArrayLike],
    attrs: Mapping[str, Any] | None = None,
    long_names: Mapping[str, str] | None = None,
) -> xr.Dataset:
    """Assemble the time-series dataset with padded edge arrays.

    Parameters
    ----------
    times : (T,) array
        Output times.
    diagnostics : mapping of str to (T,) array
        Diagnostics at the output times.
    edges : sequence of T (N_i, 2) arrays
        Edge points at the output times.
    attrs : mapping, optional
        Dataset attributes (made NetCDF-safe: ``None`` and other objects become strings).
    long_names : mapping, optional
        ``long_name`` attribute of each diagnostic.

    Returns
    -------
    xarray.Dataset
    """
    t = np.asarray(times, dtype=float)
    if len(edges) != len(t):
        raise ValueError(f"{len(edges)} edge curves for {len(t)} output times")
    ex, ey, counts = pad_edges(edges)
    names = dict(long_names or {})
    data: dict[str, Any] = {}
    for key, values in diagnostics.items():
        arr = np.asarray(values, dtype=float)
        if arr.shape != t.shape:
            raise ValueError(f"diagnostic {key!r} has shape {arr.shape}, expected {t.shape}")
        data[key] = ("t", arr, {"long_name": names[key]} if key in names else {})
    data["edge_x"] = (("t", "point"), ex, {"long_name": _LONG_NAMES["edge_x"]})
    data["edge_y"] = (("t", "point"), ey, {"long_name": _LONG_NAMES["edge_y"]})
    data["edge_n"] = ("t", counts, {"long_name": _LONG_NAMES["edge_n"]})
    ds = xr.Dataset(data, coords={"t": ("t", t, {"long_name": _LONG_NAMES["t"]})})
    ds.attrs = {k: _attr(v) for k, v in (attrs or {}).items()}
    return ds


def edges_from_dataset(ds: xr.Dataset) -> dict[float, NDArray[np.float64]]:
    """The edge curves of a time-series dataset, unpadded, keyed by time."""
    curves = unpad_edges(ds["edge_x"].values, ds["edge_y"].values, ds["edge_n"].values)
    return {float(t): c for t, c in zip(ds["t"].values, curves, strict=True)}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    return type(a) is type(b) and a == b


class TimeseriesRecorder:
    """Collect diagnostics and edges at output times; keep the file on disk current.

    The records are kept in memory (:attr:`times`, :attr:`rows`, :attr:`edges`) and
    mirrored to an appendable NetCDF-4 file: created once (atomically) by the first write,
    then extended by one record per :meth:`append`; attributes are updated in place.

    Parameters
    ----------
    path : str or Path
        NetCDF file, extended after each :meth:`append` (``None``: memory only).
    attrs : mapping, optional
        Dataset attributes (parameters, numerics, version).
    long_names : mapping, optional
        Descriptions of the diagnostics.

    Notes
    -----
    The file is rebuilt from memory (atomically) when it cannot simply be extended: on the
    first write, after :meth:`load` and :meth:`truncate`, when a diagnostic appears that the
    file has no variable for, or when the file was replaced by someone else.
    """

    def __init__(
        self,
        path: str | Path | None,
        attrs: Mapping[str, Any] | None = None,
        long_names: Mapping[str, str] | None = None,
    ) -> None:
        self.path = None if path is None else Path(path)
        self.attrs: dict[str, Any] = {"status": "running", "message": "", **dict(attrs or {})}
        self.long_names = dict(long_names or {})
        self.times: list[float] = []
        self.rows: list[dict[str, float]] = []
        self.edges: list[NDArray[np.float64]] = []
        # the file: records [0, _synced) are on disk as in memory (None: rebuild it)
        self._synced: int | None = None
        self._stamp: tuple[int, int] | None = None
        self._variables: list[str] = []
        self._file_attrs: dict[str, Any] = {}

    def __len__(self) -> int:
        return len(self.times)

    def append(
        self, t: float, diagnostics: Mapping[str, float], edge: ArrayLike, write: bool = True
    ) -> None:
        """Record output time ``t`` (diagnostics and edge points) and append it to the file."""
        if self.times and not t > self.times[-1]:
            raise ValueError(f"output time {t!r} is not after the last one {self.times[-1]!r}")
        self.times.append(float(t))
        self.rows.append({k: float(v) for k, v in diagnostics.items() if k != "t"})
        self.edges.append(np.array(edge, dtype=float).reshape(-1, 2))
        if write:
            self.write()

    def put(self, t: float, diagnostics: Mapping[str, float], edge: ArrayLike) -> None:
        """Insert output time ``t`` in order, or replace the record at ``t`` (no write)."""
        t = float(t)
        row = {k: float(v) for k, v in diagnostics.items() if k != "t"}
        curve = np.array(edge, dtype=float).reshape(-1, 2)
        i = int(np.searchsorted(np.asarray(self.times), t))
        if i < len(self.times) and self.times[i] == t:
            self.rows[i], self.edges[i] = row, curve
        else:
            self.times.insert(i, t)
            self.rows.insert(i, row)
            self.edges.insert(i, curve)
        if self._synced is not None:
            self._synced = min(self._synced, i)  # the next write rewrites from record i

    def truncate(self, t_max: float) -> None:
        """Drop the output times after ``t_max`` (for a run resumed from a checkpoint).

        An existing file is shrunk to the records kept at once.
        """
        tol = 1e-12 * max(1.0, abs(t_max))
        keep = sum(1 for t in self.times if t <= t_max + tol)
        del self.times[keep:], self.rows[keep:], self.edges[keep:]
        if self._synced is not None:
            self._synced = min(self._synced, keep)
        if self.path is not None and self.path.is_file():
            self.write()

    def _keys(self) -> list[str]:
        keys: list[str] = []
        for row in self.rows:
            keys += [k for k in row if k not in keys]
        return keys

    def dataset(self) -> xr.Dataset:
        """The time series recorded so far."""
        keys = self._keys()
        diag = {k: [row.get(k, np.nan) for row in self.rows] for k in keys}
        return timeseries_dataset(self.times, diag, self.edges, self.attrs, self.long_names)

    def write(self) -> Path | None:
        """Bring the file up to date: append the new records (no-op without a path)."""
        if self.path is None:
            return None
        if self._appendable():
            try:
                self._append()
                return self.path
            except OSError:
                # the file is open elsewhere (an HDF5 lock) or damaged: replace it instead
                self._synced = None
        self._create()
        return self.path

    def close(self, status: str, message: str, **attrs: Any) -> Path | None:
        """Store how the run ended (``status``, ``message``, extra attributes) and write."""
        self.attrs.update(status=status, message=message, **attrs)
        return self.write()

    # --- the file -----------------------------------------------------------------------------
    def _file_stamp(self) -> tuple[int, int] | None:
        assert self.path is not None
        try:
            st = os.stat(self.path)
        except FileNotFoundError:
            return None
        return st.st_dev, st.st_ino

    def _appendable(self) -> bool:
        if self._synced is None or self._file_stamp() != self._stamp:
            return False
        known = set(self._variables)
        return all(k in known for row in self.rows[self._synced :] for k in row)

    def _create(self) -> None:
        """Write the whole file from memory (atomically), with unlimited ``t`` and ``point``."""
        import h5netcdf

        assert self.path is not None
        keys = self._keys()
        ex, ey, en = pad_edges(self.edges)
        with atomic_path(self.path, ".nc") as tmp, h5netcdf.File(str(tmp), "w") as f:
            f.dimensions = {"t": None, "point": None}
            f.resize_dimension("t", len(self.times))
            f.resize_dimension("point", ex.shape[1])
            var = f.create_variable("t", ("t",), np.float64, chunks=_CHUNK_1D)
            var[:] = np.asarray(self.times, dtype=float)
            var.attrs["long_name"] = _LONG_NAMES["t"]
            for key in keys:
                var = f.create_variable(key, ("t",), np.float64, fillvalue=np.nan, chunks=_CHUNK_1D)
                var[:] = np.array([row.get(key, np.nan) for row in self.rows], dtype=float)
                if key in self.long_names:
                    var.attrs["long_name"] = self.long_names[key]
            for key, values in (("edge_x", ex), ("edge_y", ey)):
                var = f.create_variable(
                    key, ("t", "point"), np.float64, fillvalue=np.nan, chunks=_CHUNK_2D
                )
                var[:, :] = values
                var.attrs["long_name"] = _LONG_NAMES[key]
            var = f.create_variable("edge_n", ("t",), np.int64, chunks=_CHUNK_1D)
            var[:] = en
            var.attrs["long_name"] = _LONG_NAMES["edge_n"]
            self._file_attrs = {k: _attr(v) for k, v in self.attrs.items()}
            for key, value in self._file_attrs.items():
                f.attrs[key] = value
        self._variables = keys
        self._synced = len(self.times)
        self._stamp = self._file_stamp()

    def _append(self) -> None:
        """Extend (or shrink) the file to the records in memory and update its attributes."""
        import h5py

        assert self.path is not None and self._synced is not None
        start, n = self._synced, len(self.times)
        new_rows, new_edges = self.rows[start:], self.edges[start:]
        attrs = {k: _attr(v) for k, v in self.attrs.items()}
        with h5py.File(self.path, "r+") as h:
            on_t = {key: h[key] for key in ("t", "edge_n", *self._variables)}
            edge = {key: h[key] for key in ("edge_x", "edge_y")}
            point = h["point"]
            width = max([point.shape[0]] + [len(e) for e in new_edges])
            if width > point.shape[0]:
                point.resize((width,))
            for var in on_t.values():
                var.resize((n,))
            for var in edge.values():
                var.resize((n, width))
            if n > start:
                ex, ey, en = pad_edges(new_edges, width)
                on_t["t"][start:n] = np.asarray(self.times[start:], dtype=float)
                on_t["edge_n"][start:n] = en
                edge["edge_x"][start:n, :] = ex
                edge["edge_y"][start:n, :] = ey
                for key in self._variables:
                    on_t[key][start:n] = np.array([r.get(key, np.nan) for r in new_rows], float)
            for key in set(self._file_attrs) - set(attrs):
                del h.attrs[key]
            for key, value in attrs.items():
                if key not in self._file_attrs or not _same(value, self._file_attrs[key]):
                    h.attrs[key] = value
        self._file_attrs = attrs
        self._synced = n
        self._stamp = self._file_stamp()

    @classmethod
    def load(cls, path: str | Path) -> TimeseriesRecorder:
        """Reopen a file written by a recorder (to continue it after a restart)."""
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
        rec = cls(path, attrs=dict(ds.attrs))
        diag = [k for k in ds.data_vars if k not in _EDGE_VARS and ds[k].dims == ("t",)]
        rec.long_names = {k: ds[k].attrs["long_name"] for k in diag if "long_name" in ds[k].attrs}
        edges = edges_from_dataset(ds)
        for i, t in enumerate(ds["t"].values):
            rec.times.append(float(t))
            rec.rows.append({k: float(ds[k].values[i]) for k in diag})
            rec.edges.append(edges[float(t)])
        return rec

    def __repr__(self) -> str:
        return f"TimeseriesRecorder({str(self.path)!r}, {len(self)} output times)"
