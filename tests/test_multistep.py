"""The multistep integrator in the run loop: its history is part of the run state, so a run
stopped and resumed from a checkpoint file continues bit for bit; and it follows the linear
theory like the Runge-Kutta pairs."""

from __future__ import annotations

import numpy as np

from monolayer import Parameters, perturbation_amplitude
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.io.checkpoint import load_checkpoint, save_checkpoint

P = Parameters(1.0, 0.1, 0.0)
TIMES = [0.0, 1.0, 2.0]


def _sim(**kw) -> Simulation:
    return Simulation(P, k=1.0, amplitude=0.02, mesh=MeshSpec(0.12, 0.25), stepper="abm4", **kw)


def test_abm4_resumes_from_a_checkpoint_file_bit_for_bit(tmp_path):
    full = _sim().run(2.0, output_times=TIMES)
    sim = _sim(max_steps=7)  # past the Runge-Kutta start: the history is in use
    assert sim.run(2.0, output_times=TIMES).status == 1
    state = sim.checkpoint_state()
    assert len(state["stepper_state"]["h"]) == 3
    save_checkpoint(tmp_path / "c.npz", state)
    resumed = _sim()
    rest = resumed.run(2.0, output_times=TIMES, resume=load_checkpoint(tmp_path / "c.npz"))
    assert rest.status == 0 and rest.stats["steps"] == full.stats["steps"]
    np.testing.assert_array_equal(rest.steps.L1.values, full.steps.L1.values)
    np.testing.assert_array_equal(rest.edge.points, full.edge.points)
    for budget in ("area_flux", "area_numerical", "area_residual"):  # (the area budget too)
        np.testing.assert_array_equal(rest.steps[budget].values, full.steps[budget].values)


def test_abm4_small_amplitude_run_follows_linear_theory():
    t = np.array(TIMES)
    sim = Simulation(
        P, k=1.0, amplitude=1e-3, mesh=MeshSpec(0.05, 0.1), stepper="abm4", rtol=1e-7, atol=1e-11
    )
    res = sim.run(2.0, output_times=t)
    ratio = res.timeseries.L1_cos.values / res.timeseries.L1_cos.values[0]
    linear = perturbation_amplitude([1.0], t, 1.0, 0.1, 0.0).amplitude[:, 0]
    np.testing.assert_allclose(ratio, linear, rtol=5e-4)
    assert res.stats["evaluations"] < 3 * res.stats["steps"] + 20  # two a step after the start


def test_imex_bdf_resumes_bit_for_bit_and_follows_linear_theory_with_tension():
    """sbdf3 with the tension implicit (Ca = 0.05): its history is in the checkpoint, and a
    small-amplitude run follows perturbation_amplitude(..., Ca = 0.05)."""
    params = Parameters(1.0, 0.1, 0.0, Ca=0.05)

    def sim(**kw) -> Simulation:
        return Simulation(
            params, k=1.0, amplitude=1e-3, mesh=MeshSpec(0.1, 0.2), stepper="sbdf3", **kw
        )

    full = sim(rtol=1e-6, atol=1e-10).run(2.0, output_times=TIMES)
    first = sim(rtol=1e-6, atol=1e-10, max_steps=6)
    assert first.run(2.0, output_times=TIMES).status == 1
    state = first.checkpoint_state()
    assert len(state["stepper_state"]["h"]) == 2
    rest = sim(rtol=1e-6, atol=1e-10).run(2.0, output_times=TIMES, resume=state)
    np.testing.assert_array_equal(rest.steps.L1.values, full.steps.L1.values)
    ratio = full.timeseries.L1_cos.values / full.timeseries.L1_cos.values[0]
    linear = perturbation_amplitude([1.0], np.array(TIMES), 1.0, 0.1, 0.0, 0.05).amplitude[:, 0]
    np.testing.assert_allclose(ratio, linear, rtol=1e-3)


def test_rate_transfer_carries_edge_rates_to_a_new_mesh_of_the_edge():
    """A remesh keeps a multistep history: the rate of the old nodes, carried to the new
    ones by their position along the edge, is the new mesh's own F(0) to the spatial
    error (measured 3e-4 of max |F| at h_edge = 0.1); the state round trip is exact."""
    from monolayer.freeboundary.discretisation import Discretisation
    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.motion import rate_transfer

    spec = MeshSpec(0.1, 0.2)
    old = Discretisation(EdgeCurve.cosine(1.0, 0.1), P, spec)
    f0 = old.rhs(np.zeros(old.size))
    motion = old.motion
    np.testing.assert_allclose(motion.state_from_samples(motion.sample_values(f0)), f0, atol=1e-14)
    y = 0.3 * f0
    f_old = old.rhs(y)
    new = Discretisation(old.edge_curve(), P, spec)
    f_new = new.rhs(np.zeros(new.size))
    carried = rate_transfer(old.motion, new.motion)(f_old)
    assert np.max(np.abs(carried - f_new)) < 1e-3 * np.max(np.abs(f_new))
