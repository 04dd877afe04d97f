"""Finite-element free-boundary solver against the base flow and the linear theory.

Coarse meshes and short times; the longer cross-method runs are marked slow and the full
validation lives in ``validation/freeboundary_*.py``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import monolayer
from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.diagnostics import cosine_amplitude
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve

pytestmark = pytest.mark.filterwarnings("ignore::monolayer.ParameterRangeWarning")


def linear_amplitude(k, t, p: Parameters):
    """L1(t)/L1(0) of the linear theory (paper eqn L1_sol)."""
    try:
        from monolayer.linear.amplitude import perturbation_amplitude
    except ImportError:  # pragma: no cover - before the linear package landed
        perturbation_amplitude = None
    if perturbation_amplitude is not None:
        res = perturbation_amplitude(k, t, p.Lambda, p.beta, p.alpha, Ca=p.Ca)
        return np.asarray(res.amplitude).reshape(len(t), -1)[:, 0]
    from scipy.integrate import solve_ivp

    def rhs(_, z):
        L0, A = z
        u0 = float(monolayer.edge_speed(L0, p.Lambda, p.beta, p.alpha))
        w = float(monolayer.growth_rate(k, L0, p.Lambda, p.beta, p.alpha, Ca=p.Ca))
        return [u0, w * A]

    sol = solve_ivp(rhs, (0, t[-1]), [1.0, 1.0], t_eval=t, rtol=1e-10, atol=1e-12)
    return sol.y[1]


def frozen_growth_rate(p: Parameters, k: float, spec: MeshSpec, eps: float = 1e-3) -> float:
    """cos(kx) part of u.n on y < 1 + eps cos kx, over eps (centred in eps: O(eps^2))."""
    c = []
    for s in (1.0, -1.0):
        d = Discretisation(EdgeCurve.cosine(k, -s * eps, n=401), p, spec)
        d.set_state(np.zeros(d.size))
        d.solve()
        pts = d.edge_points()
        c.append(-cosine_amplitude(np.column_stack([pts[:, 0], d.normal_speed()]), k))
    return (c[0] - c[1]) / (2 * eps)


# --- one solve ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "p", [Parameters(0, 0, 0), Parameters(1, 0.1, 0), Parameters(1, 1, -0.9)], ids=str
)
def test_flat_front_edge_speed(p):
    d = Discretisation(EdgeCurve.cosine(1.0, 0.0), p, MeshSpec(0.05, 0.1))
    d.set_state(np.zeros(d.size))
    d.solve()
    exact = float(monolayer.edge_speed(1.0, p.Lambda, p.beta, p.alpha))
    un = d.normal_speed()
    # absolute part: near the critical contractility the speed itself is small (~0.009 for
    # alpha = -0.9), the discretisation error is not
    np.testing.assert_allclose(un, exact, rtol=2e-4, atol=1e-5)


def test_P3_reproduces_cubic_flat_front_exactly():
    # Lambda = beta = alpha = 0: u0 = (y/4)(1 - y^2/3) is cubic, p0 = y linear
    d = Discretisation(EdgeCurve.cosine(1.0, 0.0), Parameters(0, 0, 0), MeshSpec(0.2, 0.3, order=3))
    d.set_state(np.zeros(d.size))
    d.solve()
    np.testing.assert_allclose(d.normal_speed(), 1 / 6, rtol=1e-9)


@pytest.mark.parametrize("order, rate", [(2, 3), (3, 4)])
def test_edge_speed_converges_at_order_plus_one(order, rate):
    p = Parameters(1, 0.1, -0.5)
    exact = float(monolayer.edge_speed(1.0, p.Lambda, p.beta, p.alpha))
    hs = np.array([0.4, 0.2, 0.1])
    errs = []
    for h in hs:
        d = Discretisation(EdgeCurve.cosine(1.0, 0.0), p, MeshSpec(h, h, order=order))
        d.set_state(np.zeros(d.size))
        d.solve()
        errs.append(np.abs(d.normal_speed() - exact).max())
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert slope > rate - 0.5, (slope, errs)


def test_zero_displacement_leaves_mesh_unchanged():
    d = Discretisation(EdgeCurve.cosine(1.0, 0.05), Parameters(1, 0.1, 0), MeshSpec(0.1, 0.2))
    before = d.edge_points().copy()
    v0 = d.motion.vertex_positions().copy()
    d.set_state(np.zeros(d.size))
    np.testing.assert_array_equal(d.edge_points(), before)
    np.testing.assert_array_equal(d.motion.vertex_positions(), v0)
    assert d.min_quality() > 0.5


@pytest.mark.parametrize(
    "p",
    [
        Parameters(0, 0, 0),
        Parameters(1, 0.1, 0),  # friction
        Parameters(1, 1, -0.9),  # contractility
        Parameters(1, 0, 0, Ca=0.05),  # edge tension
    ],
    ids=str,
)
@pytest.mark.parametrize("k", [0.5, 2.0])
def test_frozen_domain_growth_rate(p, k):
    w = frozen_growth_rate(p, k, MeshSpec(0.1, 0.2))
    expected = float(monolayer.growth_rate(k, 1.0, p.Lambda, p.beta, p.alpha, Ca=p.Ca))
    assert w == pytest.approx(expected, rel=1e-3, abs=1e-5)


def test_surface_tension_lowers_growth_rate_by_the_linear_amount():
    k = 2.0
    p0, p1 = Parameters(1, 0, 0), Parameters(1, 0, 0, Ca=0.05)
    spec = MeshSpec(0.1, 0.2)
    dw_fem = frozen_growth_rate(p1, k, spec) - frozen_growth_rate(p0, k, spec)
    dw_lin = float(monolayer.growth_rate(k, 1.0, 1, 0, 0, Ca=0.05)) - float(
        monolayer.growth_rate(k, 1.0, 1, 0, 0)
    )
    assert dw_lin < 0
    assert dw_fem == pytest.approx(dw_lin, rel=2e-3)


# --- time-dependent runs -------------------------------------------------------------------


def test_flat_front_follows_base_flow_lambda0():
    p = Parameters(0, 0, 0)
    t = np.linspace(0, 4, 5)
    sim = Simulation(p, k=1.0, amplitude=0.0, mesh=MeshSpec(0.05, 0.1), rtol=1e-6, atol=1e-9)
    res = sim.run(4.0, output_times=t)
    assert res.status == 0
    np.testing.assert_array_equal(res.timeseries.t.values, t)
    ref = np.asarray(monolayer.front_position(t, 0, 0, 0).L0)
    np.testing.assert_allclose(ref, 1 / (1 - t / 6), rtol=1e-9)  # the closed form
    np.testing.assert_allclose(res.timeseries.L_mean.values, ref, rtol=1e-4)
    # the edge stays flat
    assert np.abs(res.timeseries.L1.values).max() < 1e-5 * ref.max()


@pytest.mark.slow
def test_flat_front_follows_base_flow_friction():
    p = Parameters(1, 0.1, 0)
    t = np.linspace(0, 10, 6)
    sim = Simulation(p, k=1.0, amplitude=0.0, mesh=MeshSpec(0.05, 0.15), rtol=1e-6, atol=1e-9)
    res = sim.run(10.0, output_times=t)
    assert res.status == 0
    ref = np.asarray(monolayer.front_position(t, 1, 0.1, 0).L0)
    assert ref[-1] > 3  # the domain grew several-fold: remeshing was exercised
    assert res.stats["remeshes"] >= 1
    np.testing.assert_allclose(res.timeseries.L_mean.values, ref, rtol=1e-4)


def test_small_perturbation_grows_at_linear_rate_lambda0():
    p = Parameters(0, 0, 0)
    k, L10 = 1.5, 1e-3
    t = np.linspace(0, 4, 5)
    sim = Simulation(p, k=k, amplitude=L10, mesh=MeshSpec(0.05, 0.1), rtol=1e-6, atol=1e-10)
    res = sim.run(4.0, output_times=t)
    ts = res.timeseries
    amp = linear_amplitude(k, t, p)
    assert amp[-1] > 5  # grew: a real test of the rate, not of the initial condition
    ok = np.abs(ts.L1.values) < 1e-2
    np.testing.assert_allclose(ts.L1_cos.values[ok] / L10, amp[ok], rtol=1e-2)
    np.testing.assert_allclose(ts.L1.values[ok] / L10, amp[ok], rtol=1e-2)


@pytest.mark.slow
@pytest.mark.parametrize(
    "p, k, t_end",
    [
        (Parameters(0, 0, 0), 0.5, 4.0),
        (Parameters(1, 0, 0), 1.0, 6.0),
        (Parameters(1, 0.1, 0), 0.5, 6.0),
        (Parameters(1, 1, -0.9), 0.5, 6.0),
        (Parameters(1, 0, 0, Ca=0.05), 1.0, 4.0),
    ],
    ids=str,
)
def test_small_perturbation_matches_linear_theory(p, k, t_end):
    L10 = 1e-3
    t = np.linspace(0, t_end, 7)
    sim = Simulation(p, k=k, amplitude=L10, mesh=MeshSpec(0.05, 0.15), rtol=1e-6, atol=1e-10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sim.run(t_end, output_times=t)
    assert res.status == 0, res.message
    ts = res.timeseries
    amp = linear_amplitude(k, t, p)
    ok = np.abs(ts.L1.values) < 1e-2
    np.testing.assert_allclose(ts.L1_cos.values[ok] / L10, amp[ok], rtol=1e-2)


def test_time_convergence_fixed_steps():
    """L1 at fixed time converges at the order of each integrator (fixed steps)."""
    p = Parameters(1, 0.1, 0)
    spec = MeshSpec(0.2, 0.4)

    def L1_at(n, name):
        sim = Simulation(
            p,
            k=1.0,
            amplitude=0.05,
            mesh=spec,
            stepper=name,
            rtol=1e3,
            atol=1e3,
            dt_initial=2.0 / n,
            dt_max=2.0 / n,
        )
        return float(sim.run(2.0, output_times=[0.0, 2.0]).timeseries.L1_cos.values[-1])

    for name, order in (("heun21", 2), ("rk23", 3)):
        ref = L1_at(32, "rk45")
        ns = np.array([4, 8, 16])
        errs = np.array([abs(L1_at(n, name) - ref) for n in ns])
        slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
        assert abs(slope - order) < 0.35, (name, slope, errs)


def test_semi_implicit_surface_tension_is_not_step_limited():
    """Strong edge tension: explicit rk45 is held to the capillary step (its work grows with
    Ca), si-euler is not (its work stays put), and both give the same damped amplitude
    (si-euler to its first-order accuracy)."""
    spec = MeshSpec(0.1, 0.2)
    out = {}
    for Ca in (2.0, 8.0):
        # first order: si-euler needs a tighter tolerance for the same accuracy
        for name, rtol in (("rk45", 1e-4), ("si-euler", 1e-5)):
            sim = Simulation(
                Parameters(1, 0, 0, Ca=Ca),
                k=1.0,
                amplitude=0.01,
                modes={6: 0.002},
                mesh=spec,
                stepper=name,
                rtol=rtol,
                atol=rtol * 1e-3,
            )
            res = sim.run(0.5, output_times=[0.0, 0.5])
            assert res.status == 0
            out[name, Ca] = (res.stats["evaluations"], float(res.timeseries.L1_cos.values[-1]))
        assert out["si-euler", Ca][1] == pytest.approx(out["rk45", Ca][1], rel=0.05)
    rk_growth = out["rk45", 8.0][0] / out["rk45", 2.0][0]
    si_growth = out["si-euler", 8.0][0] / out["si-euler", 2.0][0]
    assert rk_growth > 2.5, out  # stability-limited: steps ~ 1/Ca (measured 3.6)
    assert si_growth < 1.6, out  # accuracy-limited (measured 1.4)


@pytest.mark.parametrize("solver", ["auto", "sparsecholesky", "umfpack"])
def test_every_linear_solver_gives_the_same_fields(solver):
    from monolayer.freeboundary.equations import LINEAR_SOLVERS, FieldSolver

    assert solver in LINEAR_SOLVERS
    p = Parameters(1, 0.1, -0.5)
    d = Discretisation(EdgeCurve.cosine(1.0, 0.05), p, MeshSpec(0.1, 0.2))
    d.set_state(np.zeros(d.size))
    d.solve()
    ref = d.normal_speed().copy()
    fs = FieldSolver(d.mesh, p, 2, inverse=solver)
    fs.solve()
    un = d.motion.edge_values(fs.u * fs.normal)
    np.testing.assert_allclose(un, ref, rtol=1e-10, atol=1e-12)


@pytest.mark.slow
def test_L1_converges_under_mesh_refinement_P2():
    """L1 at a fixed time: the P2 error against the finest mesh falls at least like h^3."""
    p = Parameters(1, 0.1, 0)

    def L1_at(h):
        sim = Simulation(p, k=1.0, amplitude=0.05, mesh=MeshSpec(h, 2 * h), rtol=1e-8, atol=1e-11)
        return float(sim.run(1.0, output_times=[0.0, 1.0]).timeseries.L1_cos.values[-1])

    hs = np.array([0.2, 0.1, 0.05])
    vals = [L1_at(h) for h in hs]
    ref = L1_at(0.025)
    errs = np.abs(np.array(vals) - ref)
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert slope > 3.0, (slope, errs)


def _resident_mb() -> float:
    import os

    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


@pytest.mark.skipif(not hasattr(__import__("os"), "sysconf"), reason="needs /proc")
def test_a_discarded_displaced_discretisation_returns_its_memory():
    """``mesh.SetDeformation`` ties mesh and deformation in a native cycle; a remeshing run
    that did not break it kept every old mesh (5.4 MB each at 2k nodes: +80 MB here)."""
    import gc

    edge = EdgeCurve.cosine(0.25, 0.02)
    spec = MeshSpec(0.05, 0.1)

    def build_and_drop() -> None:
        d = Discretisation(edge, Parameters(1, 0.1, 0), spec)
        d.rhs(np.full(d.size, 1e-3))  # displaced and solved, as in a run
        del d
        gc.collect()

    for _ in range(5):  # allocator and NGSolve warm-up
        build_and_drop()
    before = _resident_mb()
    for _ in range(15):
        build_and_drop()
    assert _resident_mb() - before < 25.0
