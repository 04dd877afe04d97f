"""Crests of an edge: topographic prominences and the finger count of the time series.

:func:`finger_count` is the solver's recorded ``fingers`` diagnostic (the crests per
wavelength :math:`2\\pi/k` of a half-cell edge whose prominence exceeds a threshold) and the
count of :func:`monolayer.analysis.spectrum.finger_history`; its numbers do not change. The
measurement of each finger's length, width, spacing and tilt is
:func:`monolayer.analysis.fingers.finger_statistics`, which defines a finger by its two
neighbouring troughs instead of by its prominence (the relation is in its docstring).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["finger_count", "periodic_prominences"]


def finger_count(
    points: NDArray[np.float64], prominence: float = 0.0, *, rtol: float = 1e-9
) -> int:
    """Number of fingers per wavelength :math:`2\\pi/k`: crests of the edge height.

    The edge (the half-cell :math:`0 \\le x \\le \\pi/k`, ordered by arclength) is mirrored
    about :math:`x = 0` to one full period :math:`2\\pi/k`, and the crests of the height
    :math:`y` along the curve are counted periodically. A crest counts when its topographic
    prominence exceeds ``prominence``: going down from the crest, the height of the highest
    col (saddle) that leads to a higher crest, or to the lowest point of the period for the
    highest crest. Crests of equal height are ordered by their position along the curve, so
    of two equal crests separated by a dip (e.g. mirror images either side of a dip on a
    mirror line) one keeps the depth of the dip as its prominence. A plateau (equal heights at
    adjacent points) is one crest. Differences of less than ``rtol * max|y|`` are round-off:
    the threshold is ``max(prominence, rtol * max|y|)``, so a flat edge, also with round-off
    noise, has no fingers and a nearly flat cosine has one. The edge need not be a graph.

    Parameters
    ----------
    points
        Ordered edge points, shape ``(N, 2)``, from :math:`x = 0` to :math:`x = \\pi/k`.
    prominence
        Minimum prominence of a counted crest (same units as ``points``).
    rtol
        Round-off level relative to the largest height.
    """
    y = np.asarray(points, dtype=float)[:, 1]
    period = np.concatenate([y[::-1], y[1:-1]])  # x = pi/k -> 0 -> pi/k, periodic
    threshold = max(float(prominence), rtol * float(np.abs(period).max(initial=0.0)))
    return int(np.count_nonzero(periodic_prominences(period) > threshold))


def periodic_prominences(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """Topographic prominence of every crest of the periodic sequence ``z`` (0 elsewhere).

    The level is lowered from the top (union-find over the points in order of decreasing
    height, ties in index order): a point whose neighbours are both still above water starts
    an island; where two islands meet, at a col of height :math:`z_c`, the one with the lower
    top (the later one for equal tops) ends and its top gets :math:`z_\\text{top} - z_c`.
    The last island, the highest crest, gets :math:`\\max z - \\min z`. Points of a plateau
    join the island of its first point and get 0.
    """
    z = np.asarray(z, dtype=float)
    n = len(z)
    prom = np.zeros(n)
    if n == 0:
        return prom
    order = np.argsort(-z, kind="stable")
    rank = np.empty(n, dtype=np.intp)
    rank[order] = np.arange(n)
    parent = np.full(n, -1, dtype=np.intp)  # -1: still under water
    top = np.arange(n)  # at an island's root: its highest point

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = int(parent[i])
        return i

    for i in order:
        parent[i] = i
        for j in ((i - 1) % n, (i + 1) % n):
            if parent[j] < 0:
                continue
            a, b = root(int(i)), root(int(j))
            if a == b:
                continue
            hi, lo = (a, b) if rank[top[a]] < rank[top[b]] else (b, a)
            prom[top[lo]] = z[top[lo]] - z[i]
            parent[lo] = hi
    prom[order[0]] = z[order[0]] - z[order[-1]]
    return prom
