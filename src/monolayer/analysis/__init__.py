"""Post-processing of edges and runs, the same for every engine and geometry.

The functions here work on point arrays (an edge as ``(N, 2)`` points, or a list of them
for several pieces) and on the ``timeseries.nc`` dataset of a run (``edge_x``, ``edge_y``,
``edge_n`` on ``t``); none of them imports a solver.

* :mod:`~monolayer.analysis.fingers`: the fingers of an edge, each with its length, width,
  spacing and tilt, and the front's mean, maximum and roughness
  (:func:`finger_statistics`), over a run (:func:`finger_statistics_dataset`);
* :mod:`~monolayer.analysis.spectrum`: the cosine spectrum of a strip's edge and the
  wavelength it selects (:func:`edge_spectrum`, :func:`spectrum_history`,
  :func:`finger_history`);
* :mod:`~monolayer.analysis.morphology`: retracting, harmonic or tip-splitting
  (:func:`classify`);
* :mod:`~monolayer.analysis.crests`: topographic prominences and the finger count of the
  solver's time series (:func:`finger_count`).

Importing this package is cheap: each name is imported from its module on first use.
"""

from __future__ import annotations

import importlib

__all__ = [
    "FingerStatistics",
    "finger_statistics",
    "finger_statistics_dataset",
    "split_pieces",
    "sheet_pieces",
    "finger_count",
    "periodic_prominences",
    "outer_edge",
    "edge_envelope",
    "edge_spectrum",
    "spectrum_history",
    "dominant_wavenumber",
    "mean_wavenumber",
    "mode_growth_rates",
    "finger_history",
    "linear_most_amplified",
    "Morphology",
    "classify",
    "harmonic_ratio_history",
    "result_timeseries",
]

_WHERE = {
    "FingerStatistics": "fingers",
    "finger_statistics": "fingers",
    "finger_statistics_dataset": "finger_runs",
    "split_pieces": "fingers",
    "sheet_pieces": "finger_runs",
    "finger_count": "crests",
    "periodic_prominences": "crests",
    "outer_edge": "spectrum",
    "edge_envelope": "spectrum",
    "edge_spectrum": "spectrum",
    "spectrum_history": "spectrum",
    "dominant_wavenumber": "spectrum",
    "mean_wavenumber": "spectrum",
    "mode_growth_rates": "spectrum",
    "finger_history": "spectrum",
    "linear_most_amplified": "spectrum",
    "Morphology": "morphology",
    "classify": "morphology",
    "harmonic_ratio_history": "morphology",
    "result_timeseries": "morphology",
}


def __getattr__(name: str) -> object:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"monolayer.analysis.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'monolayer.analysis' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
