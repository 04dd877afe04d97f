"""Diagnostics of an edge curve: perturbation amplitude, mean front, area, fingers.

With the edge heights :math:`h(0)` and :math:`h(\\pi/k)` at the two mirrors, the perturbation
amplitude of the paper (eqn initial, :math:`L = L_0 - L_1\\cos kx`) is

.. math::

    L_1 = \\tfrac12\\,[h(\\pi/k) - h(0)], \\qquad
    L_1^{\\cos} = -\\frac{2k}{\\pi}\\int_0^{\\pi/k} h(x)\\cos(kx)\\,dx,

the second defined while the edge is a graph :math:`y = h(x)` (NaN otherwise). The mean
front position is the area of the half-cell over its width, :math:`\\bar L = A k/\\pi`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "amplitude_L1",
    "cosine_amplitude",
    "polygon_area",
    "finger_count",
    "periodic_prominences",
]


def amplitude_L1(points: NDArray[np.float64]) -> float:
    """:math:`L_1 = (h(\\pi/k) - h(0))/2` from the ordered edge points."""
    return 0.5 * float(points[-1, 1] - points[0, 1])


def cosine_amplitude(points: NDArray[np.float64], k: float) -> float:
    """:math:`-\\tfrac{2k}{\\pi}\\int h\\cos kx\\,dx` (Simpson on vertex/midpoint triples).

    ``points`` alternate vertex, midpoint, vertex, ... (2N+1 points, as sampled from a P2
    edge); if their count is even, the trapezoidal rule is used. NaN if not a graph.
    """
    x, y = points[:, 0], points[:, 1]
    if np.any(np.diff(x) <= 0):
        return float("nan")
    g = y * np.cos(k * x)
    if len(x) % 2 == 1:
        x0, x1, x2 = x[:-2:2], x[1:-1:2], x[2::2]
        g0, g1, g2 = g[:-2:2], g[1:-1:2], g[2::2]
        # Simpson with an off-centre midpoint: exact for quadratics on [x0, x2]
        H = x2 - x0
        t = (x1 - x0) / H
        w0, w1, w2 = _quadratic_weights(t)
        integral = float(np.sum(H * (w0 * g0 + w1 * g1 + w2 * g2)))
    else:
        integral = float(np.trapezoid(g, x))
    return -2.0 * k / np.pi * integral


def _quadratic_weights(t: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
    """Weights of :math:`\\int_0^1 q` for the quadratic through 0, t, 1."""
    w1 = 1.0 / (6.0 * t * (1.0 - t))
    w0 = (3.0 * t - 1.0) / (6.0 * t)
    w2 = (2.0 - 3.0 * t) / (6.0 * (1.0 - t))
    return w0, w1, w2


def polygon_area(points: NDArray[np.float64]) -> float:
    """Area between the polyline edge, the mirrors and :math:`y = 0` (shoelace)."""
    x = np.concatenate([points[:, 0], [points[-1, 0], 0.0]])
    y = np.concatenate([points[:, 1], [0.0, 0.0]])
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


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
