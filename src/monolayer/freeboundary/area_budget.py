"""The area budget of a run: every change of the tissue's area accounted for.

The area :math:`A` of the tissue changes only through the normal velocity of its free edges
(paper eqn kinematic, the edge moves with :math:`u\\cdot n`; on the mirror lines
:math:`u\\cdot n = 0`):

.. math::

    \\frac{dA}{dt} = Q(t) = \\oint_{\\Gamma} u\\cdot n\\, ds .

A discrete run also changes :math:`A` where the physics does not ask for it: a remesh
resamples the edge and curves a new mesh onto it, a change of topology cuts and reconnects
the edge, a piece below the area floor is removed. :class:`AreaBudget` keeps three
cumulative quantities,

.. math::

    A_{\\text{flux}}(t) = \\int_0^t Q\\,dt', \\qquad
    A_{\\text{num}}(t) = \\sum_{\\text{mesh changes}} (A_{\\text{after}} - A_{\\text{before}}),
    \\qquad
    A_{\\text{res}} = A - A(0) - A_{\\text{flux}} - A_{\\text{num}},

so that the residual is what neither the flux nor a recorded operation explains: the time
integration error of the edge (and of the quadrature of :math:`Q`) and the difference between
the interpolated edge velocity and :math:`u\\cdot n` between the edge nodes.

The flux is integrated over each accepted step with the interpolating polynomial of
:math:`Q` through the last four accepted states (the variable-step Adams-Moulton rule of
order 4, the order of the default stepper ``abm4``): local error :math:`O(\\Delta t^5)`;
with a stepper of higher order :math:`q` (``rk45``: 5), through the last :math:`q`.
At the start, and after a change of topology (where :math:`Q` jumps: the edge is new), the
rule has fewer points: until it has four, the whole stretch since the (re)start is integrated
again at every step with the polynomial through all its points, so that the integral at the
fourth point is of order 4 as well (the three rows before it carry the provisional values).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["AreaBudget", "interpolatory_integral", "AREA_DIAGNOSTICS", "QUADRATURE_POINTS"]

#: Points of the interpolating polynomial of the flux quadrature (degree 3: order 4); a run
#: whose stepper is of higher order uses as many points as its order (rk45: 5).
QUADRATURE_POINTS = 4

#: The budget's diagnostics on the time series, with their descriptions.
AREA_DIAGNOSTICS = {
    "area_flux": "time integral of the edge flux int u.n ds since t = 0 (order-4 quadrature)",
    "area_numerical": "area added (> 0) or removed by remeshing and changes of topology",
    "area_residual": "area - area(0) - area_flux - area_numerical",
}


def interpolatory_integral(times: ArrayLike, values: ArrayLike, a: float, b: float) -> float:
    """Integral over ``[a, b]`` of the polynomial through ``(times, values)``.

    .. math::

        \\int_a^b \\pi(t)\\,dt, \\qquad \\pi \\in \\mathbb P_{n-1},\\ \\pi(t_i) = Q_i,

    the variable-step Newton-Cotes / Adams-Moulton rule of order ``n`` when ``[a, b]`` is the
    last interval of ``n`` points. The times are shifted and scaled to the interval so the
    small Vandermonde system stays well conditioned.

    Parameters
    ----------
    times, values : arrays of n >= 1 points
        Distinct times and the integrand there.
    a, b : float
        The interval.
    """
    t = np.asarray(times, dtype=float)
    q = np.asarray(values, dtype=float)
    if t.shape != q.shape or t.ndim != 1 or t.size == 0:
        raise ValueError("times and values must be 1-D arrays of the same positive length")
    if t.size == 1:
        return float(q[0] * (b - a))
    centre, half = 0.5 * (t.min() + t.max()), 0.5 * (t.max() - t.min())
    if half <= 0:
        raise ValueError("the quadrature times must be distinct")
    s = (t - centre) / half
    coeffs = np.linalg.solve(np.vander(s, increasing=True), q)
    sa, sb = (a - centre) / half, (b - centre) / half
    powers = np.arange(1, t.size + 1)
    return float(half * np.sum(coeffs * (sb**powers - sa**powers) / powers))


@dataclass
class AreaBudget:
    """Cumulative area budget of a run (see the module docstring).

    Attributes
    ----------
    area0 : float
        The area at ``t = 0``.
    flux : float
        :math:`\\int_0^t Q\\,dt` to the last accepted state.
    numerical : float
        The summed area changes of the mesh operations so far.
    by_operation : dict of str to float
        ``numerical`` split by operation (``"remesh"`` or the kind of a change of topology).
    history : list of (t, Q)
        The accepted states the next step's quadrature uses (since the last change of
        topology, at most ``points - 1``).
    warned : bool
        Whether the run has already warned that ``numerical`` passed its threshold.
    conserved : dict of str to float
        The area changes that an operation made and then undid (a remesh whose new edge is
        displaced normally to the old area), summed by operation: not in ``numerical``.
    startup : bool
        Whether ``history`` is still the whole stretch since the (re)start (fewer than
        ``points`` points), integrated anew from ``flux_start`` each step.
    flux_start : float
        ``flux`` at the (re)start of the quadrature.
    points : int
        Points of the quadrature's interpolating polynomial (its order).
    """

    area0: float = math.nan
    flux: float = 0.0
    numerical: float = 0.0
    by_operation: dict[str, float] = field(default_factory=dict)
    history: list[tuple[float, float]] = field(default_factory=list)
    warned: bool = False
    conserved: dict[str, float] = field(default_factory=dict)
    startup: bool = True
    flux_start: float = 0.0
    points: int = QUADRATURE_POINTS

    @classmethod
    def started(
        cls, t: float, area: float, Q: float, points: int = QUADRATURE_POINTS
    ) -> AreaBudget:
        """The budget of a run that starts at time ``t`` with this area and flux (and a
        quadrature of ``points`` points, at least 2)."""
        if points < 2:
            raise ValueError(f"the flux quadrature needs at least 2 points, got {points}")
        return cls(area0=float(area), history=[(float(t), float(Q))], points=int(points))

    def copy(self) -> AreaBudget:
        """An independent copy (the run updates its budget in place)."""
        return AreaBudget(
            self.area0,
            self.flux,
            self.numerical,
            dict(self.by_operation),
            list(self.history),
            self.warned,
            dict(self.conserved),
            self.startup,
            self.flux_start,
            self.points,
        )

    # --- the flux --------------------------------------------------------------------------
    def _flux_to(self, t_new: float, Q_new: float, upto: float) -> float:
        """The flux integral at ``upto`` in the step to ``(t_new, Q_new)``."""
        if not self.history:
            raise RuntimeError("the area budget has no starting state")
        pts = [*self.history[-(self.points - 1) :], (float(t_new), float(Q_new))]
        times, values = zip(*pts, strict=True)
        if self.startup:  # the whole stretch since the (re)start, with all its points
            return self.flux_start + interpolatory_integral(times, values, times[0], upto)
        return self.flux + interpolatory_integral(times, values, self.history[-1][0], upto)

    def flux_at(self, t_new: float, Q_new: float, t: float) -> float:
        """``area_flux`` at a time ``t`` inside the step to ``(t_new, Q_new)`` (not taken)."""
        return self._flux_to(t_new, Q_new, t)

    def advance(self, t: float, Q: float) -> None:
        """Take the accepted step to time ``t``, where the edge flux is ``Q``."""
        if t <= self.history[-1][0]:
            raise ValueError(f"the budget is at t = {self.history[-1][0]!r}, not before {t!r}")
        self.flux = self._flux_to(t, Q, t)
        points = [*self.history, (float(t), float(Q))]
        if len(points) >= self.points:
            self.startup = False
        self.history = points[-(self.points - 1) :]

    # --- the mesh operations ---------------------------------------------------------------
    def mesh_changed(
        self, operation: str, area_before: float, area_after: float, Q: float, topology: bool
    ) -> float:
        """Account for a new mesh at the current time: its area change (returned) goes to
        ``numerical`` under ``operation``; the flux of the new mesh replaces the last point
        of the quadrature (``topology``: the quadrature restarts, the edge is a new one)."""
        change = float(area_after - area_before)
        self.numerical += change
        self.by_operation[operation] = self.by_operation.get(operation, 0.0) + change
        t = self.history[-1][0]
        if topology:
            self.history, self.startup, self.flux_start = [(t, float(Q))], True, self.flux
        else:
            self.history = [*self.history[:-1], (t, float(Q))]
        return change

    # --- what the run reports --------------------------------------------------------------
    def row(self, area: float, flux: float | None = None) -> dict[str, float]:
        """The diagnostics :data:`AREA_DIAGNOSTICS` at a state of area ``area`` (and flux
        integral ``flux``: default, that of the last accepted state)."""
        flux = self.flux if flux is None else flux
        return {
            "area_flux": flux,
            "area_numerical": self.numerical,
            "area_residual": area - self.area0 - flux - self.numerical,
        }

    def largest_operation(self) -> tuple[str, float] | None:
        """The operation whose net area change is largest in size, with that change."""
        if not self.by_operation:
            return None
        name = max(self.by_operation, key=lambda k: abs(self.by_operation[k]))
        return name, self.by_operation[name]

    def warn_if_large(self, area: float, fraction: float, t: float) -> None:
        """Warn (once a run) when ``|numerical| > fraction * area``, naming the operation
        that changed the area most."""
        if self.warned or not abs(self.numerical) > fraction * abs(area):
            return
        self.warned = True
        name, change = self.largest_operation() or ("none", 0.0)
        warnings.warn(
            f"at t = {t:.6g} remeshing and changes of topology have changed the tissue's area "
            f"by {self.numerical:+.3g} ({abs(self.numerical) / abs(area):.2g} of the area, "
            f"above area_warning = {fraction:g}); most of it by {name!r} ({change:+.3g})",
            RuntimeWarning,
            stacklevel=4,
        )

    # --- checkpoints -----------------------------------------------------------------------
    def to_json(self) -> str:
        return json.dumps(
            {
                "area0": self.area0,
                "flux": self.flux,
                "numerical": self.numerical,
                "by_operation": self.by_operation,
                "history": self.history,
                "warned": self.warned,
                "conserved": self.conserved,
                "startup": self.startup,
                "flux_start": self.flux_start,
                "points": self.points,
            }
        )

    @classmethod
    def from_json(cls, text: str) -> AreaBudget:
        """Inverse of :meth:`to_json` (``ValueError`` if it is not a budget)."""
        try:
            d: dict[str, Any] = json.loads(text)
            budget = cls(
                area0=float(d["area0"]),
                flux=float(d["flux"]),
                numerical=float(d["numerical"]),
                by_operation={str(k): float(v) for k, v in dict(d["by_operation"]).items()},
                history=[(float(t), float(q)) for t, q in d["history"]],
                warned=bool(d["warned"]),
                conserved={str(k): float(v) for k, v in dict(d["conserved"]).items()},
                startup=bool(d["startup"]),
                flux_start=float(d["flux_start"]),
                points=int(d["points"]),
            )
        except (TypeError, ValueError, KeyError) as exc:
            raise ValueError(f"area budget is malformed: {exc}") from None
        if not budget.history:
            raise ValueError("area budget is malformed: no quadrature state")
        return budget
