"""Compiled scalar kernels of the stable hyperbolic functions (numba).

One implementation of each function, valid for ``float64`` and ``complex128`` arguments
with ``Re z >= 0`` (principal square roots). :mod:`monolayer.numerics.special` wraps them
as NumPy ufuncs; the closed-form solvers call them directly inside compiled loops.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from monolayer.numerics.jitcache import CACHE

__all__ = [
    "tanhc1",
    "sinhc1",
    "tanh1",
    "coth1",
    "expm1_1",
    "lam_coth1",
    "T1",
    "dT1",
    "T_divided1",
]

_JIT = {"cache": CACHE, "nogil": True, "fastmath": False}

# 5-point Gauss-Legendre rule on [0, 1].
_GL_X, _GL_W = np.polynomial.legendre.leggauss(5)
GL_T = 0.5 * (_GL_X + 1.0)
GL_W = 0.5 * _GL_W


@njit(**_JIT)
def tanhc1(z):
    """tanh(z)/z; Taylor series (A&S 4.5.64) below |z| = 0.1."""
    if abs(z) < 0.1:
        w = z * z
        return 1.0 + w * (
            -1 / 3
            + w
            * (
                2 / 15
                + w * (-17 / 315 + w * (62 / 2835 + w * (-1382 / 155925 + w * 21844 / 6081075)))
            )
        )
    e = np.exp(-2.0 * z)
    return (1.0 - e) / (1.0 + e) / z


@njit(**_JIT)
def sinhc1(z):
    """sinh(z)/z; Taylor series below |z| = 0.3."""
    if abs(z) < 0.3:
        w = z * z
        out = 1.0 / 6227020800.0  # 1/13!
        for n in (11, 9, 7, 5, 3):
            out = out * w + 1.0 / _factorial(n)
        return out * w + 1.0
    return np.sinh(z) / z


@njit(**_JIT)
def _factorial(n):
    f = 1.0
    for i in range(2, n + 1):
        f *= i
    return f


@njit(**_JIT)
def tanh1(z):
    """tanh(z) without overflow for large Re z (exactly 1 in double precision beyond 20).

    ``-expm1(-2z)/(1 + e^{-2z})``: the numerator ``1 - e^{-2z}`` written as an ``expm1``
    keeps every digit for small ``|z|`` (``(1 - e)/(1 + e)`` loses ``log10(1/|z|)`` of them,
    all of them below ``|z| = 1e-16``).
    """
    if z.real > 20.0:
        return 1.0 + 0.0 * z.imag  # (z may be inf; 0 * inf is nan)
    return -expm1_1(-2.0 * z) / (1.0 + np.exp(-2.0 * z))


@njit(**_JIT)
def expm1_1(z):
    """exp(z) - 1 without cancellation, real or complex: 2 e^{z/2} sinh(z/2) near 0."""
    if abs(z) > 0.5:
        return np.exp(z) - 1.0
    return 2.0 * np.exp(0.5 * z) * np.sinh(0.5 * z)


@njit(**_JIT)
def coth1(z):
    """coth(z) without overflow for large Re z (exactly 1 in double precision beyond 20)."""
    if z.real > 20.0:
        return 1.0 + 0.0 * z.imag  # (z may be inf; 0 * inf is nan)
    e = np.exp(-2.0 * z)
    return (1.0 + e) / (-expm1_1(-2.0 * z))


@njit(**_JIT)
def lam_coth1(lam, L):
    """lam coth(lam L) (= 1/L at lam = 0); no subnormal 1/(lam L) for huge lam L."""
    x = lam * L
    if abs(x) < 1.0:
        return 1.0 / (tanhc1(x) * L)
    return lam * coth1(x)


@njit(**_JIT)
def T1(s, L):
    """T(s) = tanh(sqrt(s) L)/sqrt(s), an even (hence analytic) function of sqrt(s).

    ``tanh(z)/sqrt(s)`` for ``|z| >= 1``, so that huge ``L`` (``z`` = inf) gives ``1/sqrt(s)``.
    """
    r = np.sqrt(s)
    z = r * L
    if abs(z) < 1.0:
        return L * tanhc1(z)
    return tanh1(z) / r


@njit(**_JIT)
def dT1(s, L):
    """dT/ds, with the Taylor series of d/dw[tanh(sqrt w)/sqrt w] near s = 0."""
    x = np.sqrt(s) * L
    if abs(x) < 0.1:
        w = x * x
        series = -1 / 3 + w * (
            4 / 15
            + w * (-51 / 315 + w * (248 / 2835 + w * (-6910 / 155925 + w * 131064 / 6081075)))
        )
        return L**3 * series
    e = np.exp(-2.0 * x)
    th = (1.0 - e) / (1.0 + e)
    r = np.sqrt(s)
    if x.real > 40.0:  # sech^2 x < 1e-34: dropped (and x = inf for huge L gives no nan)
        return -th / (2.0 * s * r)
    sech2 = 4.0 * e / (1.0 + e) ** 2
    return (x * sech2 - th) / (2.0 * s * r)  # = L^3 (x sech^2 x - tanh x)/(2 x^3)


@njit(**_JIT)
def T_divided1(a, b, L):
    """Divided difference T[a, b] = (T(a) - T(b))/(a - b) without cancellation.

    Direct quotient when the nodes are farther apart than a tenth of the variation scale
    ``max(|a|, |b|) + 1/L^2`` (at most one digit lost); otherwise the Hermite-Genocchi
    integral of T' on the segment by 5-point Gauss-Legendre. T is analytic within about
    one scale of the segment (nearest pole at s = -pi^2/(4 L^2)), so the rule's error is
    below 40**-10 relative.
    """
    d = a - b
    scale = max(abs(a), abs(b)) + 1.0 / (L * L)
    if abs(d) >= 0.1 * scale:
        return (T1(a, L) - T1(b, L)) / d
    acc = 0.0 * d
    for i in range(5):
        acc += GL_W[i] * dT1(b + GL_T[i] * d, L)
    return acc
