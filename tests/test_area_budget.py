"""The area budget: every change of the tissue's area accounted for.

``area = area(0) + area_flux + area_numerical + area_residual``, where ``area_flux`` is the
time integral of the edge flux of u.n (the only physical change), ``area_numerical`` the
changes made by mesh operations, and the residual the time-integration error.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import monolayer as ml
from monolayer.freeboundary import Simulation
from monolayer.freeboundary.area_budget import AreaBudget, interpolatory_integral
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.geometry import Disc
from monolayer.freeboundary.topology import StripBoundary

FRICTION = ml.Parameters(Lambda=1.0, beta=0.1, alpha=0.0)


# --- the quadrature ---------------------------------------------------------------------------
def test_interpolatory_integral_is_exact_for_cubics_on_uneven_points() -> None:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2.0, 4))
    c = rng.normal(size=4)
    poly = np.polynomial.Polynomial(c)
    a, b = t[2], t[3]
    exact = poly.integ()(b) - poly.integ()(a)
    assert interpolatory_integral(t, poly(t), a, b) == pytest.approx(exact, rel=1e-12, abs=1e-14)
    # fewer points: exact for the lower degrees (trapezoid for a line)
    line = np.polynomial.Polynomial(c[:2])
    exact = line.integ()(b) - line.integ()(a)
    assert interpolatory_integral(t[2:], line(t[2:]), a, b) == pytest.approx(exact, rel=1e-13)


@pytest.mark.parametrize("points", [4, 5])
def test_flux_quadrature_converges_at_its_order_on_variable_steps(points: int) -> None:
    """The budget's running integral of Q(t) = exp(t) sin(3t) over uneven steps (a pattern
    of step ratios repeated 2^level times, so neighbouring steps stay uneven as the steps
    shrink): observed order 4 with four points (local factors 13, 14.7, 15.4 from level 4
    to 7), 5 with five (a run with rk45)."""
    pattern = np.array([1.0, 1.6, 0.7, 1.3, 0.9, 1.5, 0.6, 1.2])

    def Q(t: np.ndarray) -> np.ndarray:
        return np.exp(t) * np.sin(3 * t)

    T = 2.0
    exact = (np.exp(T) * (np.sin(3 * T) - 3 * np.cos(3 * T)) + 3.0) / 10.0
    errors, steps = [], []
    for level in range(5, 8):
        dts = np.tile(pattern, 2**level)
        times = np.concatenate([[0.0], np.cumsum(dts)]) * T / dts.sum()
        budget = AreaBudget.started(0.0, 1.0, float(Q(times[0])), points)
        for t in times[1:]:
            budget.advance(float(t), float(Q(t)))
        errors.append(abs(budget.flux - exact))
        steps.append(T / len(dts))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert points - 0.2 < slope < points + 0.2, (errors, slope)


def test_flux_between_steps_joins_the_step_integral() -> None:
    budget = AreaBudget.started(0.0, 2.0, 1.0)
    for t in (0.1, 0.25, 0.45):
        budget.advance(t, 1.0 + t**2)
    inside = budget.flux_at(0.7, 1.49, 0.7)
    budget.advance(0.7, 1.49)
    assert inside == pytest.approx(budget.flux, rel=1e-15)
    # the integral of 1 + t^2 from 0 to 0.7: exact (from the third point on the start is
    # integrated again with the polynomial through all the points)
    assert budget.flux == pytest.approx(0.7 + 0.7**3 / 3.0, rel=1e-13)


def test_budget_round_trips_through_a_checkpoint_and_copies_are_independent() -> None:
    budget = AreaBudget.started(0.0, 2.0, 1.0)
    budget.advance(0.1, 1.1)
    budget.mesh_changed("remesh", 2.0, 2.0 + 1e-9, 1.2, topology=False)
    budget.conserved["remesh"] = 3e-7
    again = AreaBudget.from_json(budget.to_json())
    assert again == budget
    copy = budget.copy()
    budget.advance(0.2, 1.3)
    assert copy.history != budget.history and copy.flux != budget.flux
    with pytest.raises(ValueError, match="malformed"):
        AreaBudget.from_json('{"area0": 1.0}')
    with pytest.raises(ValueError, match="not before"):
        budget.advance(0.2, 1.0)


# --- runs ---------------------------------------------------------------------------------------
def test_flat_front_budget_closes_and_its_flux_is_the_base_flow() -> None:
    """A flat front spreading with friction (three remeshes by t = 20): the remeshes change
    no area (below 1e-9 of it), the residual is at the step tolerance, and the flux integral
    moves the front as the base flow's L0(t) (monolayer.front_position) to the same level."""
    rtol = 1e-5
    sim = Simulation(FRICTION, k=1.0, amplitude=0.0, rtol=rtol)
    res = sim.run(20.0, output_times=np.linspace(0.0, 20.0, 9))
    assert res.success and res.stats["remeshes"] >= 2
    steps = res.steps
    area = steps.area.values
    assert np.max(np.abs(steps.area_numerical.values) / area) < 1e-9
    assert res.stats["area_numerical_max"] < 1e-9
    residual = np.abs(steps.area_residual.values) / area
    assert residual.max() < 5 * rtol and res.stats["area_residual_max"] == pytest.approx(
        max(residual.max(), np.max(np.abs(res.timeseries.area_residual / res.timeseries.area)))
    )
    # the budget's identity holds at the interpolated outputs too
    ts = res.timeseries
    closed = ts.area_flux + ts.area_numerical + ts.area_residual + area[0]
    np.testing.assert_allclose(closed, ts.area, rtol=1e-13)
    L0 = ml.front_position(ts.t.values, 1.0, 0.1, 0.0).L0
    front = (area[0] + ts.area_flux.values) / sim.width
    np.testing.assert_allclose(front, L0, rtol=5 * rtol)


def test_small_amplitude_mode_budget_through_remeshes() -> None:
    sim = Simulation(FRICTION, k=1.0, amplitude=1e-3)
    res = sim.run(8.0)
    assert res.success and res.stats["remeshes"] >= 1
    area = res.steps.area.values
    assert np.max(np.abs(res.steps.area_numerical.values) / area) < 1e-9
    assert np.max(np.abs(res.steps.area_residual.values) / area) < 5 * sim.rtol
    assert res.stats["area_conserved"]["remesh"] != 0.0  # (a remesh had something to conserve)


def test_without_area_conservation_a_remesh_changes_the_area_and_warns_once() -> None:
    """With ``conserve_area=False`` the remeshes' area changes are booked under "remesh"
    and the residual does not see them; an area_warning below them warns once."""
    sim = Simulation(FRICTION, k=1.0, amplitude=0.0, conserve_area=False, area_warning=1e-12)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = sim.run(20.0)
    budget_warnings = [w for w in caught if "area_warning" in str(w.message)]
    assert len(budget_warnings) == 1 and "'remesh'" in str(budget_warnings[0].message)
    numerical = res.steps.area_numerical.values
    assert np.max(np.abs(numerical)) > 1e-8  # (measured: 7e-7 over three remeshes)
    assert res.stats["area_by_operation"]["remesh"] == pytest.approx(numerical[-1], rel=1e-12)
    assert np.max(np.abs(res.steps.area_residual.values) / res.steps.area.values) < 5e-5


def test_a_synthetic_change_of_the_domain_is_booked_exactly() -> None:
    """A callback replaces the flat front by the same front raised by delta (a "change of
    topology" of a known area change delta * W): area_numerical and the event carry it."""
    delta = 0.01
    sim = Simulation(FRICTION, k=1.0, amplitude=0.0, area_warning=0.5)
    done: list[float] = []

    def raise_front(s: Simulation) -> None:
        if done or s.n_steps < 3:
            return
        pts = s.edge.points.copy()
        pts[:, 1] += delta
        edge = EdgeCurve.between_mirrors(pts, s.width)
        event = {"t": s.t, "kind": "raised by delta", "x": 0.0, "y": float(pts[0, 1])}
        assert s.change_topology(StripBoundary(edge), event) is None
        done.append(s.t)

    sim.add_callback("raise", raise_front)
    res = sim.run(4.0)
    assert res.success and done
    (event,) = sim.state.events
    # (the new edge is a spline through the raised points: its area differs from the raised
    # P2 edge's by the resampling error, about 1e-7 here, see the remesh test above)
    assert event["area_change"] == pytest.approx(delta * sim.width, rel=1e-5)
    assert event["area_after"] - event["area_before"] == event["area_change"]
    assert event["events_in_step"] == 1
    assert res.stats["area_by_operation"] == {"raised by delta": event["area_change"]}
    steps = res.steps
    after = steps.t.values > done[0]
    np.testing.assert_allclose(steps.area_numerical.values[after], event["area_change"])
    assert np.max(np.abs(steps.area_residual.values) / steps.area.values) < 5 * sim.rtol


def test_disc_budget_closes() -> None:
    sim = Simulation(FRICTION, geometry=Disc(R0=1.0, m=4), amplitude=1e-3, rtol=1e-7)
    res = sim.run(3.0)
    assert res.success
    steps = res.steps
    area = steps.area.values
    assert area[-1] > 2 * area[0]  # (the disc spreads: the flux is most of the area)
    assert np.max(np.abs(steps.area_residual.values) / area) < 50 * sim.rtol
    np.testing.assert_allclose(
        area[0] + steps.area_flux + steps.area_numerical + steps.area_residual, area, rtol=1e-13
    )


def test_bad_area_options_are_refused_before_work() -> None:
    with pytest.raises(ValueError, match="area_warning"):
        Simulation(FRICTION, k=1.0, area_warning=0.0)
    with pytest.raises(TypeError, match="conserve_area"):
        Simulation(FRICTION, k=1.0, conserve_area="yes")  # type: ignore[arg-type]


def test_level_set_run_budget_closes_at_the_order_of_its_stepper() -> None:
    """A level-set run (cosine edge, Lambda = beta = 1, alpha = -0.5): the trapezoidal flux
    integral (Heun's order) leaves a residual that falls like dt^2 (measured 1.35e-4,
    3.4e-5, 8.8e-6 of the area at dt = 0.4, 0.2, 0.1), and the redistancings' area
    changes are booked under "redistancing" (about 2e-8 of the area)."""
    pytest.importorskip("xfem")
    from monolayer.levelset import cosine_front, strip
    from monolayer.levelset.evolution import LevelSetEvolution

    P = ml.Parameters(1.0, 1.0, -0.5)
    residuals = []
    for dt in (0.4, 0.2):
        run = LevelSetEvolution(P, strip(2.0, 1.8, 0.1), cosine_front(1.0, 0.01, 2.0))
        res = run.run(2.0, dt)
        assert res.success
        np.testing.assert_allclose(
            res.area[0] + res.area_flux + res.area_numerical + res.area_residual,
            res.area,
            rtol=1e-13,
        )
        assert run.budget is not None and "redistancing" in run.budget.by_operation
        assert 0 < np.max(np.abs(res.area_numerical / res.area)) < 1e-6
        residuals.append(np.max(np.abs(res.area_residual / res.area)))
    assert 3.3 < residuals[0] / residuals[1] < 4.7, residuals
