"""Free-boundary (ALE finite-element) simulations of the monolayer edge.

The public entry point is :class:`Simulation`; its :meth:`~Simulation.run` returns a
:class:`SimulationResult` whose ``timeseries`` is an :class:`xarray.Dataset`.
"""

from __future__ import annotations

from monolayer.freeboundary.config import RunConfig, load_config
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.geometry import Disc, GeometryError, Ring, Strip
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.result import RunStatus, SimulationError, SimulationResult
from monolayer.freeboundary.runstate import RunState
from monolayer.freeboundary.schedules import (
    AtEnd,
    AtOutputTimes,
    IterationInterval,
    TimeInterval,
    WallTimeInterval,
    Writer,
)
from monolayer.freeboundary.simulation import Simulation
from monolayer.freeboundary.stepping import STEPPERS

__all__ = [
    "Simulation",
    "SimulationResult",
    "SimulationError",
    "RunStatus",
    "RunState",
    "RunConfig",
    "load_config",
    "Writer",
    "AtOutputTimes",
    "EdgeCurve",
    "Strip",
    "Disc",
    "Ring",
    "GeometryError",
    "MeshSpec",
    "STEPPERS",
    "IterationInterval",
    "TimeInterval",
    "WallTimeInterval",
    "AtEnd",
]
