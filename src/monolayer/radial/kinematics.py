r"""Radius trajectories of discs and rings, and the critical radius of a disc.

The edges move with the base flow (paper eq. kinematic for an axisymmetric edge):

.. math::

    \frac{dR}{dt} = u(R) \ \text{(disc)}, \qquad
    \frac{dR_{in}}{dt} = u(R_{in}),\ \frac{dR_{out}}{dt} = u(R_{out}) \ \text{(ring)},

with the edge speeds of :mod:`monolayer.radial.baseflow`. At
:math:`\Lambda = \beta = \alpha = \mathrm{Ca} = 0`, :math:`\dot R = R^2/8`, so
:math:`R = R_0/(1 - R_0 t/8)` blows up at :math:`t = 8/R_0`.

The critical radius :math:`R_c` is where the disc's edge speed changes sign: for
:math:`\Lambda = \beta = 0`, :math:`\dot R = (R^2 + \alpha R)/8 - \mathrm{Ca}/2` and
:math:`R_c = \big(-\alpha + \sqrt{\alpha^2 + 16\,\mathrm{Ca}}\big)/2`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from monolayer.radial.baseflow import (
    R_MAX,
    R_MIN,
    _check_radii,
    _parameters,
    edge_speed,
    ring_speeds,
)

__all__ = [
    "RadiusTrajectory",
    "RingTrajectory",
    "CriticalRadius",
    "radius",
    "ring_radii",
    "critical_radius",
    "critical_radius_map",
]


def _times(t: ArrayLike, who: str) -> NDArray:
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
        raise ValueError(f"{who}: t must be finite, >= 0 and non-decreasing")
    return t


def _growth_exponent(R: float, Lambda: float, beta: float, alpha: float, Ca: float) -> float:
    """Local power :math:`d\\ln\\dot R/d\\ln R` near ``R`` (``> 1``: finite-time blow-up)."""
    Rs = np.array([R / 1.01, R])
    u = edge_speed(Rs, Lambda, beta, alpha, Ca)
    if np.any(u <= 0):
        return 0.0
    return float(np.log(u[1] / u[0]) / np.log(1.01))


@dataclass
class RadiusTrajectory:
    """Result of :func:`radius`: :math:`R(t)` and why the integration ended.

    Attributes
    ----------
    t, R : ndarray
        Requested times and radii (NaN after ``t_end``).
    status : str
        ``"completed"``, ``"blow-up"`` (finite-time singularity), ``"max-radius"``
        (exceeded ``R_max`` without one) or ``"retracted"`` (radius below ``R_min``: the disc
        retracts to zero radius).
    t_end : float
        Time the integration stopped.
    message : str
    t_singular : float or None
        Estimated blow-up time when ``status == "blow-up"``.
    """

    t: NDArray
    R: NDArray
    status: str
    t_end: float
    message: str
    t_singular: float | None = None
    sol: object = field(default=None, repr=False)

    def __array__(self, dtype=None, copy=None):  # noqa: ANN001
        return np.asarray(self.R, dtype=dtype)

    def __len__(self) -> int:
        return len(self.R)


def radius(
    t: ArrayLike,
    R0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    *,
    R_min: float = 1e-3,
    R_max: float = 1e6,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> RadiusTrajectory:
    """Integrate :math:`dR/dt = u(R)` from :math:`R(0) = R_0` (DOP853 on :math:`\\ln R`).

    Terminal events: :math:`R \\le R_{min}` (``"retracted"``) and :math:`R \\ge R_{max}`
    (``"blow-up"`` when the local exponent :math:`d\\ln\\dot R/d\\ln R > 1`, as for
    :math:`\\dot R = R^2/8`, else ``"max-radius"``). Radii at requested times after the event
    are NaN.

    Parameters
    ----------
    t : array_like
        Non-decreasing output times ``>= 0``.
    R0 : float
        Initial radius.
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters.
    R_min, R_max : float
        Event thresholds, ``R_MIN <= R_min < R0 < R_max <= R_MAX``.
    """
    t = _times(t, "radius")
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    R0 = float(R0)
    _check_radii("R0", np.asarray(R0))
    if not (R_MIN <= R_min < R0 < R_max <= R_MAX):
        raise ValueError(f"need {R_MIN:g} <= R_min < R0 < R_max <= {R_MAX:g}")

    def rhs(_t: float, s: NDArray) -> NDArray:
        R = float(np.exp(s[0]))
        return np.array([float(edge_speed(R, Lambda, beta, alpha, Ca)) / R])

    def ev_max(_t: float, s: NDArray) -> float:
        return s[0] - np.log(R_max)

    def ev_min(_t: float, s: NDArray) -> float:
        return s[0] - np.log(R_min)

    ev_max.terminal = ev_min.terminal = True  # type: ignore[attr-defined]
    t_final = float(t[-1])
    if t_final == 0.0:
        return RadiusTrajectory(t, np.full_like(t, R0), "completed", 0.0, "no time to integrate")
    sol = solve_ivp(
        rhs,
        (0.0, t_final),
        [np.log(R0)],
        method="DOP853",
        dense_output=True,
        events=[ev_max, ev_min],
        rtol=rtol,
        atol=atol,
    )
    if sol.status < 0:
        raise RuntimeError(f"radius: integrator failed: {sol.message}")
    t_end = float(sol.t[-1])
    status, message, t_sing = "completed", f"integrated to t = {t_end:g}", None
    if len(sol.t_events[0]):
        t_end = float(sol.t_events[0][0])
        p = _growth_exponent(R_max, Lambda, beta, alpha, Ca)
        if p > 1.01:
            u = float(edge_speed(R_max, Lambda, beta, alpha, Ca))
            status, t_sing = "blow-up", t_end + R_max / ((p - 1.0) * u)
            message = (
                f"finite-time blow-up: R reached {R_max:g} at t = {t_end:.6g}; "
                f"singularity at t* ~ {t_sing:.6g} (dR/dt ~ R^{p:.3g})"
            )
        else:
            status, message = "max-radius", f"R exceeded R_max = {R_max:g} at t = {t_end:.6g}"
    elif len(sol.t_events[1]):
        t_end = float(sol.t_events[1][0])
        status = "retracted"
        message = f"the disc retracted to zero radius: R < R_min = {R_min:g} at t = {t_end:.6g}"
    R = np.full_like(t, np.nan)
    ok = t <= t_end
    R[ok] = np.exp(sol.sol(t[ok])[0])
    return RadiusTrajectory(t, R, status, t_end, message, t_sing, sol=sol.sol)


@dataclass
class RingTrajectory:
    """Result of :func:`ring_radii`: :math:`R_{in}(t)`, :math:`R_{out}(t)` (NaN after
    ``t_end``) and ``status``: ``"completed"``, ``"hole-closed"`` (:math:`R_{in} \\le
    R_{min}`), ``"width-vanished"`` (:math:`R_{out} - R_{in} \\le W_{min}`), ``"blow-up"`` or
    ``"max-radius"`` (:math:`R_{out} \\ge R_{max}`)."""

    t: NDArray
    R_in: NDArray
    R_out: NDArray
    status: str
    t_end: float
    message: str
    sol: object = field(default=None, repr=False)


def ring_radii(
    t: ArrayLike,
    R_in0: float,
    R_out0: float,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    *,
    R_min: float = 1e-3,
    W_min: float = 1e-3,
    R_max: float = 1e6,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> RingTrajectory:
    """Integrate :math:`\\dot R_{in} = u(R_{in})`, :math:`\\dot R_{out} = u(R_{out})`.

    DOP853 on :math:`(\\ln R_{in}, \\ln R_{out})` with terminal events: the hole closes
    (:math:`R_{in} \\le R_{min}`), the ring's width vanishes
    (:math:`R_{out} - R_{in} \\le W_{min}`), blow-up (:math:`R_{out} \\ge R_{max}`).
    """
    t = _times(t, "ring_radii")
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    R_in0, R_out0 = float(R_in0), float(R_out0)
    _check_radii("R_in0", np.asarray(R_in0))
    _check_radii("R_out0", np.asarray(R_out0))
    if not R_in0 < R_out0:
        raise ValueError("need R_in0 < R_out0")
    if not (R_MIN <= R_min < R_in0 and 0 < W_min < R_out0 - R_in0 and R_out0 < R_max <= R_MAX):
        raise ValueError("need R_min < R_in0, 0 < W_min < R_out0 - R_in0, R_out0 < R_max")

    def rhs(_t: float, s: NDArray) -> NDArray:
        a, b = np.exp(s)
        ui, uo = ring_speeds(a, b, Lambda, beta, alpha, Ca)
        return np.array([float(ui) / a, float(uo) / b])

    def ev_hole(_t: float, s: NDArray) -> float:
        return s[0] - np.log(R_min)

    def ev_width(_t: float, s: NDArray) -> float:
        return np.exp(s[1]) - np.exp(s[0]) - W_min

    def ev_max(_t: float, s: NDArray) -> float:
        return s[1] - np.log(R_max)

    events = [ev_hole, ev_width, ev_max]
    for ev in events:
        ev.terminal = True  # type: ignore[attr-defined]
    t_final = float(t[-1])
    if t_final == 0.0:
        return RingTrajectory(
            t,
            np.full_like(t, R_in0),
            np.full_like(t, R_out0),
            "completed",
            0.0,
            "no time to integrate",
        )
    sol = solve_ivp(
        rhs,
        (0.0, t_final),
        np.log([R_in0, R_out0]),
        method="DOP853",
        dense_output=True,
        events=events,
        rtol=rtol,
        atol=atol,
    )
    if sol.status < 0:
        raise RuntimeError(f"ring_radii: integrator failed: {sol.message}")
    t_end = float(sol.t[-1])
    status, message = "completed", f"integrated to t = {t_end:g}"
    hit = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
    if hit:
        t_end, i = min(hit)
        if i == 0:
            status, message = (
                "hole-closed",
                f"the hole closed (R_in < {R_min:g}) at t = {t_end:.6g}",
            )
        elif i == 1:
            status = "width-vanished"
            message = f"the ring's width fell below {W_min:g} at t = {t_end:.6g}"
        else:
            R_end = float(np.exp(sol.sol(t_end)[1]))
            p = _growth_exponent(R_end, Lambda, beta, alpha, Ca)
            status = "blow-up" if p > 1.01 else "max-radius"
            message = f"R_out reached {R_max:g} at t = {t_end:.6g}" + (
                f" (finite-time blow-up, dR/dt ~ R^{p:.3g})" if p > 1.01 else ""
            )
    R_in = np.full_like(t, np.nan)
    R_out = np.full_like(t, np.nan)
    ok = t <= t_end
    if np.any(ok):
        s = np.exp(sol.sol(t[ok]))
        R_in[ok], R_out[ok] = s[0], s[1]
    return RingTrajectory(t, R_in, R_out, status, t_end, message, sol=sol.sol)


# --- critical radius ---------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalRadius:
    """Radius :math:`R_c` where the disc's edge speed changes sign.

    Attributes
    ----------
    R : float
        The smallest sign change in ``[R_lo, R_hi]``, NaN when there is none.
    roots : tuple of float
        All sign changes found (on a log grid, refined by Brent's method).
    status : str
        ``"found"`` or ``"none"``.
    message : str
        Which way the disc moves on either side, or why there is no root (the sign of
        :math:`\\dot R` on the whole range).
    unstable : bool or None
        True where :math:`d\\dot R/dR > 0` at :math:`R_c` (larger discs spread, smaller
        ones retract: the rest state is unstable), None without a root.
    """

    R: float
    roots: tuple[float, ...]
    status: str
    message: str
    unstable: bool | None = None


def critical_radius(
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    *,
    R_range: tuple[float, float] = (1e-4, 1e4),
    n_grid: int = 81,
) -> CriticalRadius:
    """Critical radius :math:`R_c`: :math:`\\dot R(R_c) = 0` (see :class:`CriticalRadius`).

    :math:`\\dot R` is sampled on ``n_grid`` log-spaced radii of ``R_range``; each sign
    change is refined with Brent's method to :math:`10^{-14}` relative. Where
    :math:`\\dot R` keeps one sign the result is NaN with ``status == "none"`` and a message
    saying whether all discs spread or all retract in that range.
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    lo, hi = (float(v) for v in R_range)
    if not (R_MIN <= lo < hi <= R_MAX) or n_grid < 2:
        raise ValueError(f"need {R_MIN:g} <= R_range[0] < R_range[1] <= {R_MAX:g}, n_grid >= 2")
    Rg = np.geomspace(lo, hi, int(n_grid))
    u = edge_speed(Rg, Lambda, beta, alpha, Ca)

    def f(R: float) -> float:
        return float(edge_speed(R, Lambda, beta, alpha, Ca))

    roots = []
    for i in np.flatnonzero(np.sign(u[:-1]) * np.sign(u[1:]) <= 0):
        if u[i] == 0.0:
            roots.append(float(Rg[i]))
            continue
        if u[i + 1] == 0.0:
            continue
        roots.append(float(brentq(f, Rg[i], Rg[i + 1], xtol=1e-300, rtol=1e-15, maxiter=200)))
    if u[-1] == 0.0:
        roots.append(float(Rg[-1]))
    if not roots:
        how = "spread (dR/dt > 0)" if u[0] > 0 else "retract (dR/dt < 0)"
        return CriticalRadius(
            np.nan, (), "none", f"no critical radius in [{lo:g}, {hi:g}]: all discs {how}"
        )
    Rc = roots[0]
    slope = f(Rc * (1 + 1e-6)) - f(Rc * (1 - 1e-6))
    unstable = bool(slope > 0)
    side = (
        "discs larger than R_c spread, smaller ones retract"
        if unstable
        else "discs larger than R_c retract, smaller ones spread"
    )
    if len(roots) > 1:  # the edge speed changes sign again: a band of radii, a stable size
        R2 = roots[1]
        side = (
            f"discs between R_c and R_2 = {R2:.10g} spread (to R_2, a stable size), smaller "
            "ones retract, larger ones shrink back to R_2"
            if unstable
            else f"discs between R_c and R_2 = {R2:.10g} retract; see .roots"
        )
        if len(roots) > 2:
            side += f"; {len(roots)} sign changes in all (.roots)"
    return CriticalRadius(Rc, tuple(roots), "found", f"R_c = {Rc:.10g}: {side}", unstable)


def critical_radius_map(
    Lambda_values: ArrayLike,
    beta_values: ArrayLike,
    alpha: float,
    Ca: float = 0.0,
    *,
    R_range: tuple[float, float] = (1e-4, 1e4),
    n_grid: int = 81,
):
    """Map of the critical radius over :math:`(\\Lambda, \\beta)`.

    Returns an ``xarray.Dataset`` with ``R_c`` (NaN where there is none), ``n_roots`` and
    ``unstable`` (1 where larger discs spread and smaller ones retract) on dimensions
    ``(Lambda, beta)``, the parameters and the package version in its attributes.
    """
    from monolayer.io.netcdf import make_dataset

    Lambda_values = np.atleast_1d(np.asarray(Lambda_values, dtype=float))
    beta_values = np.atleast_1d(np.asarray(beta_values, dtype=float))
    if Lambda_values.ndim != 1 or beta_values.ndim != 1:
        raise ValueError("Lambda_values and beta_values must be 1-D")
    for lam in Lambda_values:
        for b in beta_values:
            _parameters(lam, b, alpha, Ca)
    shape = (Lambda_values.size, beta_values.size)
    Rc = np.full(shape, np.nan)
    n = np.zeros(shape, dtype=np.int16)
    unstable = np.zeros(shape, dtype=np.int8)
    for i, lam in enumerate(Lambda_values):
        for j, b in enumerate(beta_values):
            res = critical_radius(lam, b, alpha, Ca, R_range=R_range, n_grid=n_grid)
            Rc[i, j] = res.R
            n[i, j] = len(res.roots)
            unstable[i, j] = 1 if res.unstable else 0
    return make_dataset(
        {
            "R_c": (("Lambda", "beta"), Rc, {"long_name": "critical disc radius R_c"}),
            "n_roots": (("Lambda", "beta"), n, {"long_name": "sign changes of dR/dt found"}),
            "unstable": (
                ("Lambda", "beta"),
                unstable,
                {"long_name": "1 where larger discs spread and smaller retract"},
            ),
        },
        coords={"Lambda": Lambda_values, "beta": beta_values},
        params={"alpha": alpha, "Ca": Ca},
        extra={"R_range": list(R_range), "geometry": "disc"},
    )
