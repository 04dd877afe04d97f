r"""Chebyshev collocation of a disc's azimuthal perturbation problem (an independent check).

Nothing here uses a Bessel function or the reciprocity of :mod:`monolayer.radial.stability`:
the base state, the perturbed polarity and the perturbed velocity all come from collocating
the differential equations (``docs/radial.md``, Sec. 6) on :math:`[0, R]`, each multiplied by
:math:`r^2/(r^2 + c^2)` (:math:`c` the width of the panel at the centre):

.. math::

    r^2P'' + rP' - (m^2 + 1 + \Lambda^2r^2)P - 2mQ = 0, \qquad
    r^2Q'' + rQ' - (m^2 + 1 + \Lambda^2r^2)Q - 2mP = 0,

    2r^2U'' + 2rU' - (2 + m^2 + \beta r^2)U + mrV' - 3mV
      = \alpha\,[2r^2(p_0P)' + 2rp_0P + mrp_0Q] - r^2P,

    r^2V'' + rV' - (1 + 2m^2 + \beta r^2)V - mrU' - 3mU
      = \alpha\,[r^2(p_0Q)' + 2rp_0Q] - r^2Q,

with :math:`P(R) = -p_0'(R)`, :math:`Q(R) = m/R`, :math:`2U'(R) = G_r + 2\alpha P(R)`,
:math:`V'(R) - V(R)/R - mU(R)/R = G_\theta + \alpha Q(R)` at the edge. Regularity at
:math:`r = 0`: the multiplied equations there read :math:`(m^2+1)P + 2mQ = 0`,
:math:`2mP + (m^2+1)Q = 0` (and the like for :math:`U, V`), non-singular for
:math:`m \ge 2`, so :math:`P = Q = U = V = 0`; for :math:`m = 1` they only give
:math:`P + Q = 0`, :math:`U + V = 0` and the second condition is :math:`P'(0) = 0`,
:math:`U'(0) = 0` (:math:`u_x + iu_y = \tfrac12(U + V)e^{2i\theta} + \tfrac12(U - V)` is
smooth: :math:`U + V = O(r^2)`, :math:`U - V` even). For :math:`m = 0` only :math:`P` and
:math:`U` are solved (:math:`Q = V = 0`), with :math:`P(0) = U(0) = 0`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from monolayer.numerics.chebyshev import BoundaryCondition, PiecewiseChebyshev, solve_linear_bvp
from monolayer.radial.collocation import DEGREES, TAIL_TOLERANCE, ResolutionWarning, _breaks
from monolayer.radial.collocation import _solve_on as _base_state

__all__ = ["PerturbationSolution", "solve_mode", "growth_rate_chebyshev"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PerturbationSolution:
    """Collocation solution of one mode: ``P, Q, U, V`` at ``mesh.points`` and the rate."""

    m: int
    R: float
    omega: float
    tail: float
    mesh: PiecewiseChebyshev = field(repr=False)
    P: FloatArray = field(repr=False)
    Q: FloatArray = field(repr=False)
    U: FloatArray = field(repr=False)
    V: FloatArray = field(repr=False)
    u0: FloatArray = field(repr=False)


def _bc(value: list, slope: list, rhs: list) -> BoundaryCondition:
    return BoundaryCondition(np.array(value, float), np.array(slope, float), np.array(rhs, float))


def _weights(mesh: PiecewiseChebyshev) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``r``, ``g = r^2/(r^2 + c^2)`` and ``1/(r^2 + c^2)``: the scaling that keeps the
    equations regular at ``r = 0`` (``c`` the first panel's width)."""
    r = mesh.points
    c = mesh.breaks[1] - mesh.breaks[0]
    return r, r**2 / (r**2 + c**2), 1.0 / (r**2 + c**2)


def polarity_operator(mesh: PiecewiseChebyshev, m: int, Lambda: float) -> tuple[list, list, list]:
    """Coefficients ``(A2, A1, A0)`` of the perturbed polarity equations for ``(P, Q)``
    (mode ``m >= 1``), scaled as in :func:`_weights`; shared by discs and rings."""
    r, g, inv = _weights(mesh)
    diag = -(m * m + 1.0 + Lambda**2 * r**2) * inv
    off = -2.0 * m * inv
    return (
        [[g, 0.0], [0.0, g]],
        [[r * inv, 0.0], [0.0, r * inv]],
        [[diag, off], [off, diag]],
    )


def velocity_operator(
    mesh: PiecewiseChebyshev,
    m: int,
    beta: float,
    alpha: float,
    p0: FloatArray,
    dp0: FloatArray,
    P: FloatArray,
    Q: FloatArray,
) -> tuple[list, list, list, list]:
    """Coefficients ``(A2, A1, A0, f)`` of the perturbed force balance for ``(U, V)``
    (mode ``m``, forced by the perturbed polarity ``P, Q``); shared by discs and rings."""
    r, g, inv = _weights(mesh)
    dP, dQ = mesh.derivative(P), mesh.derivative(Q)
    f_r = alpha * (2.0 * r**2 * (dp0 * P + p0 * dP) + 2.0 * r * p0 * P + m * r * p0 * Q)
    f_t = alpha * (r**2 * (dp0 * Q + p0 * dQ) + 2.0 * r * p0 * Q)
    return (
        [[2.0 * g, 0.0], [0.0, g]],
        [[2.0 * r * inv, m * r * inv], [-m * r * inv, r * inv]],
        [
            [-(2.0 + m * m + beta * r**2) * inv, -3.0 * m * inv],
            [-3.0 * m * inv, -(1.0 + 2.0 * m * m + beta * r**2) * inv],
        ],
        [(f_r - r**2 * P) * inv, (f_t - r**2 * Q) * inv],
    )


def _solve_on(
    mesh: PiecewiseChebyshev, m: int, Lambda: float, beta: float, alpha: float, Ca: float
) -> tuple[FloatArray, ...]:
    R = float(mesh.breaks[-1])
    r = mesh.points
    c = mesh.breaks[1] - mesh.breaks[0]
    g = r**2 / (r**2 + c**2)
    inv = 1.0 / (r**2 + c**2)
    p0, u0 = _base_state(mesh, 0.0, R, Lambda, beta, alpha, Ca)
    dp0 = mesh.derivative(p0)
    dp0R, u0R = float(dp0[-1, -1]), float(u0[-1, -1])
    G_r = 1.0 - beta * u0R - 2.0 * u0R / R**2 - Ca * m * m / R**2
    G_t = -(m / R) * (2.0 * u0R + Ca) / R
    P_R, Q_R = -dp0R, m / R
    diag = -(m * m + 1.0 + Lambda**2 * r**2) * inv
    zero = np.zeros_like(r)
    if m == 0:
        (P,) = solve_linear_bvp(
            mesh,
            [[g]],
            [[r * inv]],
            [[diag]],
            [0.0],
            _bc([[1]], [[0]], [0]),
            _bc([[1]], [[0]], [P_R]),
        )
        dP = mesh.derivative(P)
        f = (alpha * (2.0 * r**2 * (dp0 * P + p0 * dP) + 2.0 * r * p0 * P) - r**2 * P) * inv
        (U,) = solve_linear_bvp(
            mesh,
            [[2.0 * g]],
            [[2.0 * r * inv]],
            [[-(2.0 + beta * r**2) * inv]],
            [f],
            _bc([[1]], [[0]], [0]),
            _bc([[0]], [[2]], [G_r + 2.0 * alpha * P_R]),
        )
        return P, zero, U, zero, u0
    if m == 1:
        left = _bc([[1, 1], [0, 0]], [[0, 0], [1, 0]], [0, 0])
    else:
        left = _bc([[1, 0], [0, 1]], [[0, 0], [0, 0]], [0, 0])
    P, Q = solve_linear_bvp(
        mesh,
        *polarity_operator(mesh, m, Lambda),
        [0.0, 0.0],
        left,
        _bc([[1, 0], [0, 1]], [[0, 0], [0, 0]], [P_R, Q_R]),
    )
    U, V = solve_linear_bvp(
        mesh,
        *velocity_operator(mesh, m, beta, alpha, p0, dp0, P, Q),
        left,
        _bc(
            [[0, 0], [-m / R, -1.0 / R]],
            [[2, 0], [0, 1]],
            [G_r + 2.0 * alpha * P_R, G_t + alpha * Q_R],
        ),
    )
    return P, Q, U, V, u0


def solve_mode(
    m: int,
    R: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> PerturbationSolution:
    """Collocation solution of mode ``m`` on the disc of radius ``R`` (module docstring).

    The degree per panel is raised through :data:`~monolayer.radial.collocation.DEGREES`
    until the last three Chebyshev coefficients of every field are below
    :data:`~monolayer.radial.collocation.TAIL_TOLERANCE` of its maximum (or fixed at ``n``).
    ``m = 1`` at ``beta = 0`` is singular (free rigid translation) and raises ``ValueError``.
    """
    m, R = int(m), float(R)
    if m < 0 or not (math.isfinite(R) and R > 0):
        raise ValueError("need m >= 0 and R > 0")
    if m == 1 and beta == 0.0:
        raise ValueError("m = 1 at beta = 0 is singular (free rigid translation)")
    rate = max(2.0 * Lambda, math.sqrt(beta), m / R, 1e-300)
    degrees = (n,) if n is not None else DEGREES
    for deg in degrees:
        mesh = PiecewiseChebyshev(_breaks(0.0, R, rate), deg)
        P, Q, U, V, u0 = _solve_on(mesh, m, float(Lambda), float(beta), float(alpha), float(Ca))
        tail = max(mesh.tail(v) for v in (P, Q, U, V, u0))
        if tail < TAIL_TOLERANCE:
            break
    else:
        if n is None:
            warnings.warn(
                f"perturbation collocation not resolved to {TAIL_TOLERANCE:g} (tail {tail:.1e})",
                ResolutionWarning,
                stacklevel=2,
            )
    du0R = float(mesh.derivative(u0)[-1, -1])
    omega = du0R + float(U[-1, -1])
    return PerturbationSolution(m, R, omega, tail, mesh, P, Q, U, V, u0)


def growth_rate_chebyshev(
    m: int,
    R: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> float:
    """:math:`\\omega_m(R) = u_0'(R) + U(R)` by collocation (cf.
    :func:`monolayer.radial.growth_rate`)."""
    return solve_mode(m, R, Lambda, beta, alpha, Ca, n).omega
