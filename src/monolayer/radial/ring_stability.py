r"""Linear stability of a ring to azimuthal edge modes: reciprocity with I and K test fields.

Edges :math:`r = R_{out} + A\cos m\theta` and :math:`r = R_{in} + B\cos m\theta` of the ring
of :mod:`monolayer.radial.baseflow` (derivation in ``docs/radial.md``, Sec. 7). The fields of
Sec. 6 are linear in :math:`(A, B)`, and

.. math::

    \frac{d}{dt}\begin{pmatrix}A\\B\end{pmatrix} = M_m\begin{pmatrix}A\\B\end{pmatrix},\qquad
    M_m = \begin{pmatrix} u_0'(R_{out}) + U_A(R_{out}) & U_B(R_{out}) \\
                          U_A(R_{in}) & u_0'(R_{in}) + U_B(R_{in}) \end{pmatrix},

:math:`U_A` (:math:`U_B`) the radial perturbation velocity of the unit outer (inner)
displacement, :math:`2u_0'(R_{out}) = \alpha - \mathrm{Ca}/R_{out}`,
:math:`2u_0'(R_{in}) = \alpha + \mathrm{Ca}/R_{in}`.

**Polarity.** :math:`P \pm Q = a_\pm I_{m\pm1}(\Lambda r) + b_\pm K_{m\pm1}(\Lambda r)` with
:math:`P = -p_0'(R_e)`, :math:`Q = m\,n_r/R_e` at the displaced edge (:math:`n_r = +1` outside,
:math:`-1` at the hole) and :math:`P = Q = 0` at the other.

**Reciprocity.** For every homogeneous :math:`\mathbf w = (W_r\cos m\theta, W_\theta\sin m\theta)`
on the ring (Green's identity with the edge normal :math:`\pm\mathbf e_r`),

.. math::

    \Big[r\,(U t_r(\mathbf w) + V t_\theta(\mathbf w))\Big]_{R_{in}}^{R_{out}}
      = \Big[r\,(W_rG_r + W_\theta G_\theta)\Big]_{R_{in}}^{R_{out}}
        + \alpha\!\int r\,p_0\,(2PW_r' + Q\,t_\theta(\mathbf w))\,dr
        + \int r\,(PW_r + QW_\theta)\,dr,

:math:`(G_r, G_\theta)` the first-order edge stress
(:func:`~monolayer.radial.ring_stability_collocation.edge_forcing` at the displaced edge,
zero at the other). The four test fields :math:`\nabla(I_m(q_1r)\cos m\theta)`,
:math:`\nabla\times(I_m(q_2r)\sin m\theta\,\mathbf e_z)` and the same with :math:`K_m`
(:math:`q_1^2 = \beta/2`, :math:`q_2^2 = \beta`) give a :math:`4\times4` system for
:math:`U, V` at both edges (two fields and :math:`U` alone for :math:`m = 0`). This needs
:math:`\beta > 0` (at :math:`\beta = 0` the I and K pairs coincide) and Bessel functions that
are representable; elsewhere :func:`ring_growth_matrix` uses the collocation of
:mod:`monolayer.radial.ring_stability_collocation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ive, kve

from monolayer.radial.baseflow import _check_ring, _nodes, _parameters, _Ring, ring_speeds
from monolayer.radial.ring_stability_collocation import (
    _check_ring_mode,
    edge_forcing,
    ring_growth_matrix_chebyshev,
)
from monolayer.radial.stability import _components, check_modes

__all__ = [
    "RingGrowthRates",
    "ring_growth_matrix",
    "ring_growth_matrix_reciprocity",
    "ring_growth_rates",
]

_SMALL_ARG = 1e-8
# Condition number beyond which the reciprocity system is refused.
_COND_MAX = 1e8


def _bessel_pair(n: int, k: float, r: NDArray, R_in: float, R_out: float) -> tuple:
    """``((f, f', f''), (g, g', g''))``: :math:`f = I_n(kr)/I_n(kR_{out})`,
    :math:`g = K_n(kr)/K_n(kR_{in})` (powers, and ``1 + ln(r/R_in)`` for ``n = 0``, as
    :math:`k \\to 0`)."""
    if k * R_out < _SMALL_ARG:
        if n == 0:
            f, df = np.ones_like(r), np.zeros_like(r)
            g, dg = 1.0 + np.log(r / R_in), 1.0 / r
        else:
            f, df = (r / R_out) ** n, n / r * (r / R_out) ** n
            g, dg = (R_in / r) ** n, -n / r * (R_in / r) ** n
    else:
        x = k * r
        dI, dK = ive(n, k * R_out), kve(n, k * R_in)
        if not (np.isfinite(dI) and dI > 0 and np.isfinite(dK) and dK > 0):
            raise ValueError(f"Bessel functions of order {n} at k = {k:g} not representable")
        eI, eK = np.exp(x - k * R_out), np.exp(k * R_in - x)
        f = ive(n, x) / dI * eI
        df = n / r * f + k * ive(n + 1, x) / dI * eI
        g = kve(n, x) / dK * eK
        dg = n / r * g - k * kve(n + 1, x) / dK * eK
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(g))):
            raise ValueError(f"Bessel functions of order {n} at k = {k:g} not representable")
    d2f = k * k * f - df / r + n * n * f / r**2
    d2g = k * k * g - dg / r + n * n * g / r**2
    return (f, df, d2f), (g, dg, d2g)


def _two_point(basis: tuple, left: float, right: float) -> NDArray:
    """``a f + b g`` with the given values at both ends (``basis`` values at the nodes and
    at ``R_in``, ``R_out`` appended last)."""
    (f, _, _), (g, _, _) = basis
    A = np.array([[f[-2], g[-2]], [f[-1], g[-1]]])
    a, b = np.linalg.solve(A, [left, right])
    return a * f[:-2] + b * g[:-2]


def _edge_velocities(
    m: int, R_in: float, R_out: float, Lambda: float, beta: float, alpha: float, Ca: float
) -> NDArray:
    """``X[j] = (U(R_out), V(R_out), U(R_in), V(R_in))`` of the unit displacement of the
    outer (``j = 0``) or inner (``j = 1``) edge."""
    if not beta > 0:
        raise ValueError("reciprocity needs beta > 0 (the I and K test fields coincide at 0)")
    k = m / R_in
    rate = Lambda + math.hypot(Lambda, k) + math.hypot(math.sqrt(beta), k) + 1.0 / R_in
    r, wq = _nodes(R_in, R_out, rate)
    ra = np.concatenate([r, [R_in, R_out]])
    pol = _Ring(R_in, R_out, Lambda)
    p0 = pol(r)[0]
    dp0 = [float(pol(np.array(R))[1]) for R in (R_out, R_in)]
    u_in, u_out = (float(v) for v in ring_speeds(R_in, R_out, Lambda, beta, alpha, Ca))
    forcing = [
        edge_forcing(m, R_out, True, u_out, beta, Ca),
        edge_forcing(m, R_in, False, u_in, beta, Ca),
    ]
    sum_basis = _bessel_pair(m + 1, Lambda, ra, R_in, R_out)
    dif_basis = _bessel_pair(abs(m - 1), Lambda, ra, R_in, R_out)
    q1, q2 = math.sqrt(0.5 * beta), math.sqrt(beta)
    fields = []
    for phi in _bessel_pair(m, q1, ra, R_in, R_out):
        fields.append(_components(m, ra, phi, None))
    if m > 0:
        zero = (np.zeros_like(ra),) * 3
        for psi in _bessel_pair(m, q2, ra, R_in, R_out):
            fields.append(_components(m, ra, zero, psi))
    fields = [tuple(np.broadcast_to(v, ra.shape) for v in w) for w in fields]
    rows = []
    for _, _, dWr, tt in fields:
        rows.append([2 * R_out * dWr[-1], R_out * tt[-1], -2 * R_in * dWr[-2], -R_in * tt[-2]])
    A = np.array(rows)
    if m == 0:
        A = A[:, [0, 2]]
    row = 1.0 / np.max(np.abs(A), axis=1)
    col = 1.0 / np.max(np.abs(A * row[:, None]), axis=0)
    A = A * row[:, None] * col[None, :]  # equilibrated: the I and K rows differ in scale
    cond = np.linalg.cond(A)
    if not cond < _COND_MAX:
        raise ValueError(f"reciprocity system ill-conditioned (cond {cond:.1e})")
    out = np.zeros((2, 4))
    for j in range(2):
        R_e = (R_out, R_in)[j]
        n_r, G_r, G_t = forcing[j]
        vals = [(-dp0[j] + m * n_r / R_e), (-dp0[j] - m * n_r / R_e)]  # P + Q, P - Q
        ends = [(0.0, v) if j == 0 else (v, 0.0) for v in vals]
        S = _two_point(sum_basis, *ends[0])
        D = _two_point(dif_basis, *ends[1])
        P, Q = 0.5 * (S + D), 0.5 * (S - D)
        sign = 1.0 if j == 0 else -1.0
        idx = -1 if j == 0 else -2
        rhs = []
        for Wr, Wt, dWr, tt in fields:
            active = np.sum(wq * r * p0 * (2.0 * P * dWr[:-2] + Q * tt[:-2]))
            traction = np.sum(wq * r * (P * Wr[:-2] + Q * Wt[:-2]))
            edge = sign * R_e * (Wr[idx] * G_r + Wt[idx] * G_t)
            rhs.append(edge + alpha * active + traction)
        x = col * np.linalg.solve(A, row * np.array(rhs))
        out[j] = x if m > 0 else [x[0], 0.0, x[1], 0.0]
    return out


def ring_growth_matrix_reciprocity(
    m: int, R_in: float, R_out: float, Lambda: float, beta: float, alpha: float, Ca: float = 0.0
) -> NDArray:
    """:math:`M_m(R_{in}, R_{out})` by reciprocity (module docstring); ``beta > 0`` only."""
    m, R_in, R_out = int(m), float(R_in), float(R_out)
    _check_ring_mode(m, R_in, R_out, beta)
    X = _edge_velocities(m, R_in, R_out, Lambda, beta, alpha, Ca)
    return np.array(
        [
            [0.5 * (alpha - Ca / R_out) + X[0, 0], X[1, 0]],
            [X[0, 2], 0.5 * (alpha + Ca / R_in) + X[1, 2]],
        ]
    )


def _matrix_point(m, R_in, R_out, Lambda, beta, alpha, Ca, method) -> NDArray:  # noqa: ANN001
    if method == "chebyshev":
        return ring_growth_matrix_chebyshev(m, R_in, R_out, Lambda, beta, alpha, Ca)
    if method == "reciprocity":
        return ring_growth_matrix_reciprocity(m, R_in, R_out, Lambda, beta, alpha, Ca)
    if method != "auto":
        raise ValueError(f"method must be 'auto', 'reciprocity' or 'chebyshev', got {method!r}")
    if beta > 0:
        try:
            return ring_growth_matrix_reciprocity(m, R_in, R_out, Lambda, beta, alpha, Ca)
        except ValueError:
            pass
    return ring_growth_matrix_chebyshev(m, R_in, R_out, Lambda, beta, alpha, Ca)


def ring_growth_matrix(
    m: ArrayLike,
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    method: str = "auto",
) -> NDArray:
    """Instantaneous growth matrix of the edge modes of a ring (vectorised over ``m``).

    .. math::

        \\frac{d}{dt}\\begin{pmatrix}A\\\\B\\end{pmatrix} = M_m(R_{in}, R_{out})
        \\begin{pmatrix}A\\\\B\\end{pmatrix}

    for the edges :math:`r = R_{out} + A\\cos m\\theta`, :math:`r = R_{in} + B\\cos m\\theta`
    (derivation in ``docs/radial.md``, Sec. 7). ``m = 0`` is the Jacobian of
    :func:`ring_speeds` in :math:`(R_{out}, R_{in})`; ``m = 1`` has :math:`M(1, 1)^T = 0`
    (a translated ring). As :math:`R_{in}\\to0`, :math:`M_{00}` tends to the disc's
    :func:`growth_rate` like :math:`R_{in}`.

    Parameters
    ----------
    m : array_like of int
        Mode numbers, ``0 <= m <= M_MAX`` (``m = 1`` needs ``beta > 0``).
    R_in, R_out : float
        Radii, ``0 < R_in < R_out``.
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters (:math:`\\Lambda, \\beta, \\mathrm{Ca} \\ge 0`).
    method : {"auto", "reciprocity", "chebyshev"}
        ``"auto"``: reciprocity where it applies (``beta > 0``, representable Bessel
        functions, a well-conditioned system), else collocation.

    Returns
    -------
    ndarray
        Shape ``m.shape + (2, 2)``; rows and columns ordered (outer, inner).
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    _check_ring(np.asarray(float(R_in)), np.asarray(float(R_out)))
    mm = check_modes(m)
    out = np.empty(mm.shape + (2, 2))
    for idx in np.ndindex(mm.shape):
        out[idx] = _matrix_point(
            int(mm[idx]), float(R_in), float(R_out), Lambda, beta, alpha, Ca, method
        )
    return out


@dataclass(frozen=True)
class RingGrowthRates:
    """Eigenvalues ``omega`` of :math:`M_m` (largest real part first) and unit eigenvectors
    ``vectors[:, i]`` in (outer ``A``, inner ``B``) components, largest component positive."""

    m: int
    R_in: float
    R_out: float
    omega: NDArray
    vectors: NDArray = field(repr=False)
    matrix: NDArray = field(repr=False)


def ring_growth_rates(
    m: int,
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    method: str = "auto",
) -> RingGrowthRates:
    """The two growth rates of mode ``m`` of a ring: eigenvalues of
    :func:`ring_growth_matrix` with their eigenvectors (real when they are real)."""
    M = ring_growth_matrix(int(m), R_in, R_out, Lambda, beta, alpha, Ca, method)
    w, v = np.linalg.eig(M)
    order = np.argsort(-w.real, kind="stable")
    w, v = w[order], v[:, order]
    if np.all(w.imag == 0):
        w, v = w.real, v.real
    for i in range(2):
        j = int(np.argmax(np.abs(v[:, i])))
        v[:, i] = v[:, i] / np.linalg.norm(v[:, i]) * np.sign(v[j, i].real)
    return RingGrowthRates(int(m), float(R_in), float(R_out), w, v, M)
