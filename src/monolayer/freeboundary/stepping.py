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

Which method to pick: ``"abm4"`` (variable-step Adams-Bashforth-Moulton PECE of order 4,
two evaluations a step after a Bogacki-Shampine start) is the default: it has the lowest
error per evaluation in the work-precision comparison (``benchmarks/bench_steppers.py``),
and its output times are read off the step's cubic Hermite interpolant
(:func:`hermite_interpolant`) instead of bounding the step: on the Fig. 4(e) run, 72
evaluations against 258 for ``"rk45"`` (Dormand-Prince 5(4), 6 new evaluations per step,
the baseline, which lands on its 41 output times). ``"rk23"``
(Bogacki-Shampine 3(2), 3 per step) is cheap at loose tolerances (``rtol >= 1e-3``).
For strong surface tension, where explicit methods are held to the capillary step
(:math:`\\Delta t \\lesssim h/\\mathrm{Ca}`), the IMEX BDF steppers ``"sbdf2"`` and
``"sbdf3"`` (:class:`IMEXBDF`: the tension implicit, one evaluation and one velocity solve
a step, variable step, orders 2 and 3 observed under step halving) and the semi-implicit
one-step ``"si-euler"`` (first order) and ``"si-extrap2"`` (second order) take it at the
new position. At the paper's ``Ca <= 0.05`` tension is not stiff on the default meshes
(``abm4`` takes 64 steps on Fig. 4(e) at ``Ca = 0.05`` against 48 at ``Ca = 0``). Compared
with the paper's BDF 2-5, the explicit methods need no Jacobian of the free-boundary map
(which would cost one mesh derivative per Newton step); the IMEX steppers need only the
Jacobian of the tension term at frozen geometry, which is one more velocity solve.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "EmbeddedRK",
    "ERROR_NORMS",
    "SemiImplicitEuler",
    "ExtrapolatedSemiImplicitEuler",
    "AdamsPECE",
    "IMEXBDF",
    "SBDF_MAX_RATIO",
    "STEPPERS",
    "StepOutcome",
    "get_stepper",
    "hermite_interpolant",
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


def hermite_interpolant(
    y0: Array, f0: Array, y1: Array, f1: Array, h: float, s: float
) -> tuple[Array, Array]:
    r"""State and rate at :math:`t_0 + s h` on the cubic Hermite interpolant of a step.

    The cubic through :math:`y_0, y_1` with slopes :math:`f_0 = F(y_0)`, :math:`f_1 = F(y_1)`
    at the ends of a step of size :math:`h` (:math:`0 \le s \le 1`),

    .. math::

        y(s) = (1 - s)^2 (1 + 2s)\,y_0 + s^2 (3 - 2s)\,y_1
        + h\,s (1 - s)\big[(1 - s) f_0 - s f_1\big],

    is accurate to :math:`O(h^4)` (the order of ``abm4``) without any further evaluation of
    :math:`F`; its time derivative is returned as the rate.
    """
    w0, w1 = (1 - s) ** 2 * (1 + 2 * s), s * s * (3 - 2 * s)
    v0, v1 = s * (1 - s) ** 2, -s * s * (1 - s)
    y = w0 * y0 + w1 * y1 + h * (v0 * f0 + v1 * f1)
    dw = 6 * s * (1 - s)  # d w1/ds = -d w0/ds
    rate = dw * (y1 - y0) / h + (1 - s) * (1 - 3 * s) * f0 + s * (3 * s - 2) * f1
    return y, rate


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


class AdamsPECE:
    r"""Variable-step Adams-Bashforth-Moulton of order 4 in PECE mode: two evaluations a step.

    From :math:`y_n` with :math:`f_n` and the derivatives at the three previous accepted
    times, the predictor integrates the cubic through :math:`f_{n-3}, \dots, f_n` over the
    step (Adams-Bashforth), the derivative is evaluated there, the corrector integrates the
    cubic through :math:`f_{n-2}, \dots, f_n, f^{p}_{n+1}` (Adams-Moulton), and the derivative
    is evaluated at the corrected state (it is the next step's :math:`f_n`). The weights are
    those of the actual (variable) step sizes. The local error is Milne's estimate
    :math:`C_c/(C_p - C_c)\,(y^c - y^p)`, with :math:`C_{p,c} = \int_0^1 \prod_j (s - s_j)\,ds`
    over the scaled nodes of each formula (19/270 for equal steps).

    Until three steps are on record (at the start, and after a remesh whose history could
    not be carried over: :meth:`remap`) a step of the ``starter`` (default Bogacki-Shampine
    ``rk23``, three evaluations; order 3, which does not lower the global order) is taken
    instead. The history is valid only for a step from the state the last accepted step
    produced (any other ``y`` starts afresh); a remesh carries it to the new unknowns
    (:meth:`remap`: on Fig. 4(e), 107 evaluations with four remeshes against 122 with a
    start after each). A step rejected by the error estimate is rejected before its second
    evaluation. Step sizes grow at most twofold a step (variable-step multistep stability;
    the one-step start as its controller says). The history is part of the run state
    (:meth:`state`, :meth:`set_state`), so checkpoints resume it
    exactly.

    Notes
    -----
    With ``implicit`` (set by the simulation where ``Ca > 0``) the corrector takes the edge
    tension at the corrected edge. With :math:`y_b = y_n + \Delta t\sum_{j\ge1}
    c_j f_{n+1-j}` and :math:`\tau = c_0\Delta t` the Adams-Moulton formula is
    :math:`y^c = y_b + \tau F(y^c)`; it is solved with the tension's Jacobian :math:`J`
    (as in :class:`IMEXBDF`) at the predicted geometry,

    .. math::

        y^c = y_b + \tau\,\big[F(y^p) + J\,(y^c - y^p)\big]
            = y_b + \tau\,F_\tau(y^p;\, y_b - y^p),

    one field solve on the geometry of :math:`y^p` with the tension taken at
    :math:`\mathbf x + (y_b - y^p) + \tau\mathbf u` (``fun(y_p, tau, y_b - y_p)``), the
    cost of the explicit evaluation. The difference from the exact corrector is
    :math:`\tau\,O(|y^c - y^p|) = O(\Delta t^6)`, so the order stays 4 (measured 3.35,
    3.75, 3.95 under step halving at Ca = 0.5). For the tension the step is that of the
    implicit Adams-Moulton method, whose real stability interval is :math:`[-3, 0]` in
    :math:`\lambda\Delta t` where the PECE pair's is :math:`[-1.28, 0]` (equal steps, roots
    of the characteristic polynomials): the stiffness still bounds the step, 2.3 times
    further out. On Fig. 4(e) at
    Ca = 0.05 the run takes 35 steps against 61 with the explicit corrector and 29 at
    Ca = 0; at Ca = 2-8 on h_edge = 0.1 the work still grows with Ca (``sbdf3``, A(86°)
    stable, does not; it is third order).
    """

    def __init__(self, starter: str = "rk23") -> None:
        self.name = "abm4" if starter == "rk23" else f"abm4-{starter}"
        self.order = 4
        self.stages = 2
        self.fsal = True
        self.safety = 0.9
        self.min_factor = 0.2
        self.max_factor = 2.0
        #: The run loop avoids steps of a fraction of the last before a landing time.
        self.smooth_landing = True
        #: The run's output times are read off the step's cubic Hermite interpolant
        #: (:func:`hermite_interpolant`, order 4 like the method) instead of being landed
        #: on: on Fig. 4(e) its 41 output times otherwise bound the step to 0.79 where
        #: the error control allows about 1.1.
        self.dense_output = True
        self._norm = "max"
        #: Whether the corrector takes the tension implicitly (set by the simulation:
        #: ``Ca > 0``).
        self.implicit = False
        self.starter = STEPPERS[starter]()
        self.error_order = self.starter.error_order  # of the first step (its initial size)
        self.reset()

    @property
    def norm(self) -> str:
        return self._norm

    @norm.setter
    def norm(self, value: str) -> None:
        self._norm = value
        self.starter.norm = value

    # --- history -------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the history (the unknowns changed: start, remesh)."""
        self._h: list[float] = []  # h_{n-1}, h_{n-2}, h_{n-3}: the previous step sizes
        self._f: list[Array] = []  # f_{n-1}, f_{n-2}, f_{n-3}
        self._y_last: Array | None = None  # the state the history leads to
        self._undo: tuple[list[float], list[Array], Array | None] | None = None

    def _push(self, h: float, f_n: Array, y_new: Array) -> None:
        self._undo = (list(self._h), list(self._f), self._y_last)
        self._h = [float(h), *self._h][:3]
        self._f = [np.array(f_n, dtype=float), *self._f][:3]
        self._y_last = np.array(y_new, dtype=float)

    def undo(self) -> None:
        """Take back the last accepted step (the run rejected it after all)."""
        if self._undo is not None:
            self._h, self._f, self._y_last = self._undo
            self._undo = None

    def remap(self, transfer: Callable[[Array], Array] | None) -> None:
        """Carry the history to the unknowns of a new mesh of the same edge: ``transfer``
        maps an edge rate of the old nodes to the new ones (``None``: forget the history)."""
        if transfer is None or not self._f:
            self.reset()
            return
        self._f = [transfer(f) for f in self._f]
        self._y_last = np.zeros(len(self._f[0]))  # the new mesh starts at zero displacement
        self._undo = None

    def state(self) -> dict[str, Array]:
        """The history as arrays (for a checkpoint)."""
        n = len(self._f[0]) if self._f else 0
        return {
            "h": np.array(self._h, dtype=float),
            "f": np.array(self._f, dtype=float).reshape(len(self._f), n),
            "y_last": np.zeros(0) if self._y_last is None else np.array(self._y_last),
        }

    def set_state(self, state: dict[str, Array]) -> None:
        """Restore a history from :meth:`state`."""
        self.reset()
        self._h = [float(v) for v in np.atleast_1d(state["h"])]
        self._f = [np.array(row, dtype=float) for row in np.atleast_2d(state["f"])][: len(self._h)]
        y_last = np.asarray(state["y_last"], dtype=float)
        self._y_last = y_last if y_last.size else None

    # --- the step ------------------------------------------------------------------------
    def step(self, fun, y, f0, dt, rtol, atol, scale):  # noqa: ANN001, ANN201
        """Attempt one step of size ``dt`` from ``y`` with ``f0 = F(y)``."""
        last = self._y_last
        if self._h and (last is None or last.shape != y.shape or not np.array_equal(last, y)):
            self.reset()  # not a continuation of the recorded steps
        if len(self._h) < 3:
            out = self.starter.step(fun, y, f0, dt, rtol, atol, scale)
            if out.accepted:
                self._push(dt, f0, out.y)
            # the one-step start grows as fast as its controller says, but into the first
            # multistep step by at most max_factor
            if len(self._h) >= 2:
                out.dt_next = min(out.dt_next, self.max_factor * dt)
            return out
        nodes_p = -np.cumsum([0.0, *self._h]) / dt  # 0, -h1/dt, -(h1+h2)/dt, ...
        nodes_c = np.concatenate([[1.0], nodes_p[:3]])
        wp, cp = _adams_weights(nodes_p)
        wc, cc = _adams_weights(nodes_c)
        fs = [f0, *self._f]
        nev = 0
        try:
            y_p = y + dt * sum(w * f for w, f in zip(wp, fs, strict=True))
            y_base = y + dt * sum(w * f for w, f in zip(wc[1:], fs[:3], strict=True))
            tau = dt * wc[0]
            if self.implicit:
                # y_c = y_base + tau [F(y_p) + J (y_c - y_p)]: the tension at the corrected
                # edge, one field solve on the geometry of y_p (class Notes)
                f_p = fun(y_p, tau, y_base - y_p)
            else:
                f_p = fun(y_p)
            nev += 1
            if not np.all(np.isfinite(f_p)):
                raise FloatingPointError("non-finite stage derivative")
            y_c = y_base + tau * f_p
            err_vec = cc / (cp - cc) * (y_c - y_p)
            err = scaled_error(err_vec, atol + rtol * scale, self.norm)
            factor = self.max_factor if err == 0 else self.safety * err ** (-1.0 / 5.0)
            factor = min(self.max_factor, max(self.min_factor, factor))
            if not err <= 1.0:  # rejected before the second evaluation
                return StepOutcome(y, None, err, False, dt * min(factor, 1.0), nev)
            f_c = fun(y_c)
            nev += 1
            if not np.all(np.isfinite(f_c)):
                raise FloatingPointError("non-finite stage derivative")
        except (ArithmeticError, _StageFailure):
            return StepOutcome(y, None, np.inf, False, 0.5 * dt, nev)
        self._push(dt, f0, y_c)
        return StepOutcome(y_c, f_c, err, True, dt * factor, nev)

    def __repr__(self) -> str:
        return f"AdamsPECE({self.name!r}, order 4, variable step, {self.starter.name} start)"


class IMEXBDF:
    r"""Variable-step, variable-order IMEX BDF (SBDF 1 to ``max_order``): one evaluation a step.

    The edge tension is split off as a linear implicit part: with :math:`J` its Jacobian
    at the geometry of :math:`y_n` (:math:`J\mathbf z` = the edge rate caused by the tension
    of a displacement :math:`\mathbf z`, :math:`J = -\mathrm{Ca}\,P A^{-1} P^T S`) the rest
    :math:`N = F - Jy` is extrapolated. On the nodes :math:`t_{n+1}, t_n, \dots,
    t_{n+1-k}` of the actual (variable) steps,

    .. math::

        \sum_{j=0}^{k} a_j\,y_{n+1-j} = \Delta t\Big(\sum_{j=1}^{k} e_j\,N(y_{n+1-j})
        + J y_{n+1}\Big),

    with :math:`a_j` the BDF weights (the derivative at :math:`t_{n+1}` of the interpolant
    through the :math:`k+1` nodes) and :math:`e_j` the weights of the extrapolation to
    :math:`t_{n+1}` from the :math:`k` past nodes: order :math:`k` for any fixed :math:`J`,
    and the tension is damped as by BDF (A-stable for :math:`k \le 2`, :math:`A(\alpha)` with
    :math:`\alpha = 86^\circ` for :math:`k = 3`), so its stiffness does not limit the step.
    With :math:`y^\ast = \sum e_j y_{n+1-j}`, :math:`\tau = \Delta t/a_0` and
    :math:`w = (\Delta t \sum e_j F_{n+1-j} - a_0 y^\ast - \sum_{j \ge 1} a_j y_{n+1-j})/a_0
    = \tau F_n + w'`, the step is

    .. math::

        y_{n+1} = y^\ast + (I - \tau J)^{-1} w = y^\ast + w' + \tau\,
        F_{\tau}(y_n;\, w'),

    where :math:`F_\tau(y; \mathbf z) = (I - \tau J)^{-1}(F(y) + J\mathbf z)` is one field
    solve on the geometry of :math:`y` with the tension taken at :math:`\mathbf x +
    \mathbf z + \tau\mathbf u` (``fun(y, tau, z)``; the polarity is not solved again). At
    ``Ca = 0`` (``implicit = False``) :math:`J = 0` and no extra solve is made.

    The local error is estimated after the one evaluation :math:`F(y_{n+1})` (which is the
    next step's :math:`F_n`) against the Adams-Moulton formula of order :math:`k + 1` through
    :math:`F_{n+1}, \dots, F_{n+1-k}`: :math:`\mathrm{err} = y_{n+1} - y_n - \Delta t\sum
    m_j F_{n+1-j}`, and :math:`\Delta t_{\text{new}} = \Delta t \cdot 0.9\,
    \mathrm{err}^{-1/(k+1)}`. Until ``max_order - 1`` steps are on record (at the start
    and after every remesh, which changes the unknowns) a Bogacki-Shampine step is taken
    instead (order 3: the start does not lower the global order). The order is lowered for
    a step whose size exceeds the previous one by more than the ratio the order tolerates
    (:data:`SBDF_MAX_RATIO`). The history is part of the run state (:meth:`state`,
    :meth:`set_state`), so checkpoints resume it exactly.
    """

    def __init__(self, max_order: int = 3) -> None:
        self.max_order = int(max_order)
        self.name = f"sbdf{self.max_order}"
        self.order = self.max_order
        self.starter = EmbeddedRK("rk23", _BS_A, _BS_B, _BS_BHAT, _BS_C, 3, 2)
        self.error_order = self.starter.error_order  # of the first step (its initial size)
        self.stages = 1
        self.fsal = True
        self.safety = 0.9
        self.min_factor = 0.2
        self.max_factor = 5.0
        self.smooth_landing = True
        self._norm = "max"
        #: Whether the tension is taken implicitly (set by the simulation: ``Ca > 0``).
        self.implicit = False
        self.reset()

    @property
    def norm(self) -> str:
        return self._norm

    @norm.setter
    def norm(self, value: str) -> None:
        self._norm = value
        self.starter.norm = value

    # --- history (as AdamsPECE) ----------------------------------------------------------
    def reset(self) -> None:
        """Forget the history (the unknowns changed: start, remesh)."""
        self._h: list[float] = []  # h_{n-1}, h_{n-2}, ...: the previous step sizes
        self._y: list[Array] = []  # y_{n-1}, y_{n-2}, ...
        self._f: list[Array] = []  # f_{n-1}, f_{n-2}, ...
        self._y_last: Array | None = None  # the state the history leads to
        self._undo: tuple[list[float], list[Array], list[Array], Array | None] | None = None

    def _push(self, h: float, y_n: Array, f_n: Array, y_new: Array) -> None:
        self._undo = (list(self._h), list(self._y), list(self._f), self._y_last)
        keep = self.max_order - 1
        self._h = [float(h), *self._h][:keep]
        self._y = [np.array(y_n, dtype=float), *self._y][:keep]
        self._f = [np.array(f_n, dtype=float), *self._f][:keep]
        self._y_last = np.array(y_new, dtype=float)

    def undo(self) -> None:
        """Take back the last accepted step (the run rejected it after all)."""
        if self._undo is not None:
            self._h, self._y, self._f, self._y_last = self._undo
            self._undo = None

    def remap(self, transfer: Callable[[Array], Array] | None) -> None:
        """Carry the history to the unknowns of a new mesh of the same edge (``transfer``
        maps an edge field of the old nodes to the new ones; ``None``: forget it). The past
        states become the displacements of the new nodes from their present positions."""
        if transfer is None or not self._f or self._y_last is None:
            self.reset()
            return
        y_n = self._y_last
        self._y = [transfer(y - y_n) for y in self._y]
        self._f = [transfer(f) for f in self._f]
        self._y_last = np.zeros(len(self._f[0]))
        self._undo = None

    def state(self) -> dict[str, Array]:
        """The history as arrays (for a checkpoint)."""
        n = len(self._f[0]) if self._f else 0
        return {
            "h": np.array(self._h, dtype=float),
            "y": np.array(self._y, dtype=float).reshape(len(self._y), n),
            "f": np.array(self._f, dtype=float).reshape(len(self._f), n),
            "y_last": np.zeros(0) if self._y_last is None else np.array(self._y_last),
        }

    def set_state(self, state: dict[str, Array]) -> None:
        """Restore a history from :meth:`state`."""
        self.reset()
        self._h = [float(v) for v in np.atleast_1d(state["h"])]
        m = len(self._h)
        self._y = [np.array(row, dtype=float) for row in np.atleast_2d(state["y"])][:m]
        self._f = [np.array(row, dtype=float) for row in np.atleast_2d(state["f"])][:m]
        y_last = np.asarray(state["y_last"], dtype=float)
        self._y_last = y_last if y_last.size else None

    def _step_order(self, dt: float) -> int:
        """The order of a step of size ``dt``: ``max_order``, lowered while the step grows
        by more than the order tolerates."""
        k = self.max_order
        while k > 1 and dt > SBDF_MAX_RATIO[k] * self._h[0]:
            k -= 1
        return k

    # --- the step ------------------------------------------------------------------------
    def step(self, fun, y, f0, dt, rtol, atol, scale):  # noqa: ANN001, ANN201
        """Attempt one step of size ``dt`` from ``y`` with ``f0 = F(y)``."""
        last = self._y_last
        if self._h and (last is None or last.shape != y.shape or not np.array_equal(last, y)):
            self.reset()  # not a continuation of the recorded steps
        if len(self._h) < self.max_order - 1:
            out = self.starter.step(fun, y, f0, dt, rtol, atol, scale)
            if out.accepted:
                self._push(dt, y, f0, out.y)
            out.dt_next = min(out.dt_next, SBDF_MAX_RATIO[self.max_order] * dt)
            return out
        k = self._step_order(dt)
        nodes = np.concatenate([[1.0, 0.0], -np.cumsum(self._h[: k - 1]) / dt])
        a = _bdf_weights(nodes)
        e = _extrapolation_weights(nodes[1:])
        ys = [y, *self._y[: k - 1]]
        fs = [f0, *self._f[: k - 1]]
        y_star = sum(w * v for w, v in zip(e, ys, strict=True))
        w = (dt * sum(c * f for c, f in zip(e, fs, strict=True)) - a[0] * y_star) / a[0]
        w -= sum(c * v for c, v in zip(a[1:], ys, strict=True)) / a[0]
        tau = dt / a[0]
        nev = 0
        try:
            if self.implicit:
                w_rest = w - tau * f0
                f_tau = fun(y, tau, w_rest)
                nev += 1
                y_new = y_star + w_rest + tau * f_tau
            else:
                y_new = y_star + w
            f_new = fun(y_new)
            nev += 1
            if not (np.all(np.isfinite(y_new)) and np.all(np.isfinite(f_new))):
                raise FloatingPointError("non-finite stage derivative")
        except (ArithmeticError, _StageFailure):
            return StepOutcome(y, None, np.inf, False, 0.5 * dt, nev)
        m, _ = _adams_weights(nodes)  # Adams-Moulton of order k + 1: the error reference
        y_ref = y + dt * sum(c * f for c, f in zip(m, [f_new, *fs], strict=True))
        err = scaled_error(y_new - y_ref, atol + rtol * scale, self.norm)
        accepted = err <= 1.0
        factor = self.max_factor if err == 0 else self.safety * err ** (-1.0 / (k + 1))
        factor = min(self.max_factor, max(self.min_factor, factor))
        if not accepted:
            return StepOutcome(y, None, err, False, dt * min(factor, 1.0), nev)
        self._push(dt, y, f0, y_new)
        factor = min(factor, SBDF_MAX_RATIO[self.max_order])
        return StepOutcome(y_new, f_new, err, True, dt * factor, nev)

    def __repr__(self) -> str:
        return f"IMEXBDF({self.name!r}, order 1..{self.max_order}, variable step)"


#: Largest ratio of consecutive steps at each order of :class:`IMEXBDF` (variable-step BDF2
#: is zero-stable below 1 + sqrt(2); BDF3 is given a little more than its 1.62 worst-case
#: bound: the error control catches a growing parasitic mode).
SBDF_MAX_RATIO = {1: math.inf, 2: 2.4, 3: 1.8}


def _bdf_weights(nodes: Array) -> Array:
    """Weights :math:`a_j` of :math:`p'(s_0) = \\sum a_j y_j` for the interpolant through
    ``nodes`` (in units of the step)."""
    n = len(nodes)
    vander = np.vander(nodes, n, increasing=True)  # row j: s_j^i
    d = np.array([i * nodes[0] ** (i - 1) if i else 0.0 for i in range(n)])
    return np.linalg.solve(vander.T, d)


def _extrapolation_weights(nodes: Array) -> Array:
    """Weights of :math:`p(1)` for the interpolant through ``nodes``."""
    n = len(nodes)
    vander = np.vander(nodes, n, increasing=True)
    return np.linalg.solve(vander.T, np.ones(n))


def _adams_weights(nodes: Array) -> tuple[Array, float]:
    r"""Weights of :math:`\int_0^1 p(s)\,ds` for the interpolant through ``nodes``, and the
    error constant :math:`\int_0^1 \prod_j (s - s_j)\,ds`."""
    n = len(nodes)
    vander = np.vander(nodes, n, increasing=True)  # row j: s_j^k
    moments = 1.0 / np.arange(1, n + 1)
    weights = np.linalg.solve(vander.T, moments)
    poly = np.poly(nodes)[::-1]  # coefficients of prod (s - s_j), increasing powers
    constant = float(np.sum(poly / np.arange(1, n + 2)))
    return weights, constant


STEPPERS: dict[str, Callable[[], EmbeddedRK | SemiImplicitEuler | AdamsPECE | IMEXBDF]] = {
    "rk45": lambda: EmbeddedRK("rk45", _DP_A, _DP_B, _DP_BHAT, _DP_C, 5, 4),
    "rk23": lambda: EmbeddedRK("rk23", _BS_A, _BS_B, _BS_BHAT, _BS_C, 3, 2),
    "heun21": lambda: EmbeddedRK("heun21", _HE_A, _HE_B, _HE_BHAT, _HE_C, 2, 1),
    "si-euler": SemiImplicitEuler,
    "si-extrap2": ExtrapolatedSemiImplicitEuler,
    "abm4": AdamsPECE,
    "sbdf2": lambda: IMEXBDF(2),
    "sbdf3": lambda: IMEXBDF(3),
}


def get_stepper(name: str) -> EmbeddedRK | SemiImplicitEuler | AdamsPECE | IMEXBDF:
    """A new integrator by registry name (:data:`STEPPERS`)."""
    try:
        return STEPPERS[name]()
    except KeyError:
        raise ValueError(
            f"unknown time stepper {name!r}; choose one of {', '.join(STEPPERS)}"
        ) from None
