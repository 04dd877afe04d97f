"""Free-boundary (ALE finite-element) simulations of the monolayer edge.

The public entry point is :class:`Simulation`; its :meth:`~Simulation.run` returns a
:class:`SimulationResult` whose ``timeseries`` is an :class:`xarray.Dataset`.
"""

from __future__ import annotations

from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.schedules import (
    AtEnd,
    IterationInterval,
    TimeInterval,
    WallTimeInterval,
)
from monolayer.freeboundary.simulation import Simulation, SimulationError, SimulationResult
from monolayer.freeboundary.stepping import STEPPERS

__all__ = [
    "Simulation",
    "SimulationResult",
    "SimulationError",
    "EdgeCurve",
    "MeshSpec",
    "STEPPERS",
    "IterationInterval",
    "TimeInterval",
    "WallTimeInterval",
    "AtEnd",
]
