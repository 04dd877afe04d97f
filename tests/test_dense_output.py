"""Output times read off the step's cubic Hermite interpolant (``abm4``'s dense output):
the interpolant's order, its agreement with output times landed on and with the linear
theory, and the speeds from the interpolated edge rate against those of the solved fields."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer import Parameters, perturbation_amplitude
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.stepping import hermite_interpolant

P = Parameters(1.0, 0.1, 0.0)
TIMES = np.linspace(0.0, 3.0, 31)  # every 0.1: finer than the steps abm4 takes here


def test_hermite_interpolant_is_exact_on_cubics():
    def y(t):
        return np.array([t**3 - 2 * t**2 + t + 1, -0.5 * t**3 + t])

    def f(t):
        return np.array([3 * t**2 - 4 * t + 1, -1.5 * t**2 + 1])

    t0, h = 0.3, 0.5
    for s in np.linspace(0.0, 1.0, 7):
        ys, fs = hermite_interpolant(y(t0), f(t0), y(t0 + h), f(t0 + h), h, s)
        np.testing.assert_allclose(ys, y(t0 + s * h), atol=1e-14)
        np.testing.assert_allclose(fs, f(t0 + s * h), atol=1e-13)


def test_hermite_interpolant_error_falls_as_the_fourth_power_of_the_step():
    errors = []
    for h in (0.2, 0.1, 0.05, 0.025):
        ys, _ = hermite_interpolant(np.exp(0.0), np.exp(0.0), np.exp(h), np.exp(h), h, 0.37)
        errors.append(abs(ys - np.exp(0.37 * h)))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - 4.0) < 0.08) and abs(rates[-1] - 4.0) < 0.02, rates


def _sim(**kw) -> Simulation:
    return Simulation(P, k=1.0, amplitude=1e-3, mesh=MeshSpec(0.05, 0.1), stepper="abm4", **kw)


def test_interpolated_outputs_follow_landed_ones_and_the_linear_theory():
    dense = _sim(rtol=1e-6, atol=1e-11).run(3.0, output_times=TIMES)
    landed = _sim(rtol=1e-6, atol=1e-11, interpolate_outputs=False).run(3.0, output_times=TIMES)
    assert dense.status == 0 and landed.status == 0
    np.testing.assert_allclose(dense.timeseries.t.values, TIMES)
    assert sorted(dense.edges) == pytest.approx(list(TIMES))
    # fewer steps than output times: most rows are interpolated
    assert dense.stats["steps"] < len(TIMES) - 1 < landed.stats["steps"] + 1
    assert dense.stats["evaluations"] < landed.stats["evaluations"]
    a = dense.timeseries.L1_cos.values
    b = landed.timeseries.L1_cos.values
    np.testing.assert_allclose(a, b, rtol=5e-5)  # (measured: 1e-5)
    linear = perturbation_amplitude([1.0], TIMES, 1.0, 0.1, 0.0).amplitude[:, 0]
    np.testing.assert_allclose(a / a[0], linear, rtol=1e-4)  # (1.3e-5; landed: 2.3e-5)
    # the mean front and the speeds of the interpolated rows (speeds from the rate)
    np.testing.assert_allclose(
        dense.timeseries.L_mean.values, landed.timeseries.L_mean.values, rtol=1e-5
    )  # (1.9e-6)
    np.testing.assert_allclose(
        dense.timeseries.speed_max.values, landed.timeseries.speed_max.values, rtol=2e-4
    )  # (4.5e-5)


def test_the_normal_speed_of_the_edge_rate_is_that_of_the_fields():
    """The kinematic condition: the state rate's normal component is u.n at every edge
    sample point, so the interpolated rows' speeds are the fields' where they meet."""
    sim = _sim()
    sim.run(0.5, output_times=[0.0, 0.5])
    disc = sim.disc
    np.testing.assert_allclose(
        disc.normal_speed(rate=sim.state.f), disc.normal_speed(), rtol=1e-9, atol=1e-12
    )


def test_interpolated_outputs_need_a_stepper_with_dense_output():
    with pytest.raises(ValueError, match="dense output"):
        Simulation(P, k=1.0, stepper="rk45", interpolate_outputs=True)
    assert Simulation(P, k=1.0, stepper="rk45").interpolate_outputs is False
    assert Simulation(P, k=1.0).interpolate_outputs is True
