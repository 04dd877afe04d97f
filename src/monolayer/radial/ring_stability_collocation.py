r"""Chebyshev collocation of a ring's azimuthal perturbation problem (an independent check).

The ring :math:`R_{in} \le r \le R_{out}` with edges :math:`r = R_{out} + A\cos m\theta` and
:math:`r = R_{in} + B\cos m\theta` (``docs/radial.md``, Sec. 7). The perturbation fields are
linear in :math:`(A, B)`; the unit-:math:`A` and unit-:math:`B` problems are collocated
separately, with the equations of :mod:`monolayer.radial.stability_collocation` (each
multiplied by :math:`r^2/(r^2 + c^2)`) and, at an edge :math:`R_e` carrying the unit
displacement,

.. math::

    P = -p_0'(R_e),\quad Q = \frac{m\,n_r}{R_e},\quad
    2U' - 2\alpha p_0P = G_r,\quad V' - \frac VR_e - \frac{mU}{R_e} - \alpha p_0Q = G_\theta,

    G_r = -\sigma^{0\prime}_{rr}(R_e) - \mathrm{Ca}\,\kappa_1,\qquad
    G_\theta = -\frac m{R_e}\big(\sigma^0_{\theta\theta} - \sigma^0_{rr}\big)_{R_e},

(:math:`n_r = +1`, :math:`\kappa_1 = (m^2 - 1)/R_{out}^2`, :math:`p_0 = 1` outside;
:math:`n_r = -1`, :math:`\kappa_1 = -(m^2 - 1)/R_{in}^2`, :math:`p_0 = -1` at the hole), and
homogeneous conditions :math:`P = Q = 0`, :math:`\sigma^1_{rr} = \sigma^1_{r\theta} = 0` at the
other edge. Kinematics: :math:`\dot A = u_0'(R_{out})A + U(R_{out})`,
:math:`\dot B = u_0'(R_{in})B + U(R_{in})`, so

.. math::

    M = \begin{pmatrix} u_0'(R_{out}) + U_A(R_{out}) & U_B(R_{out}) \\
                        U_A(R_{in}) & u_0'(R_{in}) + U_B(R_{in}) \end{pmatrix} .

No Bessel function and no reciprocity: the base state comes from
:mod:`monolayer.radial.collocation` on the same mesh.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from monolayer.numerics.chebyshev import PiecewiseChebyshev, solve_linear_bvp
from monolayer.radial.collocation import DEGREES, TAIL_TOLERANCE, ResolutionWarning, _breaks
from monolayer.radial.collocation import _solve_on as _base_state
from monolayer.radial.stability_collocation import _bc, polarity_operator, velocity_operator

__all__ = ["RingPerturbation", "solve_ring_mode", "ring_growth_matrix_chebyshev"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RingPerturbation:
    """Collocation solution of one ring mode: the matrix ``M`` and the unit fields.

    ``fields[j]`` is ``(P, Q, U, V)`` at ``mesh.points`` for the unit displacement of the
    outer (``j = 0``) or inner (``j = 1``) edge; ``u0`` is the base velocity.
    """

    m: int
    R_in: float
    R_out: float
    matrix: FloatArray
    tail: float
    mesh: PiecewiseChebyshev = field(repr=False)
    fields: tuple = field(repr=False)
    u0: FloatArray = field(repr=False)


def edge_forcing(
    m: int, R_e: float, outer: bool, u0e: float, beta: float, Ca: float
) -> tuple[float, float, float]:
    """``(n_r, G_r, G_theta)`` of the edge ``R_e`` displaced by ``cos m theta`` (module doc).

    :math:`\\sigma^0_{rr} = -\\mathrm{Ca}\\,\\kappa_0` with :math:`\\kappa_0 = n_r/R_e`,
    :math:`\\sigma^0_{\\theta\\theta} = 2u_0/R_e`, :math:`p_0 = n_r`, and
    :math:`\\sigma^{0\\prime}_{rr} = \\beta u_0 - p_0
    - (\\sigma^0_{rr} - \\sigma^0_{\\theta\\theta})/R_e`.
    """
    n_r = 1.0 if outer else -1.0
    s_rr = -Ca * n_r / R_e
    s_tt = 2.0 * u0e / R_e
    ds_rr = beta * u0e - n_r - (s_rr - s_tt) / R_e
    kappa1 = n_r * (m * m - 1.0) / R_e**2
    return n_r, -ds_rr - Ca * kappa1, -(m / R_e) * (s_tt - s_rr)


def _solve_on(
    mesh: PiecewiseChebyshev, m: int, Lambda: float, beta: float, alpha: float, Ca: float
) -> tuple[FloatArray, list, FloatArray]:
    R_in, R_out = float(mesh.breaks[0]), float(mesh.breaks[-1])
    p0, u0 = _base_state(mesh, R_in, R_out, Lambda, beta, alpha, Ca)
    dp0, du0 = mesh.derivative(p0), mesh.derivative(u0)
    edges = [(R_out, True, -1, -1), (R_in, False, 0, 0)]
    fields = []
    for j, (R_e, outer, i0, i1) in enumerate(edges):
        n_r, G_r, G_t = edge_forcing(m, R_e, outer, float(u0[i0, i1]), beta, Ca)
        P_e, Q_e = -float(dp0[i0, i1]), m * n_r / R_e
        pol = [_bc([[1, 0], [0, 1]], [[0, 0], [0, 0]], [0.0, 0.0]) for _ in range(2)]
        pol[j] = _bc([[1, 0], [0, 1]], [[0, 0], [0, 0]], [P_e, Q_e])
        # P(R_in) first (left end), then the outer edge.
        P, Q = solve_linear_bvp(
            mesh, *polarity_operator(mesh, m, Lambda), [0.0, 0.0], pol[1], pol[0]
        )
        vel = []
        for k, (R_k, outer_k, _, _) in enumerate(edges):
            pk = 1.0 if outer_k else -1.0  # p0 at that edge
            Pk, Qk = (P[-1, -1], Q[-1, -1]) if outer_k else (P[0, 0], Q[0, 0])
            Gr, Gt = (G_r, G_t) if k == j else (0.0, 0.0)
            vel.append(
                _bc(
                    [[0, 0], [-m / R_k, -1.0 / R_k]],
                    [[2, 0], [0, 1]],
                    [Gr + 2.0 * alpha * pk * Pk, Gt + alpha * pk * Qk],
                )
            )
        U, V = solve_linear_bvp(
            mesh, *velocity_operator(mesh, m, beta, alpha, p0, dp0, P, Q), vel[1], vel[0]
        )
        fields.append((P, Q, U, V))
    (_, _, UA, _), (_, _, UB, _) = fields
    M = np.array(
        [
            [float(du0[-1, -1] + UA[-1, -1]), float(UB[-1, -1])],
            [float(UA[0, 0]), float(du0[0, 0] + UB[0, 0])],
        ]
    )
    return M, fields, u0


def _check_ring_mode(m: int, R_in: float, R_out: float, beta: float) -> None:
    if m < 0:
        raise ValueError(f"need m >= 0, got {m}")
    if not (math.isfinite(R_in) and math.isfinite(R_out) and 0.0 < R_in < R_out):
        raise ValueError(f"need 0 < R_in < R_out, got R_in = {R_in!r}, R_out = {R_out!r}")
    if m == 1 and beta == 0.0:
        raise ValueError("m = 1 at beta = 0 is singular (free rigid translation)")


def solve_ring_mode(
    m: int,
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> RingPerturbation:
    """Collocation solution of mode ``m`` on the ring ``[R_in, R_out]`` (module docstring).

    The degree per panel is raised through :data:`~monolayer.radial.collocation.DEGREES`
    until the last three Chebyshev coefficients of every field are below
    :data:`~monolayer.radial.collocation.TAIL_TOLERANCE` of its maximum (or fixed at ``n``).
    ``m = 1`` at ``beta = 0`` is singular (free rigid translation) and raises ``ValueError``.
    """
    m, R_in, R_out = int(m), float(R_in), float(R_out)
    _check_ring_mode(m, R_in, R_out, beta)
    rate = max(2.0 * Lambda, math.sqrt(beta), m / R_out, 1e-300)
    degrees = (n,) if n is not None else DEGREES
    for deg in degrees:
        mesh = PiecewiseChebyshev(_breaks(R_in, R_out, rate), deg)
        M, fields, u0 = _solve_on(mesh, m, float(Lambda), float(beta), float(alpha), float(Ca))
        tail = max(mesh.tail(v) for v in (*fields[0], *fields[1], u0))
        if tail < TAIL_TOLERANCE:
            break
    else:
        if n is None:
            warnings.warn(
                f"ring collocation not resolved to {TAIL_TOLERANCE:g} (tail {tail:.1e})",
                ResolutionWarning,
                stacklevel=2,
            )
    return RingPerturbation(m, R_in, R_out, M, tail, mesh, tuple(fields), u0)


def ring_growth_matrix_chebyshev(
    m: int,
    R_in: float,
    R_out: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> FloatArray:
    """The :math:`2\\times2` matrix :math:`M_m` of :math:`d(A, B)/dt = M(A, B)` by collocation
    (cf. :func:`monolayer.radial.ring_growth_matrix`)."""
    return solve_ring_mode(m, R_in, R_out, Lambda, beta, alpha, Ca, n).matrix
