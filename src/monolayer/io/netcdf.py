"""Self-describing ``xarray`` datasets and their NetCDF round trip.

Every dataset the library returns carries the model parameters (``Lambda``, ``beta``,
``alpha``, ``Ca``), the package version and a creation date in its attributes, so a file on
disk says what produced it.
"""

from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Any

import numpy as np

from monolayer._version import __version__
from monolayer.io.atomic import write_netcdf_atomic

__all__ = ["make_dataset", "save_dataset", "load_dataset"]


def _attr_value(value: Any) -> Any:
    """NetCDF attributes must be numbers, strings or 1-D arrays: map the rest to str."""
    if value is None:
        return "None"
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, (int, float, str, np.number)):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "iuf":
            return arr
    return str(value)


def make_dataset(
    variables: dict[str, tuple],
    coords: dict[str, Any],
    params: Any = None,
    extra: dict[str, Any] | None = None,
):
    """Build an ``xarray.Dataset`` with provenance attributes.

    Parameters
    ----------
    variables : dict
        ``name -> (dims, values[, attrs])``.
    coords : dict
        Coordinate arrays by dimension name.
    params : Parameters or mapping, optional
        Model parameters stored as attributes.
    extra : dict, optional
        Further attributes (numerics, status, ...).
    """
    import xarray as xr

    data_vars = {}
    for name, spec in variables.items():
        dims, values, *rest = spec
        data_vars[name] = xr.Variable(dims, np.asarray(values), rest[0] if rest else {})
    attrs: dict[str, Any] = {
        "monolayer_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "model": "active polar fluid monolayer (Trenado, Bonilla & Martinez-Calvo)",
    }
    if params is not None:
        pdict = params.to_dict() if hasattr(params, "to_dict") else dict(params)
        attrs.update({key: _attr_value(v) for key, v in pdict.items()})
    for key, v in (extra or {}).items():
        attrs[key] = _attr_value(v)
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def save_dataset(ds, path: str | Path) -> Path:
    """Write ``ds`` to NetCDF-4 (h5netcdf engine) atomically (see :mod:`monolayer.io.atomic`)."""
    return write_netcdf_atomic(ds, path)


def load_dataset(path: str | Path):
    """Read a dataset written by :func:`save_dataset` fully into memory."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()
