"""Adaptive, error-controlled time integrators for the edge ODE :math:`\\dot y = F(y)`.

After discretisation in space the free-boundary problem is an autonomous ODE for the edge
displacement coefficients :math:`y` (each evaluation of :math:`F` solves the polarity and
force-balance problems on the domain bounded by :math:`y`). The integrators are explicit
embedded Runge-Kutta pairs with the first-same-as-last property, with the standard
controller on the maximum norm (by default; :data:`ERROR_NORMS`) of the scaled local error
estimate,

.. math::

    \\mathrm{err} = \\Big\\| \\frac{y_{n+1} - \\hat y_{n+1}}{\\mathrm{atol} + \\mathrm{rtol}\\,
    s} \\Big\\|_{\\infty}, \\qquad
    \\Delta t_{\\text{new}} = \\Delta t\\,\\min\\big(f_{\\max}, \\max(f_{\\min},
    0.9\\,\\mathrm{err}^{-1/(q+1)})\\big),

where :math:`s` is the height of the domain (largest edge height, at least 1) and :math:`q`
the lower order of the pair; a step is accepted when :math:`\\mathrm{err} \\le 1`.

Which method to pick: ``"rk45"`` (Dormand-Prince 5(4), 6 new evaluations per step) is the
default and the most efficient at ``rtol <= 1e-4``; ``"rk23"`` (Bogacki-Shampine 3(2), 3 per
step) is cheaper at loose tolerances (``rtol >= 1e-3``). ``"si-euler"`` (semi-implicit
surface tension, first order) is for large ``Ca`` on fine meshes, where the explicit pairs
are limited by the capillary time step. Compared with the paper's BDF 2-5,
an explicit pair needs no Jacobian of the free-boundary map (which would cost one mesh
derivative per Newton step), and its work per unit accuracy is lower for the smooth, non-stiff
edge dynamics at Ca = 0; surface tension adds stiffness that error control handles by smaller
steps (stability bound :math:`\\Delta t \\lesssim h/\\mathrm{Ca}`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "EmbeddedRK",
    "ERROR_NORMS",
    "SemiImplicitEuler",
    "ExtrapolatedSemiImplicitEuler",
    "STEPPERS",
    "StepOutcome",
    "get_stepper",
    "scaled_error",
]

Array = NDArray[np.float64]

#: Norms of the scaled local error estimate. ``"max"`` bounds the error of every edge
#: coefficient (a local defect, e.g. at one node of a sulcus, is not diluted by the length of
#: the edge as in the RMS norm, where it could reach ``sqrt(N)`` times the tolerance).
ERROR_NORMS = ("max", "rms")


def scaled_error(err_vec: Array, sc: float, norm: str = "max") -> float:
    """Size of the local error estimate ``err_vec`` in units of the tolerance ``sc``."""
    if not len(err_vec):
        return 0.0
    if norm == "max":
        return float(np.max(np.abs(err_vec))) / sc
    if norm == "rms":
        return float(np.sqrt(np.mean((err_vec / sc) ** 2)))
    raise ValueError(f"unknown error norm {norm!r}; choose one of {ERROR_NORMS}")


@dataclass
class StepOutcome:
    """Result of one attempted step."""

    y: Array
    f_new: Array | None
    error: float
    accepted: bool
    dt_next: float
    evaluations: int


class EmbeddedRK:
    """Explicit embedded Runge-Kutta pair with FSAL and step-size control.

    Parameters
    ----------
    name : str
        Registry name.
    A, b, b_hat, c : arrays
        Butcher tableau; ``b`` is the propagated (higher-order) solution, ``b_hat`` the
        embedded one.
    order : int
        Order of the propagated solution.
    error_order : int
        Order of the embedded solution (the exponent of the controller uses it).
    """

    def __init__(
        self,
        name: str,
        A: Array,
        b: Array,
        b_hat: Array,
        c: Array,
        order: int,
        error_order: int,
    ) -> None:
        self.name = name
        self.A = np.asarray(A, float)
        self.b = np.asarray(b, float)
        self.e = self.b - np.asarray(b_hat, float)
        self.c = np.asarray(c, float)
        self.order = order
        self.error_order = error_order
        self.stages = len(self.b)
        self.fsal = bool(np.allclose(self.A[-1], self.b) and self.c[-1] == 1.0)
        self.safety = 0.9
        self.min_factor = 0.2
        self.max_factor = 5.0
        self.norm = "max"

    def step(
        self,
        fun: Callable[[Array], Array],
        y: Array,
        f0: Array,
        dt: float,
        rtol: float,
        atol: float,
        scale: float,
    ) -> StepOutcome:
        """Attempt one step of size ``dt`` from ``y`` with ``f0 = F(y)``.

        ``fun`` may raise :class:`FloatingPointError` or :class:`ArithmeticError` for an
        invalid stage (tangled mesh, NaN); the step then counts as rejected with dt halved.
        """
        K = np.empty((self.stages, len(y)))
        K[0] = f0
        nev = 0
        try:
            for i in range(1, self.stages):
                yi = y + dt * (self.A[i, :i] @ K[:i])
                K[i] = fun(yi)
                nev += 1
                if not np.all(np.isfinite(K[i])):
                    raise FloatingPointError("non-finite stage derivative")
            if self.fsal:
                y_new = yi
                f_new = K[-1]
            else:
                y_new = y + dt * (self.b @ K)
                f_new = None
        except (ArithmeticError, _StageFailure):
            return StepOutcome(y, None, np.inf, False, 0.5 * dt, nev)
        err_vec = dt * (self.e @ K)
        sc = atol + rtol * scale
        err = scaled_error(err_vec, sc, self.norm)
        accepted = err <= 1.0
        if err == 0.0:
            factor = self.max_factor
        else:
            factor = self.safety * err ** (-1.0 / (self.error_order + 1))
            factor = min(self.max_factor, max(self.min_factor, factor))
        if not accepted:
            factor = min(factor, 1.0)
        return StepOutcome(y_new if accepted else y, f_new, err, accepted, dt * factor, nev)

    def __repr__(self) -> str:
        return f"EmbeddedRK({self.name!r}, order {self.order}({self.error_order}))"


class _StageFailure(Exception):
    """Raised by a right-hand side whose stage geometry is invalid."""


StageFailure = _StageFailure

_DP_A = np.array(
    [
        [0, 0, 0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
        [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0],
    ]
)
_DP_B = _DP_A[-1].copy()
_DP_BHAT = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])
_DP_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])

_BS_A = np.array([[0, 0, 0, 0], [1 / 2, 0, 0, 0], [0, 3 / 4, 0, 0], [2 / 9, 1 / 3, 4 / 9, 0]])
_BS_B = _BS_A[-1].copy()
_BS_BHAT = np.array([7 / 24, 1 / 4, 1 / 3, 1 / 8])
_BS_C = np.array([0, 1 / 2, 3 / 4, 1])

# Heun-Euler 2(1): the cheapest pair, for tests and very loose tolerances.
_HE_A = np.array([[0, 0], [1, 0]])
_HE_B = np.array([1 / 2, 1 / 2])
_HE_BHAT = np.array([1.0, 0.0])
_HE_C = np.array([0, 1])


class SemiImplicitEuler:
    """Semi-implicit Euler for stiff surface tension, with step-doubling error control.

    One step is :math:`y_{n+1} = y_n + \\Delta t\\,F_{\\Delta t}(y_n)`, where
    :math:`F_\\tau` solves the force balance with the edge-tension term taken at the new
    position :math:`x + \\tau u` (``fun(y, tau)``; see
    :class:`~monolayer.freeboundary.equations.FieldSolver`), so that the step is not bound
    by the capillary stability limit. The error is estimated by comparing one step of
    :math:`\\Delta t` with two of :math:`\\Delta t/2` (the latter is kept): first order, three
    evaluations per step. Use it only when surface tension makes ``rk45`` take tiny steps.
    """

    #: Keep the Richardson extrapolation ``2 y_{h/2,h/2} - y_h`` (order 2) instead of the
    #: two half steps (order 1); set by the ``"si-extrap2"`` registry entry.
    extrapolate = False

    def __init__(self) -> None:
        self.name = "si-extrap2" if self.extrapolate else "si-euler"
        self.order = 2 if self.extrapolate else 1
        self.error_order = 1
        self.stages = 3
        self.fsal = False
        self.safety = 0.9
        self.min_factor = 0.2
        self.max_factor = 5.0
        self.norm = "max"

    def step(self, fun, y, f0, dt, rtol, atol, scale):  # noqa: ANN001, ANN201
        """Attempt one step (``f0`` is unused: the stage operator depends on ``dt``)."""
        nev = 0
        try:
            full = y + dt * fun(y, dt)
            half = y + 0.5 * dt * fun(y, 0.5 * dt)
            two = half + 0.5 * dt * fun(half, 0.5 * dt)
            nev = 3
            if not (np.all(np.isfinite(full)) and np.all(np.isfinite(two))):
                raise FloatingPointError("non-finite stage")
        except (ArithmeticError, _StageFailure):
            return StepOutcome(y, None, np.inf, False, 0.5 * dt, nev)
        sc = atol + rtol * scale
        err = scaled_error(two - full, sc, self.norm)
        accepted = err <= 1.0
        factor = self.max_factor if err == 0 else self.safety * err ** (-1.0 / 2.0)
        factor = min(self.max_factor, max(self.min_factor, factor))
        if not accepted:
            factor = min(factor, 1.0)
        new = (2.0 * two - full) if self.extrapolate else two
        return StepOutcome(new if accepted else y, None, err, accepted, dt * factor, nev)

    def __repr__(self) -> str:
        return f"SemiImplicitEuler({self.name!r}, order {self.order}, step doubling)"


class ExtrapolatedSemiImplicitEuler(SemiImplicitEuler):
    r"""Semi-implicit Euler with Richardson extrapolation: second order, L-stable.

    The same three solves as ``si-euler`` (one step of :math:`\Delta t`, two of
    :math:`\Delta t/2`), but the step propagates :math:`2y_{\Delta t/2,\Delta t/2} -
    y_{\Delta t}`. The semi-implicit Euler step is a linearly implicit (W-) method whose
    local error has an expansion in powers of :math:`\Delta t` whatever the approximate
    Jacobian, so the extrapolation is second order; its stability function
    :math:`2/(1 - z/2)^2 - 1/(1 - z)` for the implicit (surface-tension) part tends to 0 as
    :math:`z \to -\infty`, so stiff capillary modes are damped, not amplified. The error
    control uses the difference of the two first-order results (conservative).

    Measured: observed order 1.97 under step halving on the finite-element problem at
    ``Ca = 0.5`` (``si-euler`` 0.99; ``tests/test_surface_tension_stepping.py``). At the
    paper's ``Ca <= 0.05`` surface tension is not stiff on the default meshes: the Fig. 4(e)
    case to t = 25 took 34 ``rk45`` steps (208 evaluations) at both ``Ca = 0`` and 0.05,
    against 193 steps (779 evaluations) of ``si-extrap2`` whose first-order error control is
    the limit there; use it when strong tension holds ``rk45`` to the capillary step.
    """

    extrapolate = True


STEPPERS: dict[str, Callable[[], EmbeddedRK | SemiImplicitEuler]] = {
    "rk45": lambda: EmbeddedRK("rk45", _DP_A, _DP_B, _DP_BHAT, _DP_C, 5, 4),
    "rk23": lambda: EmbeddedRK("rk23", _BS_A, _BS_B, _BS_BHAT, _BS_C, 3, 2),
    "heun21": lambda: EmbeddedRK("heun21", _HE_A, _HE_B, _HE_BHAT, _HE_C, 2, 1),
    "si-euler": SemiImplicitEuler,
    "si-extrap2": ExtrapolatedSemiImplicitEuler,
}


def get_stepper(name: str) -> EmbeddedRK | SemiImplicitEuler:
    """A new integrator by registry name (:data:`STEPPERS`)."""
    try:
        return STEPPERS[name]()
    except KeyError:
        raise ValueError(
            f"unknown time stepper {name!r}; choose one of {', '.join(STEPPERS)}"
        ) from None
