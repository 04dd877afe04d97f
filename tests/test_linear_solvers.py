"""The linear solvers of the field problems: every registry entry gives the same run, and the
kept-factorisation path (``"reuse"``) is reproducible and exact to its CG tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.equations import LINEAR_SOLVERS, pcg

P = Parameters(1.0, 0.1, -0.3, 0.01)


def _run(solver: str, **kw):
    sim = Simulation(
        P, k=1.0, amplitude=0.05, mesh=MeshSpec(0.12, 0.25), linear_solver=solver, **kw
    )
    return sim.run(1.0, output_times=[0.0, 0.5, 1.0])


@pytest.fixture(scope="module")
def direct():
    return _run("direct")


@pytest.mark.parametrize("solver", LINEAR_SOLVERS)
def test_every_linear_solver_gives_the_same_run(solver, direct):
    res = _run(solver)
    assert res.status == 0 and res.stats["steps"] == direct.stats["steps"]
    a, b = res.timeseries, direct.timeseries
    np.testing.assert_allclose(a.L1.values, b.L1.values, rtol=1e-7)
    np.testing.assert_allclose(a.L_mean.values, b.L_mean.values, rtol=1e-9)


def test_reuse_is_bit_reproducible_and_resumes_exactly():
    """The kept factorisation depends only on the state a step starts from."""
    a, b = _run("reuse"), _run("reuse")
    np.testing.assert_array_equal(a.steps.L1.values, b.steps.L1.values)
    # stop after 3 steps, resume from that state: the same as the uninterrupted run
    sim = Simulation(
        P, k=1.0, amplitude=0.05, mesh=MeshSpec(0.12, 0.25), linear_solver="reuse", max_steps=3
    )
    first = sim.run(1.0, output_times=[0.0, 0.5, 1.0])
    assert first.status == 1
    state = sim.checkpoint_state()
    sim.max_steps = None
    rest = sim.run(1.0, output_times=[0.0, 0.5, 1.0], resume=state)
    np.testing.assert_array_equal(rest.steps.L1.values, a.steps.L1.values)


def test_pcg_solves_to_its_tolerance():
    import ngsolve as ngs

    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.mesh import build_mesh

    mesh = build_mesh(EdgeCurve.cosine(1.0, 0.05), MeshSpec(0.15, 0.3))
    V = ngs.H1(mesh, order=2, dirichlet="bottom")
    u, v = V.TnT()
    a = ngs.BilinearForm(ngs.grad(u) * ngs.grad(v) * ngs.dx + u * v * ngs.dx).Assemble()
    f = ngs.LinearForm(ngs.x * v * ngs.dx).Assemble()
    exact = ngs.GridFunction(V)
    exact.vec.data = a.mat.Inverse(V.FreeDofs(), "sparsecholesky") * f.vec
    # a preconditioner from a different (more massive) matrix: CG must still converge
    b = ngs.BilinearForm(ngs.grad(u) * ngs.grad(v) * ngs.dx + 1.3 * u * v * ngs.dx).Assemble()
    pre = b.mat.Inverse(V.FreeDofs(), "sparsecholesky")
    x = f.vec.CreateVector()
    x[:] = 0.0
    iterations = pcg(a.mat, pre, f.vec, x, tol=1e-12, maxiter=50)
    assert iterations is not None and 1 <= iterations < 50
    err = np.max(np.abs(x.FV().NumPy() - exact.vec.FV().NumPy()))
    assert err < 1e-10 * np.max(np.abs(exact.vec.FV().NumPy()))
    assert pcg(a.mat, pre, f.vec, x, tol=1e-12, maxiter=50) == 0  # already converged
