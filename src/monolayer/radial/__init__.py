"""Axisymmetric monolayers: discs :math:`0 \\le r \\le R` and rings
:math:`R_{in} \\le r \\le R_{out}` (derivations in ``docs/radial.md``).

* :mod:`~monolayer.radial.baseflow`: closed-form polarity and edge speeds;
* :mod:`~monolayer.radial.collocation`: an independent Chebyshev-collocation solution;
* :mod:`~monolayer.radial.kinematics`: radius trajectories and the critical radius;
* :mod:`~monolayer.radial.stability`, :mod:`~monolayer.radial.stability_collocation`,
  :mod:`~monolayer.radial.amplitude`: linear stability of a disc to azimuthal edge modes.
"""

from __future__ import annotations

from monolayer.radial.amplitude import (
    DiscAmplitudeResult,
    MostUnstableMode,
    most_unstable_mode,
    perturbation_amplitude,
)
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
from monolayer.radial.ring_stability import (
    RingGrowthRates,
    ring_growth_matrix,
    ring_growth_rates,
)
from monolayer.radial.ring_stability_collocation import ring_growth_matrix_chebyshev
from monolayer.radial.stability import growth_rate
from monolayer.radial.stability_collocation import growth_rate_chebyshev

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
    "growth_rate",
    "growth_rate_chebyshev",
    "perturbation_amplitude",
    "DiscAmplitudeResult",
    "most_unstable_mode",
    "MostUnstableMode",
    "ring_growth_matrix",
    "ring_growth_matrix_chebyshev",
    "ring_growth_rates",
    "RingGrowthRates",
]
