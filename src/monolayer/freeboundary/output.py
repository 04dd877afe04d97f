"""Output writers for :class:`~monolayer.freeboundary.simulation.Simulation`.

A writer has ``write(sim)`` (called when its schedule fires) and ``close(sim, result)``
(called once at the end). Files describe themselves: parameters, solver settings and the
package version are stored as attributes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

__all__ = ["TimeseriesWriter", "EdgeWriter", "VTKWriter"]


class TimeseriesWriter:
    """NetCDF file of the diagnostics (rewritten on schedule, final at the end).

    With ``every_step=True`` the file holds every accepted step, otherwise the result's
    ``timeseries`` (the output times).
    """

    def __init__(self, path: str | Path, every_step: bool = False) -> None:
        self.path = Path(path)
        self.every_step = every_step

    def write(self, sim: Any) -> None:
        _to_netcdf(sim.timeseries_so_far(), self.path)

    def close(self, sim: Any, result: Any) -> None:
        ds = result.steps if self.every_step else result.timeseries
        ds = ds.assign_attrs(status=result.status, message=result.message)
        _to_netcdf(ds, self.path)


class EdgeWriter:
    """NetCDF file of edge curves ``x(snapshot, point)``, ``y(snapshot, point)``.

    Snapshots are taken when the schedule fires; the result's edges (output times) are
    added at the end. Curves of different lengths are padded with NaN.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.snapshots: dict[float, np.ndarray] = {}

    def write(self, sim: Any) -> None:
        self.snapshots[float(sim.t)] = sim.edge.points.copy()

    def close(self, sim: Any, result: Any) -> None:
        snaps = {**self.snapshots, **{float(t): p for t, p in result.edges.items()}}
        times = sorted(snaps)
        n = max(len(snaps[t]) for t in times)
        x = np.full((len(times), n), np.nan)
        y = np.full((len(times), n), np.nan)
        for i, t in enumerate(times):
            p = snaps[t]
            x[i, : len(p)] = p[:, 0]
            y[i, : len(p)] = p[:, 1]
        ds = xr.Dataset(
            {"x": (("t", "point"), x), "y": (("t", "point"), y)},
            coords={"t": np.array(times)},
            attrs=dict(result.timeseries.attrs),
        )
        _to_netcdf(ds, self.path)


class VTKWriter:
    """ParaView files (``.vtu`` per call plus a ``.pvd`` series) of ``p``, ``u`` on the mesh.

    Uses :class:`ngsolve.VTKOutput` on the current (deformed) mesh; a new series part is
    started after each remesh.
    """

    def __init__(self, prefix: str | Path, subdivision: int = 1) -> None:
        self.prefix = Path(prefix)
        self.subdivision = subdivision
        self._vtk: Any = None
        self._mesh = None
        self._part = 0

    def write(self, sim: Any) -> None:
        import ngsolve as ngs

        d = sim.disc
        if self._vtk is None or self._mesh is not d.mesh:
            self._part += 1
            self._mesh = d.mesh
            self.prefix.parent.mkdir(parents=True, exist_ok=True)
            self._vtk = ngs.VTKOutput(
                d.mesh,
                coefs=[d.fields.p, d.fields.u],
                names=["p", "u"],
                filename=f"{self.prefix}_part{self._part}",
                subdivision=self.subdivision,
            )
        self._vtk.Do(time=float(sim.t))

    def close(self, sim: Any, result: Any) -> None:
        return None


def _to_netcdf(ds: xr.Dataset, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    try:
        ds.to_netcdf(tmp, engine="h5netcdf")
    except ImportError:  # h5netcdf without h5py: classic netCDF through SciPy
        tmp.unlink(missing_ok=True)
        ds.to_netcdf(tmp, engine="scipy")
    tmp.replace(path)
