"""Assemble per-job records into one :class:`xarray.Dataset` and write ``results.nc``.

Dimensions are the swept parameters (``combine = "grid"``) or one ``point`` dimension with
the swept parameters as coordinates along it (``combine = "zip"``). Each output of the kind
is a data variable (NaN where a job failed or has not run); ``status`` holds ``"done"``,
``"failed"`` or ``"pending"`` per job, ``error`` the error of failed jobs (only if any), and
``wall_time`` the seconds each job took. Attributes carry the fixed parameters (defaults
included) and provenance: package version, sweep file content, creation date.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from monolayer.io.atomic import write_netcdf_atomic
from monolayer.sweep.spec import Sweep
from monolayer.sweep.store import DONE, FAILED, PENDING, package_version

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["assemble", "netcdf_engine", "results_path", "write_dataset"]


def results_path(out: str | os.PathLike[str], fmt: str = "netcdf") -> Path:
    """``DIR/results.nc`` (NetCDF) or ``DIR/results.zarr`` (zarr)."""
    return Path(out) / ("results.zarr" if fmt == "zarr" else "results.nc")


def _attr(value: Any) -> Any:
    """A NetCDF-safe attribute value."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int | float | str):
        return value
    return str(value)


def _column(values: list[Any], missing: Sequence[bool]) -> np.ndarray:
    """One output over all jobs as an array (float with NaN gaps for numbers)."""
    present = [v for v, m in zip(values, missing, strict=True) if not m]
    if present and all(isinstance(v, str) for v in present):
        return np.array(["" if m else v for v, m in zip(values, missing, strict=True)], dtype=str)
    if (
        present
        and not any(missing)
        and all(isinstance(v, int) and not isinstance(v, bool) for v in present)
    ):
        return np.array(values, dtype=np.int64)
    out = np.full(len(values), np.nan)
    for i, (v, m) in enumerate(zip(values, missing, strict=True)):
        if not m:
            try:
                out[i] = float(v)
            except (TypeError, ValueError):
                pass
    return out


def assemble(
    sweep: Sweep, keys: Sequence[str], records: Mapping[str, Mapping[str, Any] | None]
) -> xr.Dataset:
    """Build the sweep's dataset from its job records.

    Parameters
    ----------
    sweep : Sweep
        The sweep (gives dimensions, coordinates and attributes).
    keys : sequence of str
        Job keys in the order of :meth:`Sweep.points` (C order of ``sweep.shape``).
    records : mapping
        Record (or ``None``) per key, as stored by :class:`~monolayer.sweep.store.ResultStore`.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    kind = sweep.kind_info
    shape, dims = sweep.shape, sweep.dims
    recs = [records.get(k) for k in keys]
    status = [PENDING if r is None else str(r.get("status", PENDING)) for r in recs]
    missing = [s != DONE for s in status]

    data_vars: dict[str, Any] = {}
    for name, description in kind.outputs.items():
        values = [
            None if m else (r or {}).get("outputs", {}).get(name)
            for r, m in zip(recs, missing, strict=True)
        ]
        column = _column(values, [m or v is None for m, v in zip(missing, values, strict=True)])
        data_vars[name] = (dims, column.reshape(shape), {"long_name": description})
    data_vars["status"] = (
        dims,
        np.array(status, dtype=str).reshape(shape),
        {"long_name": "job status", "flag_values": "done failed pending"},
    )
    if FAILED in status:
        errors = [
            (r or {}).get("error") or "" if s == FAILED else ""
            for r, s in zip(recs, status, strict=True)
        ]
        data_vars["error"] = (
            dims,
            np.array(errors, dtype=str).reshape(shape),
            {"long_name": "error of failed jobs"},
        )
    wall = [float((r or {}).get("wall_time", np.nan)) if r is not None else np.nan for r in recs]
    data_vars["wall_time"] = (
        dims,
        np.array(wall).reshape(shape),
        {"long_name": "job wall time", "units": "s"},
    )

    if sweep.combine == "grid":
        coords: dict[str, Any] = {
            name: (name, np.asarray(values)) for name, values in sweep.swept.items()
        }
    else:
        coords = {name: ("point", np.asarray(values)) for name, values in sweep.swept.items()}
        coords["point"] = ("point", np.arange(sweep.n_jobs))

    attrs: dict[str, Any] = {
        "title": f"monolayer sweep: {kind.name}",
        "kind": kind.name,
        "combine": sweep.combine,
        "description": sweep.description,
        "swept_parameters": " ".join(sweep.swept),
        "fixed_parameters": " ".join(sweep.inputs),
    }
    for name, value in sweep.inputs.items():
        attrs[name] = _attr(value)
    attrs.update(
        {
            "n_jobs": len(keys),
            "n_done": status.count(DONE),
            "n_failed": status.count(FAILED),
            "n_pending": status.count(PENDING),
            "monolayer_version": package_version(),
            "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "sweep_file": sweep.source,
            "sweep_path": sweep.path or "",
            "inputs_json": json.dumps(sweep.inputs, sort_keys=True),
        }
    )
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str], fmt: str = "netcdf") -> Path:
    """Write ``ds`` to ``path`` atomically (temporary file or folder, then rename).

    NetCDF goes through :func:`monolayer.io.atomic.write_netcdf_atomic`; a zarr store is
    written to a temporary folder that then replaces the old one.

    Raises
    ------
    ValueError
        If ``fmt`` is ``"zarr"`` and the ``zarr`` package is not installed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "zarr":
        check_format(fmt)
        tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
        shutil.rmtree(tmp)
        ds.to_zarr(tmp, mode="w")
        if path.exists():
            old = path.with_name(f".{path.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(path, old)
            os.replace(tmp, path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, path)
        return path
    return write_netcdf_atomic(ds, path, engine=netcdf_engine())


def netcdf_engine() -> Literal["h5netcdf", "scipy"]:
    """``"h5netcdf"`` (NetCDF4) when its ``h5py`` backend is installed, else ``"scipy"``.

    ``h5netcdf`` >= 1.5 no longer installs ``h5py``; without it NetCDF3 is written through
    SciPy, which every reader (xarray, netCDF4, ncdump) opens as well.
    """
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401
    except ImportError:
        return "scipy"
    return "h5netcdf"


def check_format(fmt: str) -> None:
    """Raise ``ValueError`` early if the output format cannot be written here."""
    if fmt == "zarr":
        try:
            import zarr  # noqa: F401
        except ImportError:
            raise ValueError(
                'format = "zarr" needs the zarr package (pip install zarr); '
                'or use format = "netcdf"'
            ) from None
