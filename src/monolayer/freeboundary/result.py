"""What a free-boundary run returns: its status, its diagnostics and its last good edge.

One status vocabulary for runs everywhere (the :class:`SimulationResult`, the NetCDF
attributes ``status``/``success``/``message``, figure and sweep records), as in
:func:`scipy.integrate.solve_ivp`: an integer :class:`RunStatus`, ``success = status >= 0``
and a ``message`` saying why the run stopped.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from monolayer.freeboundary.area_budget import AREA_DIAGNOSTICS
from monolayer.freeboundary.edge import EdgeCurve

__all__ = ["RunStatus", "SimulationResult", "SimulationError", "DIAGNOSTICS", "status_name"]

#: Diagnostics recorded at every accepted step, with their descriptions.
DIAGNOSTICS = {
    "dt": "accepted step size",
    "L1": "(h(pi/k) - h(0))/2 (NaN once the sheet has split at its midline)",
    "L1_cos": "-(2k/pi) int h cos(kx) dx (NaN when the edge is not a graph)",
    "L_mean": "mean front position, (area + hole_area - island_area) k/pi",
    "area": "area of the tissue in the half-cell",
    "speed_min": "smallest edge normal speed u.n",
    "speed_max": "largest edge normal speed u.n",
    "fingers": "crests of the edge per wavelength 2 pi/k (NaN once the sheet has split)",
    "min_quality": "smallest element shape quality (1 equilateral, <= 0 inverted)",
    "n_nodes": "mesh vertices",
    "remeshes": "remeshes so far",
    "n_holes": "cell-free holes in the half-cell (topology changes)",
    "hole_area": "their total area (L_mean counts it: the front is the outer edge)",
    "n_islands": "pieces of tissue pinched off (topology changes)",
    "island_area": "their total area (not in L_mean)",
    "n_pieces": "pieces of the sheet reaching the mirrors (> 1 once split at the midline)",
    **AREA_DIAGNOSTICS,
}


class RunStatus(enum.IntEnum):
    """How a run ended (``success`` is ``status >= 0``)."""

    FAILED = -1
    """The solver broke down (the message gives the diagnosis); last good state kept."""
    REACHED_END = 0
    """The run reached ``t_end``."""
    STOPPED = 1
    """A stop criterion, a contact, an interrupt or a limit ended the run before ``t_end``."""


def status_name(status: int) -> str:
    """``"failed"``, ``"reached_end"`` or ``"stopped"``."""
    return RunStatus(int(np.sign(status))).name.lower()


class SimulationError(RuntimeError):
    """A simulation could not start or continue (carries the diagnosis)."""


@dataclass
class SimulationResult:
    """Outcome of :meth:`Simulation.run <monolayer.freeboundary.Simulation.run>`.

    Attributes
    ----------
    timeseries : xarray.Dataset
        Diagnostics on coordinate ``t`` (every accepted step, or exactly the output times).
    steps : xarray.Dataset
        Diagnostics at every accepted step.
    edges : dict of float to (N, 2) array
        Edge points at the output times (or at the start and end).
    status : int
        A :class:`RunStatus`: 0 reached ``t_end``; 1 stopped by a criterion; -1 failed.
    message : str
        Why the run stopped.
    edge : EdgeCurve
        Last good edge.
    t : float
        Time of the last good edge.
    stats : dict
        Steps, rejected steps, right-hand-side evaluations, remeshes and timings.
    """

    timeseries: xr.Dataset
    steps: xr.Dataset
    edges: dict[float, NDArray[np.float64]]
    status: int
    message: str
    edge: EdgeCurve
    t: float
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Whether the run ended without a failure (``status >= 0``)."""
        return self.status >= 0

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"SimulationResult(status={int(self.status)}, t={self.t:.6g}, "
            f"steps={s.get('steps')}, rejected={s.get('rejected')}, "
            f"remeshes={s.get('remeshes')}, message={self.message!r})"
        )


def diagnostics_dataset(rows: list[dict[str, float]], attrs: dict[str, Any]) -> xr.Dataset:
    """Rows of diagnostics (``t`` and :data:`DIAGNOSTICS`, or a disc's or ring's
    :data:`~monolayer.freeboundary.shaped.SHAPED_DIAGNOSTICS`) as a dataset on ``t``."""
    from monolayer.freeboundary.shaped import SHAPED_DIAGNOSTICS

    t = np.array([r["t"] for r in rows])
    shaped = bool(rows) and "R_mean" in rows[0]
    described = SHAPED_DIAGNOSTICS if shaped else DIAGNOSTICS
    data = {
        key: ("t", np.array([r.get(key, np.nan) for r in rows]), {"long_name": desc})
        for key, desc in described.items()
    }
    return xr.Dataset(data, coords={"t": t}, attrs=attrs)
