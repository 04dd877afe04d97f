"""Semi-implicit surface tension: observed orders under step halving on the finite-element
problem (``si-euler`` first order, ``si-extrap2`` second order), against an ``rk45`` reference."""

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


@pytest.mark.parametrize(("stepper", "order"), [("si-euler", 1), ("si-extrap2", 2)])
def test_semi_implicit_steppers_converge_at_their_order(reference, stepper, order):
    ns = np.array([4, 8, 16])
    errors = np.array([abs(_L1_cos(stepper, n) - reference) for n in ns])
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    # measured: si-euler 0.99, si-extrap2 1.97 (n = 4..32)
    assert abs(slope - order) < 0.15, (stepper, slope, errors)
