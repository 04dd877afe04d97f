"""Semi-implicit surface tension: observed orders under step halving on the finite-element
problem (``si-euler`` first order, ``si-extrap2`` and the IMEX BDF ``sbdf2`` second order,
``sbdf3`` third, ``abm4`` with the tension implicit in its corrector fourth), against an
``rk45`` reference."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation

P = Parameters(1.0, 0.1, 0.0, Ca=0.5)
T = 0.4


def _L1_cos(stepper: str, n: int) -> float:
    """L1_cos at T after n fixed steps (tolerances so loose that every step is accepted)."""
    sim = Simulation(
        P,
        k=1.0,
        amplitude=0.02,
        modes={4: 0.005},
        mesh=MeshSpec(0.1, 0.2),
        stepper=stepper,
        linear_solver="direct",  # (CG's 1e-9 tolerance would be the error floor at 1e-11)
        rtol=1e3,
        atol=1e3,
        dt_initial=T / n,
        dt_max=T / n,
    )
    res = sim.run(T, output_times=[0.0, T])
    assert res.status == 0 and res.stats["steps"] == n
    return float(res.timeseries.L1_cos.values[-1])


@pytest.fixture(scope="module")
def reference() -> float:
    return _L1_cos("rk45", 128)


@pytest.mark.parametrize(
    ("stepper", "order"),
    [("si-euler", 1), ("si-extrap2", 2), ("sbdf2", 2), ("sbdf3", 3), ("abm4", 4)],
)
def test_semi_implicit_steppers_converge_at_their_order(reference, stepper, order):
    # (the multistep methods after their Runge-Kutta start: from 8 steps; abm4's errors
    # are 4e-12 at 8 steps, its local slopes 3.35, 3.75, 3.95 from 8 to 64)
    ns = {"sbdf2": [8, 16, 32], "sbdf3": [8, 16, 32], "abm4": [16, 32, 64]}.get(stepper, [4, 8, 16])
    ns = np.array(ns)
    errors = np.array([abs(_L1_cos(stepper, n) - reference) for n in ns])
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    # measured: si-euler 0.99, si-extrap2 1.97 (n = 4..32); sbdf2 1.88, sbdf3 2.78 (n = 8..32:
    # local slopes 2.70, 2.87, errors down to 3e-11 of L1_cos = 0.02); abm4 3.85 (n = 16..64)
    assert abs(slope - order) < (0.25 if order >= 3 else 0.15), (stepper, slope, errors)


def test_abm4_corrector_takes_the_tension_implicitly():
    """At Ca = 2 (h_edge = 0.1) the explicit tension holds abm4 to its capillary step; taken
    implicitly in the corrector it needs fewer evaluations for the same amplitude
    (measured: 29 against 52, L1_cos 2e-7 apart relative to each other and to rk45)."""
    out = {}
    for implicit in (True, False):
        sim = Simulation(
            Parameters(1.0, 0.0, 0.0, Ca=2.0),
            k=1.0,
            amplitude=0.01,
            modes={6: 0.002},
            mesh=MeshSpec(0.1, 0.2),
            rtol=1e-4,
            atol=1e-7,
        )
        assert sim.stepper.name == "abm4" and sim.stepper.implicit  # the default at Ca > 0
        sim.stepper.implicit = implicit
        res = sim.run(0.5, output_times=[0.0, 0.5])
        assert res.status == 0
        out[implicit] = (res.stats["evaluations"], float(res.timeseries.L1_cos.values[-1]))
    assert out[True][0] < 0.7 * out[False][0], out
    assert out[True][1] == pytest.approx(out[False][1], rel=2e-5)


@pytest.mark.parametrize("k", [1.0, 2.0])
def test_small_amplitude_run_with_surface_tension_follows_linear_theory(k):
    """Table 1's largest Ca: L1(t)/L1(0) against perturbation_amplitude (measured: 2e-5 at
    k = 1, 6e-5 at k = 2 over t <= 4)."""
    from monolayer import perturbation_amplitude

    params = Parameters(1.0, 0.1, 0.0, Ca=0.05)
    t = np.linspace(0.0, 4.0, 5)
    sim = Simulation(params, k=k, amplitude=1e-3, mesh=MeshSpec(0.05, 0.1), rtol=1e-6, atol=1e-10)
    res = sim.run(4.0, output_times=t)
    ratio = res.timeseries.L1_cos.values / res.timeseries.L1_cos.values[0]
    linear = perturbation_amplitude([k], t, 1.0, 0.1, 0.0, 0.05).amplitude[:, 0]
    np.testing.assert_allclose(ratio, linear, rtol=5e-4)
