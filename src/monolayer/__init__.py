"""monolayer: physics of spreading epithelial monolayers.

The continuum active-polar-fluid model of a cell sheet spreading on a substrate
(Trenado, Bonilla & Martinez-Calvo): flat-front base flow, critical contractility,
time-dependent linear stability and free-boundary simulations of edge fingering.
"""

from __future__ import annotations

from monolayer._version import __version__
from monolayer.baseflow import (
    FrontTrajectory,
    base_flow,
    critical_alpha,
    edge_speed,
    front_position,
    long_time_speed,
    polarity_profile,
    wetting_state,
)
from monolayer.linear.amplitude import AmplitudeResult, perturbation_amplitude
from monolayer.linear.chebyshev import growth_rate_chebyshev
from monolayer.linear.direct2d import growth_rate_2d
from monolayer.linear.exact import growth_rate
from monolayer.linear.stability import LinearStability, MostUnstable, most_unstable_map
from monolayer.parameters import ParameterRangeWarning, Parameters, PhysicalParameters

__all__ = [
    "__version__",
    "Parameters",
    "PhysicalParameters",
    "ParameterRangeWarning",
    "base_flow",
    "polarity_profile",
    "edge_speed",
    "front_position",
    "FrontTrajectory",
    "long_time_speed",
    "critical_alpha",
    "wetting_state",
    "growth_rate",
    "growth_rate_chebyshev",
    "growth_rate_2d",
    "perturbation_amplitude",
    "AmplitudeResult",
    "LinearStability",
    "MostUnstable",
    "most_unstable_map",
    "Simulation",
    "SimulationResult",
    "SimulationError",
    "MeshSpec",
    "EdgeCurve",
    "Strip",
    "Disc",
    "Ring",
    "radial",
]

# The free-boundary solver imports NGSolve (about a second): load it on first use only.
_LAZY = {
    name: "monolayer.freeboundary"
    for name in ("Simulation", "SimulationResult", "SimulationError", "MeshSpec", "EdgeCurve")
}
_LAZY.update({name: "monolayer.freeboundary.geometry" for name in ("Strip", "Disc", "Ring")})


def __getattr__(name: str):
    if name == "radial":  # discs and rings: imported on first use (scipy.special, solve_ivp)
        import importlib

        return importlib.import_module("monolayer.radial")
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'monolayer' has no attribute {name!r}")


# Last: rebinds the attribute ``monolayer.sweep`` from the subpackage to the function
# (``monolayer.sweep.runner`` etc. still import through sys.modules).
from monolayer.sweep import sweep  # noqa: E402

__all__ += ["sweep"]
