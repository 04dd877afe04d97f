"""Axisymmetric monolayers: discs :math:`0 \\le r \\le R` and rings
:math:`R_{in} \\le r \\le R_{out}` (derivations in ``docs/radial.md``).

* :mod:`~monolayer.radial.baseflow`: closed-form polarity and edge speeds;
* :mod:`~monolayer.radial.collocation`: an independent Chebyshev-collocation solution;
* :mod:`~monolayer.radial.kinematics`: radius trajectories and the critical radius.
"""

from __future__ import annotations

from monolayer.radial.baseflow import (
    disc_polarity,
    edge_speed,
    edge_speed_parts,
    ring_polarity,
    ring_speed_parts,
    ring_speeds,
)
from monolayer.radial.collocation import edge_speed_chebyshev, ring_speeds_chebyshev
from monolayer.radial.kinematics import (
    CriticalRadius,
    RadiusTrajectory,
    RingTrajectory,
    critical_radius,
    critical_radius_map,
    radius,
    ring_radii,
)

__all__ = [
    "disc_polarity",
    "ring_polarity",
    "edge_speed",
    "edge_speed_parts",
    "ring_speeds",
    "ring_speed_parts",
    "edge_speed_chebyshev",
    "ring_speeds_chebyshev",
    "radius",
    "RadiusTrajectory",
    "ring_radii",
    "RingTrajectory",
    "critical_radius",
    "CriticalRadius",
    "critical_radius_map",
]
