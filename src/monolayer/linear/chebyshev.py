r"""Chebyshev-collocation solutions of the flat-front and linear-perturbation ODEs.

An independent check of the closed forms (:mod:`monolayer.baseflow`,
:mod:`monolayer.linear.exact`): every field, including :math:`p_0`, is computed here by
collocation from the differential equations of the paper (Secs. 2--3), never from the
hyperbolic-function formulas.

Base flow (flat front, half-width :math:`L_0`; paper eqs. pol, mom, stress)

.. math::

    p_0'' = \Lambda^2 p_0, \quad p_0(0) = 0, \quad p_0(L_0) = 1, \\
    2 u_0'' - \beta u_0 = \alpha (p_0^2)' - p_0, \quad u_0(0) = 0, \quad
    2 u_0'(L_0) = \alpha \;\; (\sigma_{yy} = 2 u_0' - \alpha p_0^2 = 0).

Linear perturbation of the edge :math:`y = L_0 + L_1 \cos kx` (per unit :math:`L_1`),
:math:`\mathbf p = p_0 \mathbf e_y + (P \sin kx, Q \cos kx)`,
:math:`\mathbf u = u_0 \mathbf e_y + (A \sin kx, B \cos kx)`, :math:`K^2 = k^2 + \Lambda^2`:

.. math::

    P'' = K^2 P, \quad P'(0) = 0, \quad P(L_0) = k, \qquad
    Q'' = K^2 Q, \quad Q(0) = 0, \quad Q(L_0) = -p_0'(L_0), \\
    A'' - (2k^2 + \beta) A - k B' = \alpha (p_0 P)' - P, \\
    2 B'' - (k^2 + \beta) B + k A' = \alpha k p_0 P + 2 \alpha (p_0 Q)' - Q, \\
    A'(0) = 0, \quad B(0) = 0, \quad A'(L_0) - k B(L_0) = \alpha k, \\
    2 B'(L_0) = 2 \alpha Q(L_0) + 1 - \beta u_0(L_0) - \mathrm{Ca}\, k^2,

and the growth rate of the edge amplitude (paper eq. eqL1)
:math:`\omega = u_0'(L_0) + B(L_0) = \alpha/2 + B(L_0)`.

Discretisation
--------------
All fields decay into the bulk away from the edge with rates drawn from
:math:`\{\Lambda, 2\Lambda, \sqrt{\beta/2}, K, K + \Lambda, k, \sqrt{k^2 + \beta},
\sqrt{k^2 + \beta/2}\}` (the homogeneous solutions of the :math:`(A, B)` system are
:math:`e^{\pm\sqrt{k^2+\beta}\,y}, e^{\pm\sqrt{k^2+\beta/2}\,y}`), so for large
:math:`k L_0` or :math:`\Lambda L_0` they have layers of width :math:`1/k`,
:math:`1/\Lambda` at :math:`y = L_0`, while the slow rates (e.g. :math:`\sqrt{\beta/2}`
for small :math:`\beta`) vary over the whole width. Rather than truncating the domain
(which would fail for the slow rates) the interval is cut into panels graded
geometrically towards the edge (:func:`~monolayer.numerics.chebyshev.geometric_edge_breaks`),
the first of width :math:`8/r_{\max}`, and every panel carries Chebyshev collocation of
the same degree ``n``; value and slope are continuous at the joints. Unless ``n`` is
given, ``n`` is raised through :data:`DEGREES` (then the panels are halved, at most
:data:`MAX_SPLITS` times) until the last three Chebyshev coefficients of every field on
every panel are below :data:`TAIL_TOLERANCE` times the field's maximum.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from monolayer.numerics.chebyshev import (
    BoundaryCondition,
    PiecewiseChebyshev,
    geometric_edge_breaks,
    solve_linear_bvp,
)

__all__ = [
    "DEGREES",
    "TAIL_TOLERANCE",
    "BaseFlowSolution",
    "PerturbationSolution",
    "solve_base_flow",
    "solve_perturbation",
    "base_flow_chebyshev",
    "edge_speed_chebyshev",
    "growth_rate_chebyshev",
]

FloatArray = NDArray[np.float64]

#: Degrees per panel tried in turn by the adaptive solvers (collocation rounding grows
#: like a power of the degree, so beyond the last one the panels are halved instead).
DEGREES: tuple[int, ...] = (16, 24, 32, 48)
#: Maximum number of panel halvings after the degrees are exhausted.
MAX_SPLITS: int = 3
#: Resolution criterion: last three Chebyshev coefficients / maximum of the field.
TAIL_TOLERANCE: float = 1e-13
#: Geometric growth of the panel widths away from the edge.
PANEL_RATIO: float = 3.0
#: Width of the edge panel in units of the fastest decay length ``1 / r_max``. Wider edge
#: panels mean fewer joints; each joint and the thin edge panel amplify rounding (the
#: slope rows scale like ``n^2 / width``), so 8 e-folds is a good compromise (measured
#: worst base-flow error 9e-13 against the paper's formula, against 9e-12 for 2 e-folds).
EDGE_PANEL: float = 8.0


class ResolutionWarning(UserWarning):
    """The adaptive Chebyshev solve did not meet its tail tolerance."""


def _check(L0: float, Lambda: float, beta: float) -> None:
    if not (L0 > 0 and math.isfinite(L0)):
        raise ValueError(f"L0 must be positive and finite, got {L0!r}")
    if not (Lambda >= 0 and math.isfinite(Lambda)):
        raise ValueError(f"Lambda must be >= 0, got {Lambda!r}")
    if not (beta >= 0 and math.isfinite(beta)):
        raise ValueError(f"beta must be >= 0, got {beta!r}")


def _mesh(L0: float, rate: float, n: int, splits: int = 0) -> PiecewiseChebyshev:
    """Panels graded to the edge for the fastest decay ``rate``, each panel halved
    ``splits`` times."""
    width = EDGE_PANEL / rate if rate > 0 else math.inf
    br = geometric_edge_breaks(L0, width, PANEL_RATIO)
    for _ in range(splits):
        br = np.sort(np.concatenate([br, 0.5 * (br[1:] + br[:-1])]))
    return PiecewiseChebyshev(br, n)


def _schedule(n: int | None) -> list[tuple[int, int]]:
    """(degree, splits) pairs tried by the adaptive solvers."""
    if n is not None:
        return [(n, 0)]
    return [(d, 0) for d in DEGREES] + [(DEGREES[-1], s) for s in range(1, MAX_SPLITS + 1)]


def _tail(mesh: PiecewiseChebyshev, values: FloatArray) -> float:
    scale = float(np.max(np.abs(values)))
    if scale == 0.0:
        return 0.0
    c = mesh.coefficients(values)
    return float(np.max(np.abs(c[:, -3:])) / scale)


def _scalar_bc(value: float, slope: float, rhs: float) -> BoundaryCondition:
    return BoundaryCondition(np.array([[value]]), np.array([[slope]]), np.array([rhs]))


# ----------------------------------------------------------------------------------------
# Base flow
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BaseFlowSolution:
    """Collocation solution of the flat-front problem on a panel mesh."""

    L0: float
    Lambda: float
    beta: float
    alpha: float
    mesh: PiecewiseChebyshev = field(repr=False)
    p0: FloatArray = field(repr=False)
    u0: FloatArray = field(repr=False)
    tail: float

    @property
    def n(self) -> int:
        """Degree per panel."""
        return self.mesh.n

    @property
    def panels(self) -> int:
        """Number of panels."""
        return self.mesh.panels

    @property
    def edge_speed(self) -> float:
        """:math:`u_0(L_0)`."""
        return float(self.u0[-1, -1])

    @property
    def edge_polarity_slope(self) -> float:
        """:math:`p_0'(L_0)` from the collocation derivative."""
        return float(self.mesh.derivative(self.p0)[-1, -1])


def _base_flow_on(mesh: PiecewiseChebyshev, Lambda: float, beta: float, alpha: float):
    one = np.eye(1)
    zero = np.zeros((1, 1))
    p0 = solve_linear_bvp(
        mesh,
        [[1.0]],
        [[0.0]],
        [[-(Lambda**2)]],
        [0.0],
        _scalar_bc(1.0, 0.0, 0.0),
        _scalar_bc(1.0, 0.0, 1.0),
    )[0]
    dp0 = mesh.derivative(p0)
    f = 2.0 * alpha * p0 * dp0 - p0
    u0 = solve_linear_bvp(
        mesh,
        [[2.0]],
        [[0.0]],
        [[-beta]],
        [f],
        BoundaryCondition(one, zero, np.zeros(1)),
        BoundaryCondition(zero, 2.0 * one, np.array([alpha])),
    )[0]
    return p0, dp0, u0


def _base_rate(Lambda: float, beta: float) -> float:
    return max(2.0 * Lambda, math.sqrt(beta / 2.0))


def solve_base_flow(
    L0: float, Lambda: float, beta: float, alpha: float, n: int | None = None
) -> BaseFlowSolution:
    r"""Solve the flat-front problem by piecewise Chebyshev collocation.

    .. math::

        p_0'' = \Lambda^2 p_0,\ p_0(0) = 0,\ p_0(L_0) = 1; \quad
        2 u_0'' - \beta u_0 = \alpha (p_0^2)' - p_0,\ u_0(0) = 0,\ 2 u_0'(L_0) = \alpha.

    Parameters
    ----------
    L0 : float
        Half-width of the monolayer, ``> 0``.
    Lambda, beta, alpha : float
        Dimensionless groups (paper Table 1); ``Lambda, beta >= 0``.
    n : int, optional
        Degree per panel; adaptive (see module docstring) when omitted.

    Returns
    -------
    BaseFlowSolution
    """
    _check(L0, Lambda, beta)
    rate = _base_rate(Lambda, beta)
    for deg, splits in _schedule(n):
        mesh = _mesh(L0, rate, deg, splits)
        p0, _, u0 = _base_flow_on(mesh, Lambda, beta, alpha)
        tail = max(_tail(mesh, p0), _tail(mesh, u0))
        if tail < TAIL_TOLERANCE:
            break
    else:
        if n is None:
            warnings.warn(
                f"base flow not resolved to {TAIL_TOLERANCE:g} (tail {tail:.1e})",
                ResolutionWarning,
                stacklevel=2,
            )
    return BaseFlowSolution(L0, Lambda, beta, alpha, mesh, p0, u0, tail)


def base_flow_chebyshev(
    y: ArrayLike, L0: float, Lambda: float, beta: float, alpha: float, n: int | None = None
) -> tuple[FloatArray, FloatArray]:
    r"""Flat-front polarity :math:`p_0(y)` and velocity :math:`u_0(y)` by collocation.

    See :func:`solve_base_flow` for the equations; the piecewise Chebyshev interpolant is
    evaluated at ``y`` (``0 <= y <= L0``).

    Returns
    -------
    (p0, u0) : tuple of numpy.ndarray
        Arrays shaped like ``y``.
    """
    sol = solve_base_flow(L0, Lambda, beta, alpha, n)
    y = np.asarray(y, dtype=float)
    return sol.mesh.evaluate(sol.p0, y), sol.mesh.evaluate(sol.u0, y)


def edge_speed_chebyshev(
    L0: float, Lambda: float, beta: float, alpha: float, n: int | None = None
) -> float:
    r"""Edge speed :math:`u_0(L_0) = \mathrm{d}L_0/\mathrm{d}t` of the flat front by
    collocation (paper eq. baseflow_kinematic); see :func:`solve_base_flow`."""
    return solve_base_flow(L0, Lambda, beta, alpha, n).edge_speed


# ----------------------------------------------------------------------------------------
# Linear perturbation
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PerturbationSolution:
    """Collocation solution of the linear-perturbation problem (per unit :math:`L_1`)."""

    k: float
    L0: float
    Lambda: float
    beta: float
    alpha: float
    Ca: float
    omega: float
    tail: float
    mesh: PiecewiseChebyshev = field(repr=False)
    p0: FloatArray = field(repr=False)
    u0: FloatArray = field(repr=False)
    P: FloatArray = field(repr=False)
    Q: FloatArray = field(repr=False)
    A: FloatArray = field(repr=False)
    B: FloatArray = field(repr=False)

    @property
    def n(self) -> int:
        """Degree per panel."""
        return self.mesh.n

    @property
    def panels(self) -> int:
        """Number of panels."""
        return self.mesh.panels


def _perturbation_rate(k: float, Lambda: float, beta: float) -> float:
    K = math.hypot(k, Lambda)
    return max(_base_rate(Lambda, beta), K + Lambda, math.sqrt(k**2 + beta))


def _perturbation_on(
    mesh: PiecewiseChebyshev, k: float, Lambda: float, beta: float, alpha: float, Ca: float
):
    p0, dp0, u0 = _base_flow_on(mesh, Lambda, beta, alpha)
    K2 = k**2 + Lambda**2
    P = solve_linear_bvp(
        mesh,
        [[1.0]],
        [[0.0]],
        [[-K2]],
        [0.0],
        _scalar_bc(0.0, 1.0, 0.0),
        _scalar_bc(1.0, 0.0, k),
    )[0]
    Q_edge = -dp0[-1, -1]
    Q = solve_linear_bvp(
        mesh,
        [[1.0]],
        [[0.0]],
        [[-K2]],
        [0.0],
        _scalar_bc(1.0, 0.0, 0.0),
        _scalar_bc(1.0, 0.0, Q_edge),
    )[0]
    dP = mesh.derivative(P)
    dQ = mesh.derivative(Q)
    f_A = alpha * (dp0 * P + p0 * dP) - P
    f_B = alpha * k * p0 * P + 2.0 * alpha * (dp0 * Q + p0 * dQ) - Q
    u0_edge = u0[-1, -1]
    left = BoundaryCondition(
        value=np.array([[0.0, 0.0], [0.0, 1.0]]),
        slope=np.array([[1.0, 0.0], [0.0, 0.0]]),
        rhs=np.zeros(2),
    )
    right = BoundaryCondition(
        value=np.array([[0.0, -k], [0.0, 0.0]]),
        slope=np.array([[1.0, 0.0], [0.0, 2.0]]),
        rhs=np.array([alpha * k, 2.0 * alpha * Q_edge + 1.0 - beta * u0_edge - Ca * k**2]),
    )
    AB = solve_linear_bvp(
        mesh,
        second=[[1.0, 0.0], [0.0, 2.0]],
        first=[[0.0, -k], [k, 0.0]],
        zeroth=[[-(2.0 * k**2 + beta), 0.0], [0.0, -(k**2 + beta)]],
        forcing=[f_A, f_B],
        left=left,
        right=right,
    )
    return p0, u0, P, Q, AB[0], AB[1]


def solve_perturbation(
    k: float,
    L0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> PerturbationSolution:
    r"""Solve the linear-perturbation ODEs (module docstring) by collocation.

    Parameters
    ----------
    k : float
        Wavenumber, ``> 0``.
    L0 : float
        Half-width of the flat front, ``> 0``.
    Lambda, beta, alpha, Ca : float
        Dimensionless groups (paper Table 1).
    n : int, optional
        Degree per panel; adaptive when omitted.

    Returns
    -------
    PerturbationSolution
        With the growth rate :math:`\omega = \alpha/2 + B(L_0)` and all fields.
    """
    _check(L0, Lambda, beta)
    if not (k > 0 and math.isfinite(k)):
        raise ValueError(f"k must be positive and finite, got {k!r}")
    rate = _perturbation_rate(k, Lambda, beta)
    for deg, splits in _schedule(n):
        mesh = _mesh(L0, rate, deg, splits)
        fields_ = _perturbation_on(mesh, k, Lambda, beta, alpha, Ca)
        tail = max(_tail(mesh, f) for f in fields_)
        if tail < TAIL_TOLERANCE:
            break
    else:
        if n is None:
            warnings.warn(
                f"perturbation not resolved to {TAIL_TOLERANCE:g} (tail {tail:.1e})",
                ResolutionWarning,
                stacklevel=2,
            )
    p0, u0, P, Q, A, B = fields_
    omega = 0.5 * alpha + float(B[-1, -1])
    return PerturbationSolution(
        k, L0, Lambda, beta, alpha, Ca, omega, tail, mesh, p0, u0, P, Q, A, B
    )


def growth_rate_chebyshev(
    k: float,
    L0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    n: int | None = None,
) -> float:
    r"""Growth rate :math:`\omega(k; L_0) = u_0'(L_0) + B(L_0)` by Chebyshev collocation.

    Scalar inputs; see :func:`solve_perturbation` and the module docstring for the
    equations and the discretisation.
    """
    return solve_perturbation(k, L0, Lambda, beta, alpha, Ca, n).omega
