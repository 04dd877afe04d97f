"""Moved: the wavelength selection of a strip run is :mod:`monolayer.analysis.spectrum`.

This module re-exports its names so that code written against earlier versions keeps
working; new code should import from :mod:`monolayer.analysis.spectrum`.
"""

from __future__ import annotations

from monolayer.analysis.spectrum import *  # noqa: F403
from monolayer.analysis.spectrum import (  # noqa: F401
    FINGER_PROMINENCE,
    _check_strip,
    _outer_edges,
    dominant_wavenumber,
    edge_envelope,
    edge_spectrum,
    finger_history,
    linear_most_amplified,
    mean_wavenumber,
    mode_growth_rates,
    outer_edge,
    spectrum_history,
)
from monolayer.analysis.spectrum import __all__ as __all__  # noqa: F401
