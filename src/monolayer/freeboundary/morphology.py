"""Moved: the morphology of a strip run is :mod:`monolayer.analysis.morphology`.

This module re-exports its names so that code written against earlier versions keeps
working; new code should import from :mod:`monolayer.analysis.morphology`.
"""

from __future__ import annotations

from monolayer.analysis.morphology import *  # noqa: F403
from monolayer.analysis.morphology import (  # noqa: F401
    FRONT_TOL,
    HARMONIC,
    K_BAND,
    MORPHOLOGIES,
    OVERTAKE,
    PERSIST,
    RETRACTING,
    TIP_SPLITTING,
    UNCLASSIFIED,
    Morphology,
    classify,
    harmonic_ratio_history,
    result_timeseries,
)
from monolayer.analysis.morphology import __all__ as __all__  # noqa: F401
