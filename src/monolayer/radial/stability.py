r"""Linear stability of a disc to azimuthal edge modes: closed form by reciprocity.

The edge :math:`r = R + R_1\cos m\theta` perturbs the base state of
:mod:`monolayer.radial.baseflow` by (derivation in ``docs/radial.md``, Sec. 6; :math:`R_1 = 1`)

.. math::

    \mathbf p_1 = P(r)\cos m\theta\,\mathbf e_r + Q(r)\sin m\theta\,\mathbf e_\theta, \qquad
    \mathbf u_1 = U(r)\cos m\theta\,\mathbf e_r + V(r)\sin m\theta\,\mathbf e_\theta .

The polarity decouples into :math:`P \pm Q \propto I_{m\pm1}(\Lambda r)`,

.. math::

    P + Q = \Big(\frac mR - p_0'(R)\Big)\frac{I_{m+1}(\Lambda r)}{I_{m+1}(\Lambda R)},\qquad
    P - Q = -\Big(\frac mR + p_0'(R)\Big)\frac{I_{m-1}(\Lambda r)}{I_{m-1}(\Lambda R)},

and the velocity solves :math:`\mathcal L\mathbf u_1 = \alpha\nabla\cdot(\mathbf p\mathbf p)_1
- \mathbf p_1` (:math:`\mathcal L\mathbf u = \nabla\cdot(\nabla\mathbf u + \nabla\mathbf u^T)
- \beta\mathbf u`) with the edge tractions, transferred to :math:`r = R`,

.. math::

    \sigma^1_{rr}(R) = G_r = 1 - \beta u_0 - \frac{2u_0}{R^2} - \frac{\mathrm{Ca}\,m^2}{R^2},
    \qquad
    \sigma^1_{r\theta}(R) = G_\theta = -\frac mR\Big(\frac{2u_0}{R} + \frac{\mathrm{Ca}}R\Big),

(:math:`u_0 = u_0(R)`). The growth rate is :math:`\omega_m = u_0'(R) + U(R)`.

**Reciprocity.** :math:`\mathcal L` is self-adjoint, so for every regular homogeneous
solution :math:`\mathbf w = (W_r\cos m\theta, W_\theta\sin m\theta)`,
:math:`\mathcal L\mathbf w = 0`, Green's identity with the edge conditions gives

.. math::

    R\,[U\,t_r(\mathbf w) + V\,t_\theta(\mathbf w)]_R
      = R\,[W_rG_r + W_\theta G_\theta]_R
        + \alpha\!\int_0^R\! r\,p_0\,(2PW_r' + Q\,t_\theta(\mathbf w))\,dr
        + \int_0^R\! r\,(PW_r + QW_\theta)\,dr,

with the tractions :math:`t_r = 2W_r'`, :math:`t_\theta = W_\theta' - W_\theta/r - mW_r/r`.
Two test fields, :math:`\nabla(I_m(q_1r)\cos m\theta)` and
:math:`\nabla\times(I_m(q_2r)\sin m\theta\,\mathbf e_z)`, :math:`q_1^2 = \beta/2`,
:math:`q_2^2 = \beta`, give a :math:`2\times2` system for :math:`U(R), V(R)`. They coincide
as :math:`\beta\to0`; where :math:`\beta R^2/4 < m + 1` the second is replaced by their
difference over :math:`\beta`, summed as a power series (at :math:`\beta = 0`:
:math:`\nabla(r^{m+2}\cos m\theta) - 2\nabla\times(r^{m+2}\sin m\theta\,\mathbf e_z)`). The
integrals are composite Gauss-Legendre sums on panels graded into the edge layers. Only
one test field exists for :math:`m = 0` (:math:`V = 0`).

:math:`m = 1` is a rigid translation: the translated disc is a base state, so
:math:`U = -u_0'`, :math:`V = u_0/r` and :math:`\omega_1 = 0`. At :math:`\beta = 0` the
:math:`m = 1` problem is singular (a uniform velocity costs no force); :math:`\omega_1 = 0`
is its :math:`\beta\to0^+` limit and is returned there.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ive

from monolayer.radial.baseflow import _check_radii, _i_basis, _nodes, _parameters, edge_speed

__all__ = ["M_MAX", "growth_rate", "edge_velocity", "check_modes"]

#: Largest azimuthal mode number accepted.
M_MAX = 1000
# Below this value of ive(n, kR) the Bessel ratios are summed as power series instead.
_IVE_FLOOR = 1e-250
_SERIES_TOL = 1e-17
_SERIES_MAX_TERMS = 5000


# --- Bessel ratios -----------------------------------------------------------------------
def _series(n: int, x: NDArray) -> NDArray:
    """:math:`S_n(x) = {}_0F_1(;n+1;x^2/4) = n!\\,(2/x)^n I_n(x)` (all terms positive)."""
    z = 0.25 * np.asarray(x, dtype=float) ** 2
    term = np.ones_like(z)
    total = np.ones_like(z)
    for j in range(1, _SERIES_MAX_TERMS):
        term = term * z / (j * (n + j))
        total = total + term
        if np.all(term <= _SERIES_TOL * total):
            break
    return total


def _ratio(n: int, k: float, r: NDArray, R: float) -> tuple[NDArray, NDArray, NDArray]:
    """:math:`f = I_n(kr)/I_n(kR)` with :math:`f'` and :math:`f''` (``r > 0``).

    Exponentially scaled Bessel functions where :math:`I_n(kR)` is representable, else the
    power series :math:`(r/R)^n S_n(kr)/S_n(kR)` (large ``n``, small ``kR``: no underflow).
    """
    X = k * R
    x = k * r
    if X > 0 and ive(n, X) > _IVE_FLOOR:
        d = ive(n, X)
        e = np.exp(x - X)
        f = ive(n, x) / d * e
        df = n / r * f + k * ive(n + 1, x) / d * e
    else:
        SX = _series(n, np.array(X))
        f = (r / R) ** n * _series(n, x) / SX
        df = n / r * f + k * k * R / (2 * (n + 1)) * (r / R) ** (n + 1) * _series(n + 1, x) / SX
    d2f = k * k * f - df / r + n * n * f / r**2
    return f, df, d2f


def _difference_series(m: int, s: float, z: float, r: NDArray, R: float) -> tuple:
    """:math:`h = \\sum_{j\\ge1} c_j s^j z^{j-1} (r/R)^{m+2j}`, :math:`c_j = m!(m+1)/(j!(m+j)!)`,
    with :math:`h'`, :math:`h''`: :math:`[I_m(\\sqrt{s\\beta}\\,r)/(\\ldots) - r^m]/\\beta` up to a
    constant factor (:math:`z = \\beta R^2/4 < m + 1`, so the terms fall by ``1/(j+1)``)."""
    rho = r / R
    y = rho * rho
    t = s * y * rho**m
    h = np.zeros_like(r)
    dh = np.zeros_like(r)
    d2h = np.zeros_like(r)
    for j in range(1, _SERIES_MAX_TERMS):
        p = m + 2 * j
        h = h + t
        dh = dh + p * t / r
        d2h = d2h + p * (p - 1) * t / r**2
        t = t * s * z * y / ((j + 1) * (m + j + 1))
        if np.all(np.abs(t) <= _SERIES_TOL * np.abs(h)):
            break
    return h, dh, d2h


def _components(m: int, r: NDArray, phi: tuple, psi: tuple | None) -> tuple:
    """:math:`(W_r, W_\\theta, W_r', t_\\theta)` of :math:`\\nabla(f\\cos m\\theta) +
    \\nabla\\times(g\\sin m\\theta\\,\\mathbf e_z)`, ``phi = (f, f', f'')``, ``psi`` likewise."""
    f, df, d2f = phi
    g, dg, d2g = psi if psi is not None else (0.0, 0.0, 0.0)
    Wr = df + m * g / r
    Wt = -m * f / r - dg
    dWr = d2f + m * dg / r - m * g / r**2
    dWt = -m * df / r + m * f / r**2 - d2g
    return Wr, Wt, dWr, dWt - Wt / r - m * Wr / r


def _test_fields(m: int, beta: float, r: NDArray, R: float) -> list[tuple]:
    """The regular homogeneous solutions used as test fields (module docstring)."""
    q1, q2 = math.sqrt(0.5 * beta), math.sqrt(beta)
    z = 0.25 * beta * R * R
    series = z < m + 1
    if m == 0:
        phi = _difference_series(0, 0.5, z, r, R) if series else _ratio(0, q1, r, R)
        return [_components(0, r, phi, None)]
    first = _components(m, r, _ratio(m, q1, r, R), None)
    if series:
        h2 = _difference_series(m, 1.0, z, r, R)
        second = _components(m, r, _difference_series(m, 0.5, z, r, R), tuple(-v for v in h2))
    else:
        zero = (np.zeros_like(r),) * 3
        second = _components(m, r, zero, _ratio(m, q2, r, R))
    return [first, second]


# --- one mode, one radius ----------------------------------------------------------------
def edge_velocity(
    m: int, R: float, Lambda: float, beta: float, alpha: float, Ca: float = 0.0
) -> tuple[float, float]:
    """Edge values :math:`(U(R), V(R))` of the perturbation velocity for :math:`R_1 = 1`.

    Reciprocity with Bessel test fields (module docstring). Not defined for ``m = 1`` at
    ``beta = 0`` (rigid translations are free there); raises ``ValueError``.
    """
    m = int(m)
    if m == 1 and beta == 0.0:
        raise ValueError("m = 1 at beta = 0 is singular (free rigid translation)")
    k = m / R
    u0 = float(edge_speed(R, Lambda, beta, alpha, Ca))
    rate = Lambda + math.hypot(Lambda, k) + math.hypot(math.sqrt(beta), k) + 1.0 / R
    r, wq = _nodes(0.0, R, rate)
    ra = np.append(r, R)
    p0 = _i_basis(Lambda, r, R, R)[0]
    dp0R = float(_i_basis(Lambda, np.array(R), R, R)[1])
    S = (m / R - dp0R) * _ratio(m + 1, Lambda, r, R)[0]
    D = -(m / R + dp0R) * _ratio(abs(m - 1), Lambda, r, R)[0]
    P, Q = 0.5 * (S + D), 0.5 * (S - D)
    G_r = 1.0 - beta * u0 - 2.0 * u0 / R**2 - Ca * m * m / R**2
    G_t = -(m / R) * (2.0 * u0 + Ca) / R
    rows, rhs = [], []
    for Wr, Wt, dWr, tt in _test_fields(m, beta, ra, R):
        Wr, Wt, dWr, tt = (np.broadcast_to(v, ra.shape) for v in (Wr, Wt, dWr, tt))
        active = np.sum(wq * r * p0 * (2.0 * P * dWr[:-1] + Q * tt[:-1]))
        traction = np.sum(wq * r * (P * Wr[:-1] + Q * Wt[:-1]))
        rhs.append(R * (Wr[-1] * G_r + Wt[-1] * G_t) + alpha * active + traction)
        rows.append([2.0 * R * dWr[-1], R * tt[-1]])
    if m == 0:
        return float(rhs[0] / rows[0][0]), 0.0
    U, V = np.linalg.solve(np.array(rows), np.array(rhs))
    return float(U), float(V)


def _omega_point(m: int, R: float, Lambda: float, beta: float, alpha: float, Ca: float) -> float:
    if m == 1 and beta == 0.0:
        return 0.0
    U, _ = edge_velocity(m, R, Lambda, beta, alpha, Ca)
    return 0.5 * (alpha - Ca / R) + U


# --- public API --------------------------------------------------------------------------
def check_modes(m: ArrayLike) -> NDArray:
    """``m`` as an integer array, refusing non-integers, negatives and ``m > M_MAX``."""
    arr = np.asarray(m)
    if arr.dtype.kind not in "iuf" or not np.all(np.isfinite(arr)):
        raise ValueError("m must be finite integers")
    if np.any(arr != np.round(arr)):
        bad = arr.ravel()[arr.ravel() != np.round(arr.ravel())][0]
        raise ValueError(f"m must be integers, got {bad!r}")
    if np.any(arr < 0) or np.any(arr > M_MAX):
        raise ValueError(f"m must lie in [0, {M_MAX}]")
    return arr.astype(int)


def growth_rate(
    m: ArrayLike,
    R: ArrayLike,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
) -> NDArray:
    """Instantaneous growth rate :math:`\\omega_m(R) = (dR_1/dt)/R_1` of the edge mode
    :math:`R + R_1\\cos m\\theta` of a disc (vectorised over ``m`` and ``R``).

    .. math::

        \\frac{dR_1}{dt} = u_{1r}(R) + R_1\\,u_0'(R) = \\omega_m(R)\\,R_1,
        \\qquad u_0'(R) = \\frac{\\alpha - \\mathrm{Ca}/R}{2},

    the disc's analogue of the strip's eq. eqL1 (derivation in ``docs/radial.md``). ``m = 0``
    is a change of radius, :math:`\\omega_0 = d\\dot R/dR`; ``m = 1`` a translation,
    :math:`\\omega_1 = 0`. At :math:`\\Lambda = \\beta = \\alpha = 0`, for :math:`m \\ge 2`,
    :math:`\\omega_m = R(7 - m)/(8(m + 2)) - \\mathrm{Ca}\\,m/R` exactly. For large ``R`` with
    :math:`m = kR` it tends to :func:`monolayer.growth_rate` at :math:`L_0 = R` (for
    :math:`\\Lambda, \\beta > 0`) with an :math:`O(1/R)` correction.

    Parameters
    ----------
    m : array_like of int
        Mode numbers, ``0 <= m <= M_MAX``.
    R : array_like
        Disc radii (broadcast against ``m``).
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters (:math:`\\Lambda, \\beta, \\mathrm{Ca} \\ge 0`).

    Returns
    -------
    ndarray
        :math:`\\omega_m(R)` with the broadcast shape of ``m`` and ``R``.
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    m = check_modes(m)
    R = np.asarray(R, dtype=float)
    _check_radii("R", R)
    mb, Rb = np.broadcast_arrays(m, R)
    out = np.empty(mb.shape)
    for idx in np.ndindex(mb.shape):
        out[idx] = _omega_point(int(mb[idx]), float(Rb[idx]), Lambda, beta, alpha, Ca)
    return out
