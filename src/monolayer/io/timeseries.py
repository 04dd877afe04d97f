"""Time series of a free-boundary run: diagnostics and edge curves at the output times.

The dataset (NetCDF through :mod:`xarray`, ``h5netcdf`` engine) has coordinate ``t`` (output
times) and dimension ``point``:

* one variable per diagnostic of the solver (``L1``, ``L_mean``, ``area``, ...) on ``t``;
* ``edge_x``, ``edge_y`` on ``(t, point)``: the ordered edge points from the mirror
  :math:`x = 0` to :math:`x = \\pi/k`, padded with NaN to the longest curve (remeshing
  changes the point count), and ``edge_n`` on ``t``: the number of valid points;
* attributes: parameters, numerics, package version, and ``status``/``message`` once the run
  has stopped (``status = "running"`` before).

:class:`TimeseriesRecorder` rewrites the whole file atomically (temp file, ``fsync``,
``os.replace``) at each output time, so after a crash the file holds every output time
written so far and is readable. On resume it is reloaded and truncated to the checkpoint time.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from monolayer.io.checkpoint import make_temp

__all__ = [
    "timeseries_dataset",
    "edges_from_dataset",
    "write_netcdf_atomic",
    "TimeseriesRecorder",
]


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
    curves = [np.asarray(e, dtype=float).reshape(-1, 2) for e in edges]
    counts = np.array([len(c) for c in curves], dtype=np.int64)
    n = int(counts.max()) if len(counts) else 0
    ex = np.full((len(t), n), np.nan)
    ey = np.full((len(t), n), np.nan)
    for i, c in enumerate(curves):
        ex[i, : len(c)] = c[:, 0]
        ey[i, : len(c)] = c[:, 1]
    names = dict(long_names or {})
    data: dict[str, Any] = {}
    for key, values in diagnostics.items():
        arr = np.asarray(values, dtype=float)
        if arr.shape != t.shape:
            raise ValueError(f"diagnostic {key!r} has shape {arr.shape}, expected {t.shape}")
        data[key] = ("t", arr, {"long_name": names[key]} if key in names else {})
    data["edge_x"] = (("t", "point"), ex, {"long_name": "edge x, NaN-padded beyond edge_n"})
    data["edge_y"] = (("t", "point"), ey, {"long_name": "edge y, NaN-padded beyond edge_n"})
    data["edge_n"] = ("t", counts, {"long_name": "number of edge points"})
    ds = xr.Dataset(data, coords={"t": ("t", t, {"long_name": "time"})})
    ds.attrs = {k: _attr(v) for k, v in (attrs or {}).items()}
    return ds


def edges_from_dataset(ds: xr.Dataset) -> dict[float, NDArray[np.float64]]:
    """The edge curves of a time-series dataset, unpadded, keyed by time."""
    out = {}
    ex, ey, en = ds["edge_x"].values, ds["edge_y"].values, ds["edge_n"].values
    for i, t in enumerate(ds["t"].values):
        m = int(en[i])
        out[float(t)] = np.column_stack([ex[i, :m], ey[i, :m]])
    return out


def write_netcdf_atomic(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to NetCDF-4 atomically: temp file in the same directory, fsync, rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = make_temp(path, suffix=".nc")
    try:
        ds.to_netcdf(tmp, engine="h5netcdf")
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


class TimeseriesRecorder:
    """Collect diagnostics and edges at output times; keep the file on disk current.

    Parameters
    ----------
    path : str or Path
        NetCDF file, rewritten atomically after each :meth:`append` (``None``: memory only).
    attrs : mapping, optional
        Dataset attributes (parameters, numerics, version).
    long_names : mapping, optional
        Descriptions of the diagnostics.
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

    def __len__(self) -> int:
        return len(self.times)

    def append(
        self, t: float, diagnostics: Mapping[str, float], edge: ArrayLike, write: bool = True
    ) -> None:
        """Record output time ``t`` (diagnostics and edge points) and rewrite the file."""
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

    def truncate(self, t_max: float) -> None:
        """Drop the output times after ``t_max`` (for a run resumed from a checkpoint)."""
        tol = 1e-12 * max(1.0, abs(t_max))
        keep = sum(1 for t in self.times if t <= t_max + tol)
        del self.times[keep:], self.rows[keep:], self.edges[keep:]

    def dataset(self) -> xr.Dataset:
        """The time series recorded so far."""
        keys: list[str] = []
        for row in self.rows:
            keys += [k for k in row if k not in keys]
        diag = {k: [row.get(k, np.nan) for row in self.rows] for k in keys}
        return timeseries_dataset(self.times, diag, self.edges, self.attrs, self.long_names)

    def write(self) -> Path | None:
        """Rewrite the file atomically (no-op without a path)."""
        if self.path is None:
            return None
        return write_netcdf_atomic(self.dataset(), self.path)

    def close(self, status: str, message: str, **attrs: Any) -> Path | None:
        """Store how the run ended (``status``, ``message``, extra attributes) and write."""
        self.attrs.update(status=status, message=message, **attrs)
        return self.write()

    @classmethod
    def load(cls, path: str | Path) -> TimeseriesRecorder:
        """Reopen a file written by a recorder (to continue it after a restart)."""
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
        rec = cls(path, attrs=dict(ds.attrs))
        diag = [k for k in ds.data_vars if k not in ("edge_x", "edge_y", "edge_n")]
        rec.long_names = {k: ds[k].attrs["long_name"] for k in diag if "long_name" in ds[k].attrs}
        edges = edges_from_dataset(ds)
        for i, t in enumerate(ds["t"].values):
            rec.times.append(float(t))
            rec.rows.append({k: float(ds[k].values[i]) for k in diag})
            rec.edges.append(edges[float(t)])
        return rec

    def __repr__(self) -> str:
        return f"TimeseriesRecorder({str(self.path)!r}, {len(self)} output times)"
