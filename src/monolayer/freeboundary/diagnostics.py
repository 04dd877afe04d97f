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

# (the finger count lives with the analysis of edges; re-exported here, where the solver's
# ``fingers`` diagnostic has always taken it from)
from monolayer.analysis.crests import finger_count, periodic_prominences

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
