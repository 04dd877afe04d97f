"""Overflow-safe hyperbolic functions and divided differences of analytic functions.

The closed forms of the flat-front problem are built from ratios such as
``sinh(z y) / cosh(z L)`` with ``z L`` up to thousands, and from *divided differences*
``[f(a) - f(b)] / (a - b)`` that become 0/0 on resonance lines of parameter space
(e.g. ``beta = 2 Lambda^2``). Every function here accepts complex arguments with
``Re z >= 0`` (principal square roots), so that the same code serves the complex-step
derivative used for nearly coincident nodes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import vectorize
from numpy.typing import ArrayLike, NDArray

from monolayer.numerics.jitcache import CACHE
from monolayer.numerics.scalar import sinhc1, tanhc1

__all__ = [
    "sinhc",
    "tanhc",
    "sinh_over_cosh",
    "xcoth",
    "divided_difference",
]

# NumPy ufuncs of the compiled scalar kernels: one implementation of each series/branch.
_sinhc = vectorize(["float64(float64)", "complex128(complex128)"], cache=CACHE)(sinhc1.py_func)
_tanhc = vectorize(["float64(float64)", "complex128(complex128)"], cache=CACHE)(tanhc1.py_func)


def sinhc(z: ArrayLike) -> NDArray:
    """:math:`\\sinh(z)/z`, exact limit 1 at ``z = 0``; real or complex ``z``."""
    return _sinhc(np.asarray(z))


def tanhc(z: ArrayLike) -> NDArray:
    """:math:`\\tanh(z)/z` for ``Re z >= 0``, overflow-free, exact limit 1 at 0."""
    return _tanhc(np.asarray(z))


def xcoth(z: ArrayLike) -> NDArray:
    """:math:`z\\coth z = 1/\\mathrm{tanhc}(z)`, limit 1 at 0."""
    return 1.0 / tanhc(z)


def sinh_over_cosh(z: ArrayLike, y: ArrayLike, L: ArrayLike) -> NDArray:
    """:math:`\\sinh(z y)/\\cosh(z L)` for ``0 <= y <= L`` and ``Re z >= 0``, overflow-free."""
    z, y, L = np.broadcast_arrays(*(np.asarray(a) for a in (z, y, L)))
    return np.exp(z * (y - L)) * (1.0 - np.exp(-2.0 * z * y)) / (1.0 + np.exp(-2.0 * z * L))


def divided_difference(
    f: Callable[..., NDArray],
    a: ArrayLike,
    b: ArrayLike,
    scale: ArrayLike,
    *params: ArrayLike,
    close: float = 0.25,
    nodes: int = 10,
) -> NDArray:
    """First divided difference :math:`f[a,b] = (f(a) - f(b))/(a - b)` without cancellation.

    For ``|a - b| > close * scale`` the quotient is used as written. Closer nodes use the
    Hermite-Genocchi form

    .. math:: f[a, b] = \\int_0^1 f'(b + t (a - b))\\,dt,

    with Gauss-Legendre quadrature and :math:`f'` from a complex step,
    :math:`f'(s) = \\mathrm{Im} f(s + i h)/h`, which has no subtractive cancellation.
    ``f(s, *params)`` must be analytic in ``s`` near the real segment ``[a, b]`` and accept
    complex ``s``; ``scale`` is the distance over which ``f`` varies (its nearest
    singularity is assumed to be at least ``scale`` away), so the quadrature converges
    geometrically and the direct quotient loses at most ``eps / close`` to cancellation.

    Parameters
    ----------
    f : callable
        ``f(s, *params)``, vectorised and analytic in ``s``.
    a, b : array_like
        Real nodes.
    scale : array_like
        Positive variation scale of ``f`` near the nodes.
    *params : array_like
        Extra arguments of ``f``, broadcast with ``a``, ``b``, ``scale``.
    close : float
        Relative node distance below which the integral form is used.
    nodes : int
        Number of Gauss-Legendre nodes.
    """
    arrays = np.broadcast_arrays(*(np.asarray(v) for v in (a, b, scale, *params)))
    a, b, scale = (np.asarray(v, dtype=float) for v in arrays[:3])
    params = arrays[3:]
    diff = a - b
    near = np.abs(diff) <= close * scale
    out = np.empty(a.shape, dtype=float)
    far = ~near
    if np.any(far):
        pf = [p[far] for p in params]
        fa = f(a[far].astype(complex), *pf)
        fb = f(b[far].astype(complex), *pf)
        out[far] = np.real((fa - fb) / diff[far])
    if np.any(near):
        t, w = np.polynomial.legendre.leggauss(nodes)
        t = 0.5 * (t + 1.0)
        w = 0.5 * w
        an, bn, sn = a[near], b[near], scale[near]
        pn = [p[near][..., None] for p in params]
        s = bn[..., None] + t * (an - bn)[..., None]
        h = 1e-30 * sn[..., None]
        deriv = np.imag(f(s + 1j * h, *pn)) / h
        out[near] = deriv @ w
    return out
