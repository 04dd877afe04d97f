"""Level-set functions of the initial tissue shapes: :math:`\\Omega = \\{\\phi < 0\\}`.

Each helper returns an NGSolve :class:`~ngsolve.CoefficientFunction` of the background
coordinates that is negative in the tissue, zero on its edge and, at least on the edge, a
signed distance (:math:`|\\nabla\\phi| = 1` on :math:`\\Gamma`), so that the discrete
normal :math:`\\mathbf n = \\nabla\\phi/|\\nabla\\phi|` and the level-set mesh adaptation
see a well-scaled function:

* :func:`flat_front`: :math:`\\phi = y - L_0` (exact distance);
* :func:`cosine_front`: the perturbed strip edge :math:`y = L(x) = L_0 + a\\cos kx`,

  .. math::

      \\phi = \\frac{y - L(x)}{\\sqrt{1 + L'(x)^2}},

  whose zero set is the edge exactly and whose gradient is the unit normal on it (a distance
  to first order in the distance: :math:`\\phi = d + O(\\kappa d^2)`);
* :func:`disc`: :math:`\\phi = \\sqrt{x^2 + y^2} - R` (exact distance).

:func:`cosine_front_distance` is the exact signed distance to the cosine edge, for NumPy
arrays of points (foot points by Newton's method), against which redistancing is checked.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction

__all__ = ["flat_front", "cosine_front", "disc", "cosine_front_distance"]


def _finite(name: str, value: float, positive: bool = False) -> float:
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0):
        raise ValueError(
            f"{name} must be a finite number{' > 0' if positive else ''}, got {value!r}"
        )
    return v


def flat_front(L0: float) -> CoefficientFunction:
    """:math:`\\phi = y - L_0`: the flat front of half-width :math:`L_0`."""
    import ngsolve as ngs

    return ngs.y - _finite("L0", L0, positive=True)


def cosine_front(L0: float, amplitude: float, k: float) -> CoefficientFunction:
    """:math:`\\phi = (y - L_0 - a\\cos kx)/\\sqrt{1 + (a k \\sin kx)^2}`.

    The strip edge :math:`y = L_0 + a\\cos kx` (crest at :math:`x = 0` for :math:`a > 0`;
    the paper's initial edge eq. initial is :math:`a = -L_{1,0}`).
    """
    import ngsolve as ngs

    L0 = _finite("L0", L0, positive=True)
    a = _finite("amplitude", amplitude)
    k = _finite("k", k, positive=True)
    slope = -a * k * ngs.sin(k * ngs.x)
    return (ngs.y - L0 - a * ngs.cos(k * ngs.x)) / ngs.sqrt(1.0 + slope * slope)


def disc(R: float, centre: tuple[float, float] = (0.0, 0.0)) -> CoefficientFunction:
    """:math:`\\phi = |\\mathbf x - \\mathbf c| - R`: the disc of radius ``R``."""
    import ngsolve as ngs

    R = _finite("R", R, positive=True)
    cx, cy = (_finite("centre", c) for c in centre)
    return ngs.sqrt((ngs.x - cx) ** 2 + (ngs.y - cy) ** 2) - R


def cosine_front_distance(
    x: ArrayLike, y: ArrayLike, L0: float, amplitude: float, k: float, iterations: int = 30
) -> NDArray[np.float64]:
    """Exact signed distance to the edge :math:`y = L_0 + a\\cos kx` (negative below it).

    The foot point :math:`s` minimises :math:`(x - s)^2 + (y - L(s))^2`; Newton's method on
    :math:`F(s) = (s - x) + (L(s) - y) L'(s) = 0` from :math:`s = x`, which converges for
    points closer to the edge than its smallest radius of curvature :math:`1/(a k^2)`.

    Raises
    ------
    ValueError
        If Newton's method has not converged to 1e-13 after ``iterations`` steps.
    """
    L0 = _finite("L0", L0, positive=True)
    a = _finite("amplitude", amplitude)
    k = _finite("k", k, positive=True)
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    s = np.array(x, dtype=float)
    for _ in range(int(iterations)):
        L = L0 + a * np.cos(k * s)
        dL = -a * k * np.sin(k * s)
        d2L = -a * k * k * np.cos(k * s)
        F = (s - x) + (L - y) * dL
        dF = 1.0 + dL * dL + (L - y) * d2L
        step = F / dF
        s = s - step
        if np.all(np.abs(step) < 1e-13):
            break
    else:
        raise ValueError("cosine_front_distance: Newton's method did not converge")
    L = L0 + a * np.cos(k * s)
    dist = np.hypot(x - s, y - L)
    return np.where(y < L0 + a * np.cos(k * x), -dist, dist)
