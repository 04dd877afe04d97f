r"""Growth of a disc's edge modes along the spreading trajectory, and the most unstable mode.

The base disc depends on time only through :math:`R(t)`, so each mode obeys (the disc's
analogue of the strip's eqs. eqL1, L1_sol)

.. math::

    \frac{dR}{dt} = u_0(R), \qquad
    \frac{d\ln R_1}{dt} = \omega_m(R(t)) \equiv \omega_{inst}(t), \qquad
    R_1(t) = R_1(0)\exp\Big(\int_0^t\omega_m\,dt'\Big),

with :math:`\omega_m` from :func:`monolayer.radial.growth_rate`. Both are integrated
together (all modes at once) with DOP853 and dense output; the events of
:func:`monolayer.radial.radius` (retraction, blow-up, maximum radius) end the integration
and later times are NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from monolayer.parameters import Parameters
from monolayer.radial.baseflow import _check_radii, _parameters, edge_speed
from monolayer.radial.kinematics import radius
from monolayer.radial.stability import M_MAX, check_modes, growth_rate

__all__ = [
    "DiscAmplitudeResult",
    "perturbation_amplitude",
    "MostUnstableMode",
    "most_unstable_mode",
]


@dataclass
class DiscAmplitudeResult:
    """:math:`R_1(t)/R_1(0)` for each mode along :math:`R(t)`.

    Attributes
    ----------
    t : ndarray, shape (nt,)
    m : ndarray of int, shape (nm,)
    amplitude : ndarray, shape (nt, nm)
        :math:`R_1(t)/R_1(0)`; NaN after the integration ended at an event.
    omega_inst : ndarray, shape (nt, nm)
        :math:`d\\ln R_1/dt = \\omega_m(R(t))`.
    R : ndarray, shape (nt,)
        Base-state radius.
    status, message : str
        As in :class:`~monolayer.radial.RadiusTrajectory` (``"completed"``, ``"blow-up"``,
        ``"max-radius"``, ``"retracted"``).
    t_end : float
    params : Parameters
    R0 : float
    """

    t: NDArray
    m: NDArray
    amplitude: NDArray
    omega_inst: NDArray
    R: NDArray
    status: str
    t_end: float
    message: str
    params: Parameters
    R0: float
    sol: object = field(default=None, repr=False)

    def to_dataset(self):
        """``xarray.Dataset`` on ``(t, m)`` with the parameters in its attributes."""
        from monolayer.io.netcdf import make_dataset

        return make_dataset(
            {
                "amplitude": (("t", "m"), self.amplitude, {"long_name": "R1(t)/R1(0)"}),
                "omega_inst": (
                    ("t", "m"),
                    self.omega_inst,
                    {"long_name": "instantaneous growth rate d ln R1/dt"},
                ),
                "R": (("t",), self.R, {"long_name": "base-state disc radius R(t)"}),
            },
            coords={"t": self.t, "m": self.m},
            params=self.params,
            extra={
                "R0": self.R0,
                "status": self.status,
                "t_end": self.t_end,
                "message": self.message,
                "geometry": "disc",
            },
        )


def perturbation_amplitude(
    m: ArrayLike,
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
) -> DiscAmplitudeResult:
    """Amplitude ratio :math:`R_1(t)/R_1(0) = \\exp\\int_0^t\\omega_m(R(t'))\\,dt'`.

    Parameters
    ----------
    m : array_like of int
        Mode numbers (scalar or 1-D), ``0 <= m <= M_MAX``.
    t : array_like
        Non-decreasing output times ``>= 0``.
    R0 : float
        Initial radius.
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters.
    R_min, R_max, rtol, atol :
        As in :func:`monolayer.radial.radius`.

    Returns
    -------
    DiscAmplitudeResult
        ``amplitude`` and ``omega_inst`` have shape ``(len(t), len(m))``.
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    m = np.atleast_1d(check_modes(m))
    if m.ndim != 1:
        raise ValueError("perturbation_amplitude: m must be a scalar or 1-D")
    traj = radius(t, R0, Lambda, beta, alpha, Ca, R_min=R_min, R_max=R_max, rtol=rtol, atol=atol)
    t, t_end, R0 = traj.t, traj.t_end, float(R0)
    nm = m.size

    def rhs(_t: float, s: NDArray) -> NDArray:
        R = float(np.exp(s[0]))
        out = np.empty_like(s)
        out[0] = float(edge_speed(R, Lambda, beta, alpha, Ca)) / R
        out[1:] = growth_rate(m, R, Lambda, beta, alpha, Ca)
        return out

    amplitude = np.full((t.size, nm), np.nan)
    omega = np.full((t.size, nm), np.nan)
    R = np.full(t.size, np.nan)
    ok = t <= t_end
    sol = None
    if t_end > 0:
        s0 = np.concatenate([[np.log(R0)], np.zeros(nm)])
        res = solve_ivp(
            rhs, (0.0, t_end), s0, method="DOP853", dense_output=True, rtol=rtol, atol=atol
        )
        if res.status < 0:
            raise RuntimeError(f"perturbation_amplitude: integrator failed: {res.message}")
        sol = res.sol
        states = sol(t[ok])
        R[ok] = np.exp(states[0])
        amplitude[ok] = np.exp(states[1:]).T
    else:
        R[ok] = R0
        amplitude[ok] = 1.0
    if np.any(ok):
        omega[ok] = growth_rate(m[None, :], R[ok, None], Lambda, beta, alpha, Ca)
    return DiscAmplitudeResult(
        t,
        m,
        amplitude,
        omega,
        R,
        traj.status,
        t_end,
        traj.message,
        Parameters(Lambda, beta, alpha, Ca),
        R0,
        sol=sol,
    )


@dataclass(frozen=True)
class MostUnstableMode:
    """Largest :math:`\\omega_m(R)` over :math:`2 \\le m \\le m_{max}` (``m = 0``, a change
    of radius, and ``m = 1``, a translation, are not shape modes).

    ``m`` and ``omega`` are scalars for a scalar ``R``, else arrays shaped like ``R``;
    ``at_boundary`` is True where the maximum sits at ``m_max`` (raise ``m_max``) and
    ``m_max`` is the largest mode searched.
    """

    m: NDArray
    omega: NDArray
    at_boundary: NDArray
    m_max: int

    def __iter__(self):
        return iter((self.m, self.omega))


def most_unstable_mode(
    R: ArrayLike,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
    m_max: int | None = None,
) -> MostUnstableMode:
    """Most unstable azimuthal mode :math:`m^*(R) = \\arg\\max_{m \\ge 2}\\omega_m(R)`.

    With ``m_max=None`` the search starts at ``m <= 32`` and doubles the range (up to
    ``M_MAX``) while the maximum sits at its end. For large ``R``,
    :math:`m^* \\approx k_{S,m}R` with the strip's most-amplified wavenumber at
    :math:`L_0 = R`.
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    R = np.asarray(R, dtype=float)
    _check_radii("R", R)
    if m_max is not None:
        m_max = int(check_modes(m_max))
        if m_max < 2:
            raise ValueError("m_max must be >= 2")
    top = m_max if m_max is not None else 32
    while True:
        modes = np.arange(2, top + 1)
        w = growth_rate(modes[None, :], R.reshape(-1, 1), Lambda, beta, alpha, Ca)
        i = np.argmax(w, axis=1)
        edge = (i == modes.size - 1) & (modes.size > 1)
        if m_max is not None or not np.any(edge) or top >= M_MAX:
            break
        top = min(2 * top, M_MAX)
    best = modes[i]
    omega = w[np.arange(w.shape[0]), i]
    shape = R.shape
    return MostUnstableMode(
        best.reshape(shape)[()], omega.reshape(shape)[()], edge.reshape(shape)[()], int(top)
    )
