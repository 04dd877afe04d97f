"""Parameter sweeps on Dask: a pure function of one point mapped over a grid.

>>> import monolayer
>>> ds = monolayer.sweep("critical_alpha", swept={"Lambda": [1, 8],
...                      "beta": {"start": 0, "stop": 3.2, "num": 9}})  # doctest: +SKIP
>>> ds.alpha_c.sel(Lambda=8)  # doctest: +SKIP

Modules: :mod:`~monolayer.sweep.spec` (sweep files and validation),
:mod:`~monolayer.sweep.kinds` (registry of job kinds), :mod:`~monolayer.sweep.store`
(per-job result files), :mod:`~monolayer.sweep.runner` (serial, local cluster or existing
scheduler) and :mod:`~monolayer.sweep.dataset` (``results.nc``). See ``docs/sweeps.md``.

Note that ``monolayer.sweep`` (the attribute of the top-level package) is the function
:func:`sweep`; this package is reached by its full module names, e.g.
``from monolayer.sweep.kinds import register_kind``.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from monolayer.sweep.kinds import KINDS, Kind, available_kinds, get_kind, register_kind
from monolayer.sweep.spec import Sweep, SweepSpecError, load_sweep

if TYPE_CHECKING:
    import xarray as xr
    from distributed import Client

__all__ = [
    "KINDS",
    "Kind",
    "Sweep",
    "SweepSpecError",
    "available_kinds",
    "get_kind",
    "load_sweep",
    "register_kind",
    "sweep",
]


def sweep(
    kind: str | os.PathLike[str] | Sweep,
    fixed: Mapping[str, Any] | None = None,
    swept: Mapping[str, Any] | None = None,
    *,
    combine: str = "grid",
    out: str | os.PathLike[str] | None = None,
    serial: bool = False,
    scheduler: str | None = None,
    client: Client | None = None,
    n_workers: int | None = None,
    batch_size: int | None = None,
    retry_failed: bool = False,
    progress: bool = True,
    format: str = "netcdf",
) -> xr.Dataset:
    """Run a parameter sweep and return its results as an :class:`xarray.Dataset`.

    The job ``kind`` is evaluated at every point of the swept values (their outer product,
    or element-wise with ``combine="zip"``) with the ``fixed`` parameters. Each finished
    job is stored at once under ``out`` (keyed by its inputs and the package version), so
    an interrupted sweep resumes where it stopped when called again with the same ``out``.

    Parameters
    ----------
    kind : str, path or Sweep
        A registered kind name (see :func:`available_kinds`), a sweep file (``.toml``;
        then ``fixed``, ``swept`` and ``combine`` come from the file) or a :class:`Sweep`.
    fixed : mapping, optional
        Fixed parameters, e.g. ``{"alpha": -1.0}``.
    swept : mapping, optional
        Swept parameters: sequences, arrays or ranges ``{"start", "stop", "num"}``
        (or ``"step"``; ``"scale": "log"``), e.g. ``{"Lambda": [1, 8]}``.
    combine : {"grid", "zip"}, default "grid"
        Outer product of the swept values, or element-wise pairing.
    out : path, optional
        Sweep directory (records in ``out/jobs``, dataset in ``out/results.nc``). By
        default a temporary directory, removed afterwards (nothing to resume from).
    serial : bool, default False
        Run the jobs in this process, one after another.
    scheduler : str, optional
        Address ``tcp://HOST:PORT`` of a running Dask scheduler.
    client : distributed.Client, optional
        Use this client (e.g. connected to a ``dask_jobqueue.SLURMCluster``).
    n_workers : int, optional
        Processes of the default ``LocalCluster`` (default: one per core).
    batch_size : int, optional
        Jobs per Dask task (default: automatic, grouping tiny jobs).
    retry_failed : bool, default False
        Run again the jobs recorded as failed.
    progress : bool, default True
        Progress bar and messages on stderr.
    format : {"netcdf", "zarr"}, default "netcdf"
        Format of ``out/results.*`` (for sweeps built from arguments).

    Returns
    -------
    xarray.Dataset
        One variable per output of the kind over the swept dimensions (NaN where a job
        failed), ``status`` per job, fixed parameters and provenance in ``attrs``.

    Raises
    ------
    SweepSpecError
        If the kind, parameters or values are invalid (before any job runs).
    """
    from monolayer.sweep.runner import run_sweep

    if isinstance(kind, Sweep):
        spec = kind
    elif isinstance(kind, os.PathLike) or (isinstance(kind, str) and kind.endswith(".toml")):
        if fixed is not None or swept is not None:
            raise SweepSpecError("give either a sweep file or fixed/swept parameters, not both")
        spec = load_sweep(kind)
    else:
        spec = Sweep.build(kind, fixed, swept, combine=combine, format=format)

    def run(directory: Path, write_results: bool = True) -> xr.Dataset:
        return run_sweep(
            spec,
            directory,
            serial=serial,
            scheduler=scheduler,
            client=client,
            n_workers=n_workers,
            batch_size=batch_size,
            retry_failed=retry_failed,
            progress=progress,
            write_results=write_results,
        ).dataset

    if out is None:
        with tempfile.TemporaryDirectory(prefix="monolayer-sweep-") as tmp:
            return run(Path(tmp), write_results=False)
    return run(Path(out))
