"""Finger statistics over a run: :func:`~monolayer.analysis.fingers.finger_statistics` of
the stored edge at every output time, as an ``xarray.Dataset`` on ``t``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from monolayer.analysis.fingers import FingerStatistics, finger_statistics, split_pieces

__all__ = ["SUMMARIES", "PER_FINGER", "sheet_pieces", "finger_statistics_dataset"]

#: Per-time summaries of :func:`finger_statistics_dataset`: name, long name.
SUMMARIES = {
    "count": "number of fingers of the edge (finger_statistics)",
    "count_per_period": "fingers per period 2W (inside ones twice, on a mirror once)",
    "length_mean": "mean finger length (tip to the chord of its troughs)",
    "length_median": "median finger length",
    "length_max": "largest finger length",
    "width_mean": "mean finger width (between the walls at half the length)",
    "spacing_mean": "mean distance along x between neighbouring tips",
    "tilt_abs_mean": "mean |tilt| of the fingers' axes from the y axis (degrees)",
    "front_mean": "mean front: area under the edge over the width",
    "front_max": "largest y of the edge",
    "roughness": "rms deviation of y from the mean front",
    "prominence": "threshold delta of the crests",
}

#: Per-finger variables of :func:`finger_statistics_dataset` (padded with NaN on ``finger``).
PER_FINGER = {
    "finger_length": "lengths",
    "finger_width": "widths",
    "finger_spacing": "spacings",
    "finger_tilt": "tilts",
}


def sheet_pieces(
    points: NDArray[np.float64], mirrors: tuple[float, ...], rtol: float = 1e-8
) -> list[NDArray[np.float64]]:
    """The curves of stored edge points (separated by rows of NaN) that are edges of the
    sheet: each end within ``rtol * max(1, |m|)`` of a mirror line :math:`x = m` or of the
    midline :math:`y = 0` (holes and islands, closed curves, left out). Without mirrors,
    every curve of at least 3 points."""
    curves = [c for c in split_pieces(points) if len(c) >= 3]
    if not mirrors:
        return curves
    tol = rtol * max(1.0, *(abs(m) for m in mirrors))

    def anchored(q: NDArray) -> bool:
        return abs(q[1]) <= tol or any(abs(q[0] - m) <= tol for m in mirrors)

    return [c for c in curves if anchored(c[0]) and anchored(c[-1])]


def finger_statistics_dataset(dataset: xr.Dataset, prominence: float | None = None) -> xr.Dataset:
    """:func:`finger_statistics` of a run's edge at every output time, as a Dataset on ``t``.

    Parameters
    ----------
    dataset
        A run's ``timeseries.nc`` layout (``edge_x``, ``edge_y``, ``edge_n`` on ``t``, the
        curves after the first separated by rows of NaN). For a strip run (attribute ``k``)
        the mirrors are :math:`x = 0` and :math:`x = W = \\pi/k` and the edge is the curves
        with each end on a mirror or on the midline :math:`y = 0` (the sheet's pieces; holes
        and islands left out); without ``k``, every curve, no mirrors.
    prominence
        The threshold :math:`\\delta` of every time (default: each edge's own,
        :data:`PROMINENCE_SPACINGS` times its median point spacing).

    Returns
    -------
    xarray.Dataset
        On ``t``: the summaries of :data:`SUMMARIES` (``count``, ``count_per_period``,
        ``length_mean``, ``length_median``, ``length_max``, ``width_mean``,
        ``spacing_mean``, ``tilt_abs_mean``, ``front_mean``, ``front_max``,
        ``roughness``, ``prominence``; NaN statistics where there is no finger) and, on
        ``(t, finger)`` padded with NaN beyond ``count``, the fingers' ``finger_length``,
        ``finger_width``, ``finger_spacing``, ``finger_tilt``, ``finger_tip_x``,
        ``finger_tip_y`` and ``finger_on_mirror`` (1 or 0), in the order of
        :func:`finger_statistics`. Attributes: the run's, and ``mirrors``.

    Raises
    ------
    ValueError
        For a disc or ring run (their fingers point along the radius: rotate the edge
        first) or a dataset without edges.
    """
    kind = dataset.attrs.get("geometry_kind")
    if kind in ("disc", "ring"):
        raise ValueError(
            f"a {kind} run: its fingers point along the radius, not towards +y "
            "(finger_statistics measures a strip's front)"
        )
    for name in ("edge_x", "edge_y", "edge_n"):
        if name not in dataset:
            raise ValueError(f"the dataset has no variable {name!r} (no edge curves)")
    mirrors: tuple[float, ...] = ()
    if "k" in dataset.attrs:
        mirrors = (0.0, math.pi / float(dataset.attrs["k"]))
    ex, ey = dataset["edge_x"].values, dataset["edge_y"].values
    counts = np.asarray(dataset["edge_n"].values, dtype=int)
    stats: list[FingerStatistics | None] = []
    for i, n in enumerate(counts):
        pieces = sheet_pieces(np.column_stack([ex[i, :n], ey[i, :n]]), mirrors)
        stats.append(
            finger_statistics(pieces, prominence, mirrors=mirrors or None) if pieces else None
        )
    T = len(stats)
    width = max([s.count for s in stats if s is not None], default=0)
    summary = {name: np.full(T, np.nan) for name in SUMMARIES}
    per = {name: np.full((T, width), np.nan) for name in PER_FINGER}
    tip_x, tip_y, mirror = (np.full((T, width), np.nan) for _ in range(3))
    for i, s in enumerate(stats):
        if s is None:
            continue
        c = s.count
        summary["count"][i] = c
        summary["count_per_period"][i] = s.count_per_period if mirrors else np.nan
        summary["front_mean"][i] = s.mean
        summary["front_max"][i] = s.max
        summary["roughness"][i] = s.roughness
        summary["prominence"][i] = s.prominence
        if c:
            summary["length_mean"][i] = float(np.nanmean(s.lengths))
            summary["length_median"][i] = float(np.nanmedian(s.lengths))
            summary["length_max"][i] = float(np.nanmax(s.lengths))
            summary["width_mean"][i] = float(np.nanmean(s.widths))
            summary["tilt_abs_mean"][i] = float(np.nanmean(np.abs(s.tilts)))
            if np.any(np.isfinite(s.spacings)):
                summary["spacing_mean"][i] = float(np.nanmean(s.spacings))
        for name, attr in PER_FINGER.items():
            per[name][i, :c] = getattr(s, attr)
        tip_x[i, :c], tip_y[i, :c] = s.tips[:, 0], s.tips[:, 1]
        mirror[i, :c] = s.on_mirror
    data: dict[str, Any] = {
        name: ("t", summary[name], {"long_name": long}) for name, long in SUMMARIES.items()
    }
    for name, attr in PER_FINGER.items():
        data[name] = (("t", "finger"), per[name], {"long_name": f"{attr} of the fingers"})
    data["finger_tip_x"] = (("t", "finger"), tip_x, {"long_name": "x of the tips"})
    data["finger_tip_y"] = (("t", "finger"), tip_y, {"long_name": "y of the tips"})
    data["finger_on_mirror"] = (("t", "finger"), mirror, {"long_name": "tip on a mirror"})
    attrs = dict(dataset.attrs)
    attrs["mirrors"] = ", ".join(f"{m:.17g}" for m in mirrors) if mirrors else "none"
    attrs["definitions"] = "monolayer.analysis.fingers (docs/morphology.md, Finger statistics)"
    return xr.Dataset(data, coords={"t": dataset["t"].values}, attrs=attrs)
