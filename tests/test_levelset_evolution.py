"""Time stepping of the level-set engine: redistancing, transport, and runs against the
base flow (``front_position``) and the linear theory (``perturbation_amplitude``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import monolayer as ml
from monolayer.parameters import Parameters

ngs = pytest.importorskip("ngsolve")
from monolayer.levelset import (  # noqa: E402
    CutGeometry,
    cosine_front,
    cosine_front_distance,
    flat_front,
    solve_fields,
    strip,
)
from monolayer.levelset.evolution import LevelSetEvolution  # noqa: E402
from monolayer.levelset.extension import extend_harmonic, extend_velocity  # noqa: E402
from monolayer.levelset.redistance import redistance  # noqa: E402
from monolayer.levelset.transport import NodalP2, evaluate, semi_lagrangian_step  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def _one_thread() -> None:
    ngs.SetNumThreads(1)


def slope(h: np.ndarray, err: np.ndarray) -> float:
    return float(np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0])


def test_nodal_p2_interpolates_quadratics_exactly() -> None:
    bg = strip(2.0, 1.5, 0.2, refinements=1)
    nodal = NodalP2(bg)
    q = ngs.x * ngs.x - 0.3 * ngs.x * ngs.y + 2 * ngs.y * ngs.y - ngs.y + 0.2
    gf = nodal.interpolate(q)
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(0, bg.width, 500), rng.uniform(0, bg.height, 500)])
    exact = pts[:, 0] ** 2 - 0.3 * pts[:, 0] * pts[:, 1] + 2 * pts[:, 1] ** 2 - pts[:, 1] + 0.2
    assert np.abs(evaluate(gf, bg, pts) - exact).max() < 1e-10  # rounding


def test_redistance_converges_to_the_distance_at_order_3() -> None:
    """A level set with the cosine edge as zero level but |grad phi| far from 1, reset to
    the distance: nodal error O(h^3) near the edge, the enclosed area kept to O(h^4)."""
    a, k = 0.1, 2.0
    h, err, moved = [], [], []
    for r in range(3):
        bg = strip(k, 1.5, 0.2, refinements=r)
        nodal = NodalP2(bg)
        L = 1.0 + a * ngs.cos(k * ngs.x)
        phi = nodal.interpolate((ngs.y - L) * (1.0 + 0.8 * ngs.y))
        before = CutGeometry(bg, phi)
        new = redistance(nodal, phi, before)
        d = cosine_front_distance(nodal.nodes[:, 0], nodal.nodes[:, 1], 1.0, a, k)
        band = np.abs(d) < 0.3
        h.append(bg.h)
        err.append(np.abs(nodal.values(new) - d)[band].max())
        moved.append(CutGeometry(bg, new).area() - before.area())
    assert slope(np.array(h), np.array(err)) == pytest.approx(3.0, abs=0.2)
    assert np.all(np.abs(moved) < 3 * np.array(h) ** 4)


def test_transport_in_a_given_flow_is_second_order_in_time() -> None:
    """dL/dt = c L^2 (w = c y^2 e_y): L = 1/(1 - c t); errors fall like dt^2."""
    bg = strip(10.0, 1.6, 0.05)
    nodal = NodalP2(bg)
    c = 0.3
    w = ngs.CF((0.0, c * ngs.y * ngs.y))
    steps, err = [], []
    for n in (5, 10, 20):
        phi = nodal.interpolate(flat_front(1.0))
        for _ in range(n):
            phi = semi_lagrangian_step(nodal, phi, w, w, 1.0 / n)
        steps.append(1.0 / n)
        err.append(CutGeometry(bg, phi).area() / bg.width - 1.0 / (1.0 - c))
    assert slope(np.array(steps), np.array(err)) == pytest.approx(2.0, abs=0.1)


def test_extensions_agree_with_u_on_the_edge() -> None:
    bg = strip(2.0, 1.6, 0.1)
    nodal = NodalP2(bg)
    phi = redistance(
        nodal, p := nodal.interpolate(cosine_front(1.0, 0.05, 2.0)), CutGeometry(bg, p)
    )
    f = solve_fields(Parameters(1.0, 1.0, -0.5), bg, phi)
    n = f.geometry.normal
    un = f.edge_mean(f.normal_velocity)
    for w in (extend_velocity(f, nodal, phi), extend_harmonic(f)):
        d = (w - f.u) * n
        assert math.sqrt(f.edge_mean(d * d)) < 1e-3 * abs(un)


def test_flat_front_follows_the_base_flow_at_second_order_in_dt() -> None:
    P = (1.0, 1.0, -0.5)
    dts, err = [], []
    for dt in (0.4, 0.2, 0.1):
        run = LevelSetEvolution(Parameters(*P), strip(10.0, 1.6, 0.1), flat_front(1.0))
        res = run.run(2.0, dt)
        assert res.status == 0 and res.solves == 2 * round(2.0 / dt) + 1
        exact = ml.front_position(res.t, *P).L0
        dts.append(dt)
        err.append(res.mean_position[-1] - exact[-1])
    assert exact[-1] - 1.0 > 0.1  # the front moved by many meshes sizes' worth of error
    assert slope(np.array(dts), np.array(err)) == pytest.approx(2.0, abs=0.15)


def test_cosine_mode_grows_at_the_linear_rate() -> None:
    """L = 1 + 0.01 cos 2x, Lambda = beta = 1, alpha = -0.5: the amplitude grows by 46 % in
    t = 2 as exp(int omega(k, L0(t)) dt) of the linear theory."""
    k, P = 2.0, (1.0, 1.0, -0.5)
    run = LevelSetEvolution(Parameters(*P), strip(k, 1.8, 0.1), cosine_front(1.0, 0.01, k))
    res = run.run(2.0, 0.2)
    linear = ml.perturbation_amplitude(k, res.t, *P).amplitude[:, 0]
    ratio = res.amplitude / res.amplitude[0]
    assert linear[-1] > 1.4
    assert np.abs(ratio / linear - 1).max() < 5e-4
    assert np.abs(res.mean_position - ml.front_position(res.t, *P).L0).max() < 1e-4


def test_run_stops_when_the_tissue_reaches_the_far_side() -> None:
    run = LevelSetEvolution(Parameters(0.0, 0.0, 0.0), strip(10.0, 1.1, 0.1), flat_front(1.0))
    res = run.run(2.0, 0.2)
    assert res.status == 1 and res.success
    assert "far side" in res.message
    # L0 = 1/(1 - t/6) reaches the side y = 1.1 at t = 0.545, within the step refused
    assert res.t[-1] < 6 * (1 - 1 / 1.1) < res.t[-1] + 0.2


def test_unknown_extension_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown extension"):
        LevelSetEvolution(
            Parameters(0.0, 0.0, 0.0), strip(10.0, 1.5, 0.2), flat_front(1.0), extension="x"
        )


def heun(f, y0: float, t_end: float, n: int) -> float:  # noqa: ANN001
    """Heun's method for dy/dt = f(y), n steps."""
    y, dt = y0, t_end / n
    for _ in range(n):
        ys = y + dt * f(y)
        y = y + 0.5 * dt * (f(y) + f(ys))
    return y


@pytest.mark.parametrize("P", [(0.0, 0.0, 0.0, 0.0), (1.0, 0.5, -0.5, 0.1)])
def test_disc_run_follows_the_radial_kinematics(P: tuple[float, ...]) -> None:
    """A quarter disc from R = 1 to t = 2 in 5 steps: its radius sqrt(4 A / pi) is the one
    Heun's method gives for dR/dt = u(R) of the radial closed form, i.e. the run's error is
    the time-stepping error of its ODE; the spatial part is much smaller."""
    from monolayer import radial
    from monolayer.levelset import disc, quadrant

    run = LevelSetEvolution(Parameters(*P), quadrant(1.6, 0.1), disc(1.0))
    res = run.run(2.0, 0.4)
    R = math.sqrt(4 * res.area[-1] / math.pi)
    exact = float(radial.radius([0.0, 2.0], 1.0, *P).R[-1])
    stepped = heun(lambda r: float(radial.edge_speed(r, *P)), 1.0, 2.0, 5)
    assert abs(exact - 1.0) > 0.02  # the edge moves by many times the error below
    assert abs(R - stepped) < 1e-5  # Heun's own error is 7e-4 (P0) and 1.6e-5 (P1)


def test_adaptive_step_error_is_proportional_to_tol() -> None:
    """Lambda = beta = alpha = 0: L0 = 1/(1 - t/6) doubles its speed by t = 2. The Heun-Euler
    estimate keeps the global error below tol and proportional to it, with steps that shrink
    as the front speeds up."""
    tols, err = (1e-3, 1e-4), []
    for tol in tols:
        run = LevelSetEvolution(Parameters(0.0, 0.0, 0.0), strip(10.0, 2.0, 0.1), flat_front(1.0))
        res = run.run(2.0, 0.05, tol=tol)
        assert res.status == 0
        exact = ml.front_position(res.t, 0.0, 0.0, 0.0).L0
        err.append(np.abs(res.mean_position - exact).max())
        steps = np.diff(res.t)[:-1]  # (the last step is cut to land on t_end)
        assert steps[-1] < steps[1]
    assert max(e / t for e, t in zip(err, tols, strict=True)) < 1.0
    assert slope(np.array(tols), np.array(err)) == pytest.approx(1.0, abs=0.15)
