"""Flat-front base flow, its edge kinematics and the critical contractility.

For a straight front of half-width :math:`L_0` the fields depend on :math:`y` only
(paper eqs. p_flat_complete, u_flat_complete):

.. math::

    p_0'' = \\Lambda^2 p_0, \\qquad p_0(0) = 0,\\ p_0(L_0) = 1,

    2 u_0'' - \\beta u_0 = \\alpha (p_0^2)' - p_0, \\qquad u_0(0) = 0,\\
    2 u_0'(L_0) = \\alpha,

the last condition being :math:`\\sigma_{yy} = 2u_0' - \\alpha p_0^2 = 0` at the edge. With
:math:`q^2 = \\beta/2` and :math:`H(s; y) = \\sinh(\\sqrt{s}\\,y)/(\\sqrt{s}\\cosh(\\sqrt{s} L_0))`
the solution is (derivation in ``docs/model.md``)

.. math::

    u_0(y) = \\frac{\\alpha}{2} H(q^2; y)
      - \\frac{\\Lambda\\coth(\\Lambda L_0)}{2}\\, H[\\Lambda^2, q^2](y)
      + \\alpha\\,\\frac{\\Lambda^2\\cosh(2\\Lambda L_0)}{\\sinh^2(\\Lambda L_0)}\\,
        H[4\\Lambda^2, q^2](y),

where :math:`H[a, b] = (H(a) - H(b))/(a - b)` is a divided difference in the first argument.
:math:`H(s; y)` is analytic in :math:`s` (even in :math:`\\sqrt{s}`), so the divided
differences stay finite on the resonance lines :math:`\\beta = 2\\Lambda^2` and
:math:`\\beta = 8\\Lambda^2` where the paper's printed form divides by zero, and in the limits
:math:`\\Lambda \\to 0`, :math:`\\beta \\to 0`; they are evaluated without cancellation by
:func:`monolayer.numerics.special.divided_difference`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, vectorize
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from monolayer.numerics.jitcache import CACHE
from monolayer.numerics.scalar import T1, T_divided1, coth1, expm1_1, lam_coth1, sinhc1
from monolayer.numerics.special import divided_difference, sinhc, tanhc
from monolayer.parameters import Parameters

__all__ = [
    "polarity_profile",
    "base_flow",
    "edge_speed",
    "front_position",
    "FrontTrajectory",
    "critical_alpha",
    "wetting_state",
    "long_time_speed",
    "edge_speed_point",
]


# --- analytic building blocks (complex-safe, principal square roots) ----------------------
def _H(s: NDArray, y: NDArray, L: NDArray) -> NDArray:
    """:math:`\\sinh(z y)/(z\\cosh(z L))`, :math:`z = \\sqrt{s}`, for ``0 <= y <= L``."""
    z = np.sqrt(s + 0j)
    zL = z * L
    small = np.abs(zL) < 1.0
    zs = np.where(small, 1.0, z)
    with np.errstate(over="ignore", invalid="ignore"):
        direct_small = y * sinhc(z * y) / np.cosh(np.where(small, zL, 0.0))
        large = -np.expm1(-2.0 * zs * y) * np.exp(zs * (y - L)) / (1.0 + np.exp(-2.0 * zs * L))
    return np.where(small, direct_small, large / zs)


def _T(s: NDArray, L: NDArray) -> NDArray:
    """:math:`H(s; L) = \\tanh(z L)/z`."""
    return L * tanhc(np.sqrt(s + 0j) * L)


def _scale(a: NDArray, b: NDArray, L: NDArray) -> NDArray:
    # H varies on the scale of its argument, and its nearest pole is at s = -pi^2/(4 L^2).
    return np.maximum(np.abs(a), np.abs(b)) + 1.0 / L**2


@njit(cache=CACHE, nogil=True)
def _coefficients1(L, Lambda):
    """:math:`\\Lambda\\coth(\\Lambda L)` and
    :math:`\\Lambda^2\\cosh(2\\Lambda L)/\\sinh^2(\\Lambda L)` (scalar, overflow-free)."""
    x = Lambda * L
    lam_coth = lam_coth1(Lambda, L)
    if x < 1.0:
        c2 = np.cosh(2.0 * x) / (sinhc1(x) ** 2 * L * L)
    else:
        c2 = 2.0 * Lambda**2 * (1.0 + np.exp(-4.0 * x)) / expm1_1(-2.0 * x) ** 2
    return lam_coth, c2


@vectorize(["float64(float64, float64)"], cache=CACHE)
def _lam_coth(L, Lambda):
    return _coefficients1(L, Lambda)[0]


@vectorize(["float64(float64, float64)"], cache=CACHE)
def _c2(L, Lambda):
    return _coefficients1(L, Lambda)[1]


def _coefficients(L: NDArray, Lambda: NDArray) -> tuple[NDArray, NDArray]:
    """Array version of :func:`_coefficients1`."""
    return _lam_coth(L, Lambda), _c2(L, Lambda)


def _as_arrays(*values: ArrayLike) -> list[NDArray]:
    """Broadcast float arrays; contiguous writeable copies (never read-only broadcast views)."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))
    return [np.array(a, dtype=float, order="C") for a in arrays]


def _check_finite(what: str, result: NDArray, L0: NDArray, Lambda: NDArray, beta: NDArray) -> None:
    """A non-finite result of finite inputs overflowed float64: refuse it, naming the point."""
    bad = ~np.isfinite(result)
    if np.any(bad):
        i = np.flatnonzero(bad.ravel())[0]
        raise ValueError(
            f"{what}: the result overflows float64 at L0 = {L0.ravel()[i]:g}, "
            f"Lambda = {Lambda.ravel()[i]:g}, beta = {beta.ravel()[i]:g} "
            "(u0 grows like L0^2/6 for Lambda = beta = 0)"
        )


#: Smallest supported half-width: the variation scale 1/L0^2 of T(s) overflows far below it.
L0_MIN = 1e-100


def _check_domain(L0: NDArray, Lambda: NDArray, beta: NDArray, alpha: NDArray) -> None:
    for name, v in (("L0", L0), ("Lambda", Lambda), ("beta", beta), ("alpha", alpha)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be finite")
    if np.any(L0 <= 0):
        raise ValueError("L0 must be > 0")
    if np.any(L0 < L0_MIN):
        raise ValueError(f"L0 must be >= {L0_MIN:g} (1/L0^2 overflows below), got {L0.min():g}")
    if np.any(Lambda < 0):
        raise ValueError("Lambda must be >= 0")
    if np.any(beta < 0):
        raise ValueError("beta must be >= 0")


# --- public functions ----------------------------------------------------------------------
def polarity_profile(y: ArrayLike, L0: ArrayLike, Lambda: ArrayLike) -> NDArray:
    """Base-flow polarity :math:`p_0(y) = \\sinh(\\Lambda y)/\\sinh(\\Lambda L_0)`
    (eq. p_flat_complete).

    Overflow-free for large :math:`\\Lambda L_0`, and equal to :math:`y/L_0` at
    :math:`\\Lambda = 0`.
    """
    y, L0, Lambda = _as_arrays(y, L0, Lambda)
    x = Lambda * L0
    small = x < 1.0
    lam = np.where(small, 1.0, Lambda)
    big = np.exp(lam * (y - L0)) * np.expm1(-2.0 * lam * y) / np.expm1(-2.0 * lam * L0)
    return np.where(small, (y / L0) * sinhc(Lambda * y) / sinhc(x), big)


def base_flow(
    y: ArrayLike, L0: ArrayLike, Lambda: ArrayLike, beta: ArrayLike, alpha: ArrayLike
) -> tuple[NDArray, NDArray]:
    """Flat-front polarity and velocity, y-components :math:`(p_0(y), u_0(y))`.

    Solves :math:`p_0'' = \\Lambda^2 p_0` and
    :math:`2u_0'' - \\beta u_0 = \\alpha (p_0^2)' - p_0` on :math:`0 \\le y \\le L_0` with
    :math:`p_0(0) = u_0(0) = 0`, :math:`p_0(L_0) = 1`, :math:`2u_0'(L_0) = \\alpha`
    (see the module docstring). All arguments broadcast.

    Parameters
    ----------
    y : array_like
        Positions, :math:`0 \\le y \\le L_0`.
    L0 : array_like
        Front half-width, > 0.
    Lambda, beta, alpha : array_like
        Dimensionless parameters (:math:`\\Lambda, \\beta \\ge 0`).

    Returns
    -------
    p0, u0 : ndarray
    """
    y, L0, Lambda, beta, alpha = _as_arrays(y, L0, Lambda, beta, alpha)
    _check_domain(L0, Lambda, beta, alpha)
    if np.any((y < 0) | (y > L0 * (1 + 1e-12))):
        raise ValueError("base_flow: y must lie in [0, L0]")
    q2 = beta / 2.0
    lam2 = Lambda**2
    lam_coth, c2 = _coefficients(L0, Lambda)
    H1 = divided_difference(_H, lam2, q2, _scale(lam2, q2, L0), y, L0)
    H2 = divided_difference(_H, 4 * lam2, q2, _scale(4 * lam2, q2, L0), y, L0)
    u0 = 0.5 * alpha * np.real(_H(q2 + 0j, y, L0)) - 0.5 * lam_coth * H1 + alpha * c2 * H2
    return polarity_profile(y, L0, Lambda), u0


@njit(cache=CACHE, nogil=True)
def _edge_speed_scaled1(L, Lambda, beta):
    """:math:`u_0(L_0) = (e_0 + \\alpha e_1)/s`: traction part, per-unit-alpha part, scale.

    For :math:`x = \\Lambda L_0 \\ge 1` and :math:`\\beta \\le \\Lambda^2` the closed form is
    rearranged (exactly; ``docs/model.md``) into a form without cancellation or overflow,
    scaled by :math:`s = \\Lambda` (the polarity is a boundary layer of width
    :math:`1/\\Lambda`, and both parts are :math:`O(1/\\Lambda)`). With :math:`r = q/\\Lambda`,

    .. math::

        \\Lambda E_0 = \\frac{\\coth(x)\\,T(q^2) - 1/\\Lambda}{2(1 - r^2)}, \\qquad
        \\Lambda E_1 = \\frac{\\coth x - \\tfrac12 r\\tanh(q L_0)
          - x\\,T(q^2)/(L_0\\sinh^2 x)}{4 - r^2}.

    Otherwise the divided-difference form of the module docstring, with ``s = 1``.
    """
    q2 = 0.5 * beta
    x = Lambda * L
    if x >= 1.0 and beta <= Lambda * Lambda:
        q = np.sqrt(q2)
        r = q / Lambda
        Tq = T1(q2, L)
        cx = coth1(x)
        xc = min(x, 400.0)  # x / sinh^2 x < 1e-340 beyond: the term is 0 (and x may be inf)
        e = np.exp(-2.0 * xc)
        inv_sinh2 = 4.0 * e / (1.0 - e) ** 2
        e0 = 0.5 * (cx * Tq - 1.0 / Lambda) / (1.0 - r * r)
        e1 = (cx - 0.5 * r * (q * Tq) - xc * (Tq / L) * inv_sinh2) / (4.0 - r * r)
        return e0, e1, Lambda
    lam2 = Lambda * Lambda
    lam_coth, c2 = _coefficients1(L, Lambda)
    E0 = -0.5 * lam_coth * T_divided1(lam2, q2, L)
    E1 = 0.5 * T1(q2, L) + c2 * T_divided1(4.0 * lam2, q2, L)
    return E0, E1, 1.0


@njit(cache=CACHE, nogil=True)
def _edge_speed_parts1(L, Lambda, beta):
    """:math:`u_0(L_0) = E_0 + \\alpha E_1`: traction part and per-unit-alpha part (scalar)."""
    e0, e1, s = _edge_speed_scaled1(L, Lambda, beta)
    return e0 / s, e1 / s


@njit(cache=CACHE, nogil=True)
def _alpha_c1(L, Lambda, beta):
    """:math:`\\alpha_c = -E_0/E_1` from the scaled parts (no underflow for huge Lambda)."""
    e0, e1, _ = _edge_speed_scaled1(L, Lambda, beta)
    return -e0 / e1


@njit(cache=CACHE, nogil=True)
def edge_speed_point(L, Lambda, beta, alpha):
    """Scalar compiled :func:`edge_speed`."""
    e0, e1, s = _edge_speed_scaled1(L, Lambda, beta)
    return (e0 + alpha * e1) / s


@vectorize(["float64(float64, float64, float64)"], cache=CACHE)
def _E0(L, Lambda, beta):
    return _edge_speed_parts1(L, Lambda, beta)[0]


@vectorize(["float64(float64, float64, float64)"], cache=CACHE)
def _E1(L, Lambda, beta):
    return _edge_speed_parts1(L, Lambda, beta)[1]


@vectorize(["float64(float64, float64, float64)"], cache=CACHE)
def _alpha_c(L, Lambda, beta):
    return _alpha_c1(L, Lambda, beta)


@vectorize(["float64(float64, float64, float64, float64)"], cache=CACHE)
def _edge_speed(L, Lambda, beta, alpha):
    return edge_speed_point(L, Lambda, beta, alpha)


def _edge_speed_parts(L0: NDArray, Lambda: NDArray, beta: NDArray) -> tuple[NDArray, NDArray]:
    return _E0(L0, Lambda, beta), _E1(L0, Lambda, beta)


def edge_speed(L0: ArrayLike, Lambda: ArrayLike, beta: ArrayLike, alpha: ArrayLike) -> NDArray:
    """Flat-front edge velocity :math:`u_0(L_0)` (= :math:`dL_0/dt`, eq. baseflow_kinematic).

    .. math::

        u_0(L_0) = \\frac{\\alpha}{2} T(q^2)
          - \\frac{\\Lambda\\coth(\\Lambda L_0)}{2}\\,T[\\Lambda^2, q^2]
          + \\alpha\\frac{\\Lambda^2\\cosh(2\\Lambda L_0)}{\\sinh^2(\\Lambda L_0)}
            \\,T[4\\Lambda^2, q^2],
        \\qquad T(s) = \\frac{\\tanh(\\sqrt{s} L_0)}{\\sqrt{s}},\\ q^2 = \\beta/2.

    Finite and smooth for all :math:`\\Lambda, \\beta \\ge 0` (including
    :math:`\\beta = 2\\Lambda^2, 8\\Lambda^2` and the limits :math:`\\Lambda, \\beta \\to 0`,
    where it reduces to :math:`L_0^2/6`). Broadcasts over its arguments.
    """
    L0, Lambda, beta, alpha = _as_arrays(L0, Lambda, beta, alpha)
    _check_domain(L0, Lambda, beta, alpha)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        u0 = _edge_speed(L0, Lambda, beta, alpha)
    _check_finite("edge_speed", u0, L0, Lambda, beta)
    return u0


def long_time_speed(Lambda: ArrayLike, beta: ArrayLike) -> NDArray:
    """Large-:math:`L_0` edge speed for :math:`\\alpha = 0`:
    :math:`V = 1/(\\beta + \\sqrt{2\\beta}\\,\\Lambda)` (``inf`` where :math:`\\beta = 0`).

    Follows from the edge-speed formula as :math:`L_0 \\to \\infty` with
    :math:`\\Lambda\\coth \\to \\Lambda`, :math:`T(s) \\to 1/\\sqrt{s}`:
    :math:`u_0 \\to \\tfrac{\\Lambda}{2}\\,(1/q - 1/\\Lambda)/(q^2 - \\Lambda^2)`
    :math:`= 1/(2q(q + \\Lambda))`.
    """
    Lambda, beta = _as_arrays(Lambda, beta)
    with np.errstate(divide="ignore"):
        return 1.0 / (beta + np.sqrt(2.0 * beta) * Lambda)


def critical_alpha(Lambda: ArrayLike, beta: ArrayLike, L0: ArrayLike = 1.0) -> NDArray:
    """Critical contractility :math:`\\alpha_c` at which the edge is at rest, :math:`u_0(L_0) = 0`.

    The edge speed is linear in :math:`\\alpha`, :math:`u_0(L_0) = E_0 + \\alpha E_1`, so
    :math:`\\alpha_c = -E_0/E_1`. At :math:`L_0 = 1` this is the paper's eq. criticalalpha
    **with the opposite overall sign**: the printed formula gives :math:`+0.964` at
    :math:`\\Lambda = \\beta = 1`, whereas the wetting-dewetting transition happens at
    :math:`\\alpha_c \\approx -0.964` (the value quoted in the paper's text), as a root-find on
    :func:`edge_speed` confirms. For :math:`\\alpha < \\alpha_c` the tissue retracts.
    """
    Lambda, beta, L0 = _as_arrays(Lambda, beta, L0)
    _check_domain(L0, Lambda, beta, np.zeros_like(L0))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        ac = _alpha_c(L0, Lambda, beta)
    _check_finite("critical_alpha", ac, L0, Lambda, beta)
    return ac


def wetting_state(params: Parameters, L0: float = 1.0, rtol: float = 1e-9) -> str:
    """``"spreading"`` (wetting), ``"retracting"`` (dewetting) or ``"critical"``.

    Compares :math:`\\alpha` with :math:`\\alpha_c(\\Lambda, \\beta)` at half-width ``L0``;
    within ``rtol * max(1, |alpha_c|)`` the state is critical.
    """
    ac = float(critical_alpha(params.Lambda, params.beta, L0))
    if abs(params.alpha - ac) <= rtol * max(1.0, abs(ac)):
        return "critical"
    return "spreading" if params.alpha > ac else "retracting"


# --- front kinematics ------------------------------------------------------------------
@dataclass
class FrontTrajectory:
    """Result of :func:`front_position`: :math:`L_0(t)` with the reason the integration ended.

    Behaves like the array ``L0`` (``np.asarray(traj)``, indexing, ``len``). Entries at
    requested times past a terminal event are NaN: nothing is extrapolated past a
    singularity.

    Attributes
    ----------
    t, L0 : ndarray
        Requested times and half-widths (NaN after ``t_end``).
    status : str
        ``"completed"`` or the terminal event: ``"blow-up"`` (finite-time singularity),
        ``"max-width"`` (exceeded ``L_max`` without a finite-time singularity),
        ``"retracted"`` (below ``L_min``), ``"target"`` (reached ``L_target``).
    t_end : float
        Time the integration stopped.
    t_singular : float or None
        Estimated blow-up time when ``status == "blow-up"``.
    message : str
    sol : callable
        Dense output ``L0(t)`` valid on ``[0, t_end]``.
    """

    t: NDArray
    L0: NDArray
    status: str
    t_end: float
    message: str
    t_singular: float | None = None
    sol: object = field(default=None, repr=False)

    @property
    def event(self) -> str | None:
        """The terminal event that ended the run, or ``None`` if it completed."""
        return None if self.status == "completed" else self.status

    def __array__(self, dtype=None, copy=None):  # noqa: ANN001
        return np.asarray(self.L0, dtype=dtype)

    def __len__(self) -> int:
        return len(self.L0)

    def __getitem__(self, item):  # noqa: ANN001
        return self.L0[item]


def front_position(
    t: ArrayLike,
    Lambda: float,
    beta: float,
    alpha: float,
    L0_initial: float = 1.0,
    *,
    L_target: float | None = None,
    L_min: float = 1e-3,
    L_max: float = 1e6,
    rtol: float = 1e-11,
    atol: float = 1e-13,
) -> FrontTrajectory:
    """Integrate the base-flow kinematics :math:`dL_0/dt = u_0(L_0)` (eq. baseflow_kinematic).

    The ODE is integrated for :math:`\\ln L_0` with an adaptive 8th-order Runge-Kutta
    method (DOP853) with dense output, so exponential spreading and retraction are both
    resolved at constant relative accuracy. Terminal events: :math:`L_0 \\ge L_{max}`
    (classified as a finite-time ``"blow-up"`` when the local growth exponent
    :math:`d\\ln u_0/d\\ln L_0 > 1`, e.g. :math:`\\Lambda=\\beta=\\alpha=0` where
    :math:`L_0 = 1/(1 - t/6)`), :math:`L_0 \\le L_{min}` (``"retracted"``), and
    :math:`L_0 = L_{target}` if given.

    Parameters
    ----------
    t : array_like
        Non-decreasing output times, ``t >= 0``; integration runs from 0 to ``max(t)``.
    Lambda, beta, alpha : float
        Dimensionless parameters.
    L0_initial : float
        Initial half-width (1 in the paper's scaling).
    L_target, L_min, L_max : float
        Event thresholds.
    rtol, atol : float
        Tolerances of the integrator (on :math:`\\ln L_0`).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
        raise ValueError("front_position: t must be finite, >= 0 and non-decreasing")
    params = Parameters(Lambda, beta, alpha)  # validates
    if not (np.isfinite(L0_initial) and L0_initial > 0):
        raise ValueError("L0_initial must be a finite number > 0")
    if not (0 < L_min < L0_initial < L_max):
        raise ValueError("need 0 < L_min < L0_initial < L_max")

    def rhs(_t: float, s: NDArray) -> NDArray:
        L = np.exp(s)
        return edge_speed(L, params.Lambda, params.beta, params.alpha) / L

    def ev_max(_t: float, s: NDArray) -> float:
        return s[0] - np.log(L_max)

    def ev_min(_t: float, s: NDArray) -> float:
        return s[0] - np.log(L_min)

    events = [ev_max, ev_min]
    for ev in events:
        ev.terminal = True  # type: ignore[attr-defined]
    if L_target is not None:
        if not (np.isfinite(L_target) and L_target > 0):
            raise ValueError("L_target must be a finite number > 0")

        def ev_target(_t: float, s: NDArray) -> float:
            return s[0] - np.log(L_target)

        ev_target.terminal = True  # type: ignore[attr-defined]
        events.append(ev_target)

    t_final = float(t[-1])
    if t_final == 0.0:
        return FrontTrajectory(
            t,
            np.full_like(t, L0_initial),
            "completed",
            0.0,
            "no time to integrate",
            sol=lambda tt: L0_initial + 0 * tt,
        )
    sol = solve_ivp(
        rhs,
        (0.0, t_final),
        [np.log(L0_initial)],
        method="DOP853",
        dense_output=True,
        events=events,
        rtol=rtol,
        atol=atol,
    )
    if sol.status < 0:
        raise RuntimeError(f"front_position: integrator failed: {sol.message}")
    t_end = float(sol.t[-1])
    status, message, t_sing = "completed", f"integrated to t = {t_end:g}", None
    names = ["max-width", "retracted", "target"]
    for i, te in enumerate(sol.t_events):
        if len(te):
            status = names[i]
            t_end = float(te[0])
    if status == "max-width":
        # Local power law u0 ~ L^p near L_max: p > 1 means a finite-time singularity.
        L = np.array([L_max / 1.01, L_max])
        u = edge_speed(L, params.Lambda, params.beta, params.alpha)
        p = np.log(u[1] / u[0]) / np.log(L[1] / L[0])
        if p > 1.01:
            status = "blow-up"
            t_sing = t_end + L_max / ((p - 1.0) * u[1])
            message = (
                f"finite-time blow-up: L0 reached {L_max:g} at t = {t_end:.6g}; "
                f"singularity at t* ~ {t_sing:.6g} (u0 ~ L0^{p:.3g})"
            )
        else:
            message = f"L0 exceeded L_max = {L_max:g} at t = {t_end:.6g}"
    elif status == "retracted":
        message = f"front retracted below L_min = {L_min:g} at t = {t_end:.6g}"
    elif status == "target":
        message = f"reached L_target = {L_target:g} at t = {t_end:.6g}"

    L0 = np.full_like(t, np.nan)
    ok = t <= t_end
    L0[ok] = np.exp(sol.sol(t[ok])[0])

    def dense(tt: ArrayLike) -> NDArray:
        tt = np.asarray(tt, dtype=float)
        out = np.exp(sol.sol(np.clip(tt, 0.0, t_end))[0])
        return np.where((tt >= 0) & (tt <= t_end), out, np.nan)

    return FrontTrajectory(t, L0, status, t_end, message, t_sing, sol=dense)
