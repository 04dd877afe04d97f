"""Closed-form growth rate of an edge mode on the flat front (exact exponential solution).

The edge :math:`y = L_0 + L_1\\cos kx` perturbs the base flow by
:math:`\\mathbf p_1 = (P\\sin kx, Q\\cos kx)`, :math:`\\mathbf u_1 = (A\\sin kx, B\\cos kx)`.
With :math:`L_1 = 1`, :math:`K^2 = k^2 + \\Lambda^2` and :math:`p_0` the base polarity,
the linearised problem on :math:`0 < y < L_0` is (derivation in ``docs/linear.md``)

.. math::

    P = k\\,\\frac{\\cosh K y}{\\cosh K L_0}, \\qquad
    Q = -p_0'(L_0)\\,\\frac{\\sinh K y}{\\sinh K L_0},

    A'' - (2k^2 + \\beta) A - k B' = \\alpha (p_0 P)' - P,

    2B'' - (k^2 + \\beta) B + k A' = \\alpha k\\, p_0 P + 2\\alpha (p_0 Q)' - Q,

with :math:`A'(0) = B(0) = 0` (mirror symmetry) and, at the edge transferred to
:math:`y = L_0`,

.. math::

    A' - kB = \\alpha k, \\qquad
    2B' = 1 - \\beta u_0(L_0) - 2\\alpha p_0'(L_0) - \\mathrm{Ca}\\,k^2 .

The kinematic condition (eq. eqL1) gives the growth rate
:math:`\\omega = u_0'(L_0) + B(L_0) = \\alpha/2 + B(L_0)`.

The solution is a sum of exponentials: homogeneous modes with
:math:`s_1^2 = k^2 + \\beta/2` (irrotational) and :math:`s_2^2 = k^2 + \\beta` (solenoidal),
and particular solutions at the forcing exponents :math:`K, K \\pm \\Lambda`. Every
exponential is normalised by its value at the edge, so nothing overflows for large
:math:`k L_0` or :math:`\\Lambda L_0`.

The closed form has removable singularities: :math:`\\beta = 0` (:math:`s_1 = s_2`),
:math:`\\Lambda \\to 0` (:math:`K \\pm \\Lambda` merge), and resonances
:math:`m = s_j` of a forcing exponent with a homogeneous one (e.g. :math:`\\beta = \\Lambda^2`,
:math:`\\beta = 2\\Lambda^2`). The edge response is an analytic function of
:math:`(\\Lambda^2, \\beta)`, so near those sets it is evaluated as its mean over small circles
in the complex :math:`\\Lambda^2` and/or :math:`\\beta` planes (Cauchy's mean-value theorem,
spectrally accurate with 8 points), where the closed form has no cancellation.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from monolayer.baseflow import edge_speed_point
from monolayer.numerics.jitcache import CACHE
from monolayer.numerics.scalar import T1, T_divided1, coth1, expm1_1, tanh1, tanhc1

__all__ = ["growth_rate", "edge_response"]

# Contour means are used where the closed form would lose more than ~1/_FLAG_RES digits to
# cancellation at a resonance m = s_j (loss ~ (m^2 + s^2)/|m^2 - s^2|), or where
# Lambda L < _FLAG_LAM (loss ~ 1/(Lambda L) from the merging exponents K +- Lambda).
# _RADIUS is the relative radius of the circles, _NCIRCLE the number of points on each.
_FLAG_RES = 1e-3
_FLAG_LAM = 0.05
_RADIUS = 1e-2
_NCIRCLE = 8
_JIT = {"cache": CACHE, "nogil": True}
# Below k L0 = _K_SERIES the growth rate is its k -> 0 limit to round-off (_omega_point).
_K_SERIES = 1e-10


@njit(**_JIT)
def _particular(m, f, g, k, beta, s1sq, s2sq, tm):
    """Edge data of the particular solution for forcing (f cosh my, g sinh my)/cosh mL.

    Trial (a cosh my, b sinh my)/cosh mL; returns (A' - kB, 2B', B) at y = L.
    """
    m2 = m * m
    k2 = k * k
    D = 2.0 * (m2 - s1sq) * (m2 - s2sq)
    a = (f * (2.0 * m2 - k2 - beta) + k * m * g) / D
    b = (g * (m2 - 2.0 * k2 - beta) - k * m * f) / D
    return (a * m - k * b) * tm, 2.0 * b * m, b * tm


@njit(**_JIT)
def edge_response(k, L, lam2, beta, alpha):
    """Edge value :math:`B(L_0) = R_0 + R_x g_x + R_y g_y` of the linear problem (scalar).

    :math:`R_0` is the response to the body forcing (polarity traction and active stress)
    with zero edge data; :math:`R_x, R_y` the responses to unit data in the edge conditions
    :math:`A' - kB = g_x`, :math:`2B' = g_y`. Pure closed form; ``lam2`` (:math:`\\Lambda^2`)
    and ``beta`` may be complex (as used by the contour mean).
    """
    lam = np.sqrt(lam2)
    K = np.sqrt(k * k + lam2)
    s1sq = k * k + 0.5 * beta
    s2sq = k * k + beta
    lam_coth = 1.0 / (tanhc1(lam * L) * L)  # p0'(L) = Lambda coth(Lambda L)
    cothK = coth1(K * L)

    # Edge-normalised forcing amplitudes; rho_pm = cosh(m_pm L)/(sinh(Lambda L) cosh(K L)).
    eK = np.exp(-2.0 * K * L)
    eL = np.exp(-2.0 * lam * L)
    den = -expm1_1(-2.0 * lam * L) * (1.0 + eK)
    rho_p = 2.0 * (1.0 + eK * eL) / den
    rho_m = 2.0 * (eL + eK) / den
    m_p = K + lam
    m_m = k * k / (K + lam)  # = K - Lambda without cancellation for Lambda >> k
    ak = alpha * k

    # -P in x, -Q in y (traction of the perturbed polarity)
    bx, by, bL = _particular(K, -k + 0.0 * K, lam_coth * cothK, k, beta, s1sq, s2sq, tanh1(K * L))
    # alpha (p0 P)' in x; alpha k p0 P + 2 alpha (p0 Q)' in y, exponents K + Lambda, K - Lambda
    x2, y2, l2 = _particular(
        m_p,
        0.5 * ak * m_p * rho_p,
        (0.5 * ak * k - alpha * lam_coth * m_p * cothK) * rho_p,
        k,
        beta,
        s1sq,
        s2sq,
        tanh1(m_p * L),
    )
    x3, y3, l3 = _particular(
        m_m,
        -0.5 * ak * m_m * rho_m,
        (-0.5 * ak * k + alpha * lam_coth * m_m * cothK) * rho_m,
        k,
        beta,
        s1sq,
        s2sq,
        tanh1(m_m * L),
    )
    bx += x2 + x3
    by += y2 + y3
    bL += l2 + l3

    # Homogeneous modes normalised by cosh(s_j L):
    #   mode 1: (A, B) = (k cosh s1 y, -s1 sinh s1 y),  mode 2: (s2 cosh s2 y, -k sinh s2 y).
    # In the 2x2 edge system beta factors out of numerator and denominator through
    #   s1 t2 - s2 t1 = -(beta/2) s1 s2 T[s2^2, s1^2],   T(s) = tanh(sqrt(s) L)/sqrt(s),
    # which removes the degeneracy s1 = s2 at beta = 0 (docs/linear.md).
    # Divided by s2, with tanh(s L)/s = T(s^2): no 0/0 or underflow of s^2 as k -> 0.
    T12 = T_divided1(s2sq, s1sq, L)
    T2 = T1(s2sq, L)
    den_h = T2 + k * k * T12
    Rx = -0.5 * k * T12 / den_h
    Ry = 0.5 * T1(s1sq, L) * T2 / den_h
    R0 = bL - Rx * bx - Ry * by
    return R0, Rx, Ry


@njit(**_JIT)
def _edge_response_regular(k, L, lam2, beta, alpha):
    """Real edge response, with contour means near removable singularities.

    Near a resonance or for small Lambda L the response is the mean over circles in the
    complex Lambda^2 and/or beta planes (8 points each, angle sets offset from each other
    and from the real axis so no point sits on a resonance line).
    """
    lam = np.sqrt(lam2)
    K = np.sqrt(k * k + lam2)
    flag_lam = lam * L < _FLAG_LAM
    flag_beta = False
    for m in (K, K + lam, K - lam):
        for s in (k * k + 0.5 * beta, k * k + beta):
            if abs(m * m - s) < _FLAG_RES * (m * m + s):
                flag_beta = True
    if not (flag_lam or flag_beta):
        return edge_response(k, L, lam2, beta, alpha)
    n_lam = _NCIRCLE if flag_lam else 1
    n_beta = _NCIRCLE if flag_beta else 1
    r_lam = _RADIUS / (L * L) if flag_lam else 0.0
    r_beta = _RADIUS * (k * k + beta) if flag_beta else 0.0
    R0 = Rx = Ry = 0.0
    for i in range(n_lam):
        zl = lam2 + r_lam * np.exp(2j * np.pi * (i + 0.25) / _NCIRCLE)
        for j in range(n_beta):
            zb = beta + r_beta * np.exp(2j * np.pi * (j + 0.5) / _NCIRCLE)
            a, b, c = edge_response(k + 0j, L, zl, zb, alpha + 0j)
            R0 += a.real
            Rx += b.real
            Ry += c.real
    n = n_lam * n_beta
    return R0 / n, Rx / n, Ry / n


@njit(**_JIT)
def _omega_point(k, L, Lambda, beta, alpha, Ca):
    # omega is even and analytic in k: omega(k) = omega(0) + omega_2 k^2 + O(k^4), with
    # |omega_2| of order L^2 (no length of the problem exceeds L). Below k L = _K_SERIES the
    # k^2 term is under 1e-20 of the O(1) terms, so the two-term series is its first term,
    # read off the closed form at k L = _K_SERIES (where it keeps every digit: the
    # particular solutions' denominators ~ k^4 underflow only below k L ~ 1e-77).
    k = max(k, _K_SERIES / L)
    R0, Rx, Ry = _edge_response_regular(k, L, Lambda * Lambda, beta, alpha)
    u0 = edge_speed_point(L, Lambda, beta, alpha)
    lam_coth = 1.0 / (tanhc1(Lambda * L) * L)
    gx = alpha * k
    gy = 1.0 - beta * u0 - 2.0 * alpha * lam_coth - Ca * k * k
    return 0.5 * alpha + R0 + Rx * gx + Ry * gy


@njit(parallel=True, **_JIT)
def _omega_loop_parallel(k, L, Lambda, beta, alpha, Ca, out):
    for i in prange(k.size):
        out[i] = _omega_point(k[i], L[i], Lambda[i], beta[i], alpha[i], Ca[i])


@njit(**_JIT)
def _omega_loop(k, L, Lambda, beta, alpha, Ca, out):
    for i in range(k.size):
        out[i] = _omega_point(k[i], L[i], Lambda[i], beta[i], alpha[i], Ca[i])


#: Largest Lambda / max(k, sqrt(beta), 1/L0) :func:`growth_rate` accepts (see there).
MAX_LAMBDA_RATIO = 1e4

# Threads pay off only for large arrays; small calls (ODE right-hand sides, sweep jobs in
# worker processes) stay on one thread to avoid oversubscribing the cores.
_PARALLEL_MIN_SIZE = 50_000


def growth_rate(
    k: ArrayLike,
    L0: ArrayLike,
    Lambda: ArrayLike,
    beta: ArrayLike,
    alpha: ArrayLike,
    Ca: ArrayLike = 0.0,
) -> NDArray:
    """Growth rate :math:`\\omega(k, L_0)` of the edge mode :math:`L_1 e^{ikx}` (eq. eqL1).

    :math:`dL_1/dt = \\omega L_1` with
    :math:`\\omega = \\partial_y u_0(L_0) + u_{1y}(L_0)/L_1` for the flat front of half-width
    :math:`L_0` (the base state depends on time only through :math:`L_0`); see the module
    docstring for the linear problem solved. Surface tension (``Ca > 0``) enters through the
    edge stress :math:`-\\mathrm{Ca}\\,\\kappa\\,\\mathbf n`, :math:`\\kappa = k^2 L_1`, and
    stabilises short waves.

    Parameters
    ----------
    k : array_like
        Wavenumber, > 0.
    L0 : array_like
        Front half-width, > 0.
    Lambda, beta, alpha, Ca : array_like
        Dimensionless parameters (:math:`\\Lambda, \\beta, \\mathrm{Ca} \\ge 0`).

    Returns
    -------
    ndarray
        :math:`\\omega`, with the broadcast shape of the inputs.

    Raises
    ------
    ValueError
        For non-finite or out-of-range inputs, and for
        :math:`\\Lambda > 10^4 \\max(k, \\sqrt\\beta, 1/L_0)` (``MAX_LAMBDA_RATIO``), where
        :math:`\\omega = O(1/\\Lambda)` is a difference of :math:`O(1)` terms of the closed form
        and fewer than about 8 digits would be right.

    Examples
    --------
    >>> round(float(growth_rate(1e-3, 1.0, 0.0, 0.0, 0.0)), 6)  # omega(k -> 0) = 1/3
    0.333333
    """
    arrays = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (k, L0, Lambda, beta, alpha, Ca))
    )
    shape = arrays[0].shape
    # Copies: numba must not see read-only broadcast views (writeable-flag deprecation).
    k, L0, Lambda, beta, alpha, Ca = (np.array(a, order="C").ravel() for a in arrays)
    for name, v in (
        ("k", k),
        ("L0", L0),
        ("Lambda", Lambda),
        ("beta", beta),
        ("alpha", alpha),
        ("Ca", Ca),
    ):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"growth_rate: {name} must be finite")
    if np.any(k <= 0):
        raise ValueError("growth_rate: k must be > 0")
    if np.any(L0 <= 0):
        raise ValueError("growth_rate: L0 must be > 0")
    if np.any(Lambda < 0) or np.any(beta < 0) or np.any(Ca < 0):
        raise ValueError("growth_rate: Lambda, beta and Ca must be >= 0")
    if np.any(L0 < 1e-100):
        raise ValueError("growth_rate: L0 must be >= 1e-100 (1/L0^2 overflows below)")
    # omega ~ 1/Lambda for large Lambda is the difference of O(1) terms of the closed form:
    # refuse where that cancellation (~ eps (Lambda/scale)^2) leaves fewer than ~8 digits.
    with np.errstate(divide="ignore", over="ignore"):
        ratio = Lambda / np.maximum(np.maximum(k, np.sqrt(beta)), 1.0 / L0)
    if np.any(ratio > MAX_LAMBDA_RATIO):
        i = int(np.argmax(ratio))
        raise ValueError(
            f"growth_rate: Lambda = {Lambda[i]:g} is {ratio[i]:.3g} times the largest of "
            f"k, sqrt(beta), 1/L0 (limit {MAX_LAMBDA_RATIO:g}); the closed form loses "
            "accuracy there (omega ~ 1/Lambda is a difference of O(1) terms)"
        )
    out = np.empty(k.size)
    loop = _omega_loop_parallel if k.size >= _PARALLEL_MIN_SIZE else _omega_loop
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        loop(k, L0, Lambda, beta, alpha, Ca, out)
    if not np.all(np.isfinite(out)):
        i = int(np.flatnonzero(~np.isfinite(out))[0])
        raise ValueError(
            f"growth_rate: omega overflows float64 at k = {k[i]:g}, L0 = {L0[i]:g}, "
            f"Lambda = {Lambda[i]:g}, beta = {beta[i]:g}, alpha = {alpha[i]:g}, Ca = {Ca[i]:g}"
        )
    return out.reshape(shape)
