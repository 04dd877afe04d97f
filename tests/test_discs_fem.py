"""Free-boundary runs of discs and rings against the radial theory (monolayer.radial).

The finite-element runs (wedge meshes, mirror lines exact or by penalty, hole edges) and the
radial theory (Bessel functions and ODEs in R) are independent solutions of the same model.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from monolayer.freeboundary import RunStatus, Simulation
from monolayer.freeboundary.config import load_config
from monolayer.freeboundary.geometry import Disc, GeometryError, Ring, Strip
from monolayer.parameters import Parameters
from monolayer.radial import perturbation_amplitude, radius, ring_radii

P = Parameters(Lambda=1.0, beta=0.5, alpha=-0.5, Ca=0.0)


@pytest.mark.parametrize("m", [2, 4])
def test_axisymmetric_disc_follows_the_radial_theory(m: int) -> None:
    """m = 2: mirror lines along the axes (exact constraints); m = 4: an oblique mirror
    line (penalty). R(t) from the radial ODE to 1e-4 (measured 1e-8)."""
    t = np.linspace(0.0, 3.0, 4)
    res = Simulation(P, geometry=Disc(3.0, m=m), amplitude=0.0).run(3.0, output_times=t)
    assert res.status == 0
    ref = radius(t, 3.0, P.Lambda, P.beta, P.alpha).R
    assert np.max(np.abs(res.timeseries.R_mean.values / ref - 1)) < 1e-4
    # the area of the whole disc is pi R^2
    assert np.allclose(res.timeseries.area.values, np.pi * ref**2, rtol=3e-4)


def test_axisymmetric_ring_follows_ring_radii_with_surface_tension() -> None:
    """Both free edges, the hole's with p = n pointing into the hole; Ca > 0."""
    params = Parameters(Lambda=2.0, beta=1.0, alpha=-0.5, Ca=0.02)
    t = np.linspace(0.0, 3.0, 4)
    res = Simulation(params, geometry=Ring(1.0, 2.5, m=3), amplitude=0.0).run(3.0, output_times=t)
    assert res.status == 0
    ref = ring_radii(t, 1.0, 2.5, params.Lambda, params.beta, params.alpha, params.Ca)
    ts = res.timeseries
    assert np.max(np.abs(ts.R_mean.values / ref.R_out - 1)) < 1e-4
    assert np.max(np.abs(ts.R_in_mean.values / ref.R_in - 1)) < 1e-4
    assert ref.R_in[-1] > 1.05  # the hole opens: the test sees the inner edge move


def test_whole_disc_without_symmetry_follows_the_radial_theory() -> None:
    params = Parameters(Lambda=2.0, beta=1.0, alpha=-1.0)
    t = np.array([0.0, 1.0, 2.0])
    res = Simulation(params, geometry=Disc(2.0, m=None)).run(2.0, output_times=t)
    ref = radius(t, 2.0, params.Lambda, params.beta, params.alpha).R
    assert np.max(np.abs(res.timeseries.R_mean.values / ref - 1)) < 1e-4


def test_hole_polarity_points_into_the_hole() -> None:
    import ngsolve as ngs

    sim = Simulation(P, geometry=Ring(1.0, 2.0, m=2), amplitude=0.0)
    sim.run(1e-3)
    f = sim.disc.fields  # type: ignore[union-attr]
    mesh = sim.disc.mesh  # type: ignore[union-attr]
    r = ngs.sqrt(ngs.x**2 + ngs.y**2)
    radial = (f.p[0] * ngs.x + f.p[1] * ngs.y) / r
    for name, sign in (("hole", -1.0), ("edge", 1.0)):
        length = ngs.Integrate(ngs.CoefficientFunction(1.0) * ngs.ds(name), mesh)
        mean = ngs.Integrate(radial * ngs.ds(name), mesh) / length
        assert mean == pytest.approx(sign, abs=1e-6)


@pytest.mark.parametrize(
    ("params", "R0", "m", "t_end"),
    [
        (Parameters(Lambda=1.0, beta=0.5, alpha=-0.5), 3.0, 4, 6.0),
        (Parameters(Lambda=2.0, beta=1.0, alpha=-1.5, Ca=0.01), 4.0, 6, 8.0),
    ],
)
def test_small_amplitude_disc_follows_the_disc_linear_theory(
    params: Parameters, R0: float, m: int, t_end: float
) -> None:
    """R1(t)/R1(0) of mode m against exp(int omega_m(R(t)) dt): within 1e-3 (measured
    1e-4; the issue's bound is 1 %)."""
    a0 = 1e-3 * R0
    t = np.linspace(0.0, t_end, 5)
    sim = Simulation(params, geometry=Disc(R0, m=m), amplitude=a0, rtol=1e-6)
    res = sim.run(t_end, output_times=t)
    assert res.status == 0
    lin = perturbation_amplitude(
        m, t, R0, params.Lambda, params.beta, params.alpha, params.Ca
    ).amplitude[:, 0]
    fem = res.timeseries.R1.values / a0
    assert abs(lin[-1] - 1) > 0.3  # the mode grew: the test compares dynamics, not noise
    assert np.max(np.abs(fem / lin - 1)) < 1e-3


def test_two_symmetry_wedges_give_the_same_mode() -> None:
    """cos(4 theta) on the quarter disc (m = 2, mode j = 2) and on the eighth (m = 4)."""
    t = np.array([0.0, 2.0, 4.0])
    a = 5e-3
    quarter = Simulation(P, geometry=Disc(3.0, m=2), amplitude=0.0, modes={2: a})
    eighth = Simulation(P, geometry=Disc(3.0, m=4), amplitude=a)
    r2 = quarter.run(4.0, output_times=t).timeseries
    r4 = eighth.run(4.0, output_times=t).timeseries
    assert np.allclose(r2.R2.values, r4.R1.values, rtol=2e-4)
    assert np.allclose(r2.R_mean.values, r4.R_mean.values, rtol=1e-6)


def test_resume_of_a_ring_is_exact() -> None:
    sim = Simulation(P, geometry=Ring(1.0, 2.0, m=2), amplitude=0.02)
    states = []
    sim.add_callback("keep", lambda s: states.append(s.checkpoint_state()))
    whole = sim.run(1.0)
    again = Simulation(P, geometry=Ring(1.0, 2.0, m=2), amplitude=0.02)
    resumed = again.run(1.0, resume=states[1])
    assert resumed.timeseries.R_mean.values[-1] == whole.timeseries.R_mean.values[-1]
    assert resumed.timeseries.R1.values[-1] == whole.timeseries.R1.values[-1]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Disc(-1.0), "R0 must be"),
        (lambda: Disc(1.0, m=0), "m must be a positive integer"),
        (lambda: Disc(1.0, m=2.5), "m must be a positive integer"),
        (lambda: Ring(2.0, 1.0), "R_in < R_out"),
        (lambda: Ring(0.0, 1.0), "R_in must be"),
        (lambda: Strip(-1.0), "k must be"),
    ],
)
def test_bad_geometry_is_refused(make, message: str) -> None:  # noqa: ANN001
    with pytest.raises(GeometryError, match=message):
        make()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"geometry": Disc(1.0, m=3), "amplitude": 0.6}, "too large for the disc"),
        ({"geometry": Ring(1.0, 1.5, m=3), "amplitude": 0.3}, "too large for the ring"),
        ({"geometry": Disc(1.0), "amplitude": 0.1}, "has no such mode"),
        ({"geometry": Disc(2.0, m=4), "tangential": "vertical"}, "strip only"),
        ({"geometry": Disc(2.0), "k": 0.5}, "not both"),
    ],
)
def test_bad_disc_runs_are_refused_before_meshing(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Simulation(P, **kwargs)


def test_frictionless_free_island_is_refused() -> None:
    """beta = 0 leaves the rigid translation of a whole (or half) disc undetermined."""
    with pytest.raises(GeometryError, match="rigid translation"):
        Simulation(Parameters(1.0, 0.0, 0.0), geometry=Disc(2.0, m=1), amplitude=0.0)
    Simulation(Parameters(1.0, 0.0, 0.0), geometry=Disc(2.0, m=2), amplitude=0.0)  # held


def test_geometry_table_builds_the_run() -> None:
    cfg = load_config(
        "[parameters]\nLambda = 1.0\nbeta = 0.5\nalpha = -0.5\n"
        '[geometry]\nkind = "ring"\nR_in = 1.0\nR_out = 2.0\nm = 3\n'
        "[initial]\namplitude = 0.05\n"
    )
    sim = Simulation.from_config(cfg)
    assert sim.geometry == Ring(1.0, 2.0, m=3)
    assert math.isnan(sim.k) and sim.shaped
    strip = Simulation.from_config("[initial]\nk = 0.25\n")
    assert strip.geometry == Strip(0.25) and not strip.shaped


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ('kind = "ring"\nR_in = 3.0\nR_out = 2.0', "R_in < R_out"),
        ('kind = "disc"\nR0 = -1.0', "R0 must be >= 0"),
        ('kind = "disc"\nR0 = 1.0\nm = 3\n[initial]\namplitude = 0.6', "too large"),
        ('kind = "strip"\nR0 = 1.0', "is for a disc or ring"),
    ],
)
def test_bad_geometry_in_toml_exits_2_before_any_output(tmp_path, table: str, message: str) -> None:  # noqa: ANN001
    config = tmp_path / "bad.toml"
    config.write_text(f"[parameters]\nLambda = 1.0\nbeta = 0.5\nalpha = 0.0\n[geometry]\n{table}\n")
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "monolayer", "simulate", str(config), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert message in proc.stderr and "bad.toml" in proc.stderr
    assert not out.exists()


def test_whole_loop_closes_the_wedge_by_its_mirror_images() -> None:
    from monolayer.freeboundary.curves import BoundaryCurve
    from monolayer.freeboundary.shaped_contact import whole_loop

    for m in (1, 2, 3, 5):
        wedge = BoundaryCurve.polar(lambda t, m=m: 2 + 0.1 * np.cos(m * t), (0, np.pi / m), 41)
        loop = whole_loop(wedge, m)
        theta = np.arctan2(loop[:, 1], loop[:, 0])
        assert np.allclose(np.hypot(loop[:, 0], loop[:, 1]), 2 + 0.1 * np.cos(m * theta))
        assert len(loop) == 2 * m * 40  # every point once, the wedge ends shared
        step = np.diff(np.unwrap(theta))
        assert np.all(step > 0) and np.isclose(step.sum() + step[0], 2 * np.pi)


@pytest.mark.parametrize(
    ("radius", "kind"),
    [
        (lambda t: 2 + 0 * t, "none"),
        (lambda t: 2 + 0.3 * np.cos(8 * t), "none"),  # round fingers are not contacts
        (lambda t: 2 - np.exp(-((t / 0.02) ** 2)), "sulcus closing"),  # at a mirror line
        (lambda t: 2 - np.exp(-(((t - 0.4) / 0.015) ** 2)), "sulcus closing"),
    ],
)
def test_shaped_contact_of_an_outer_edge(radius, kind: str) -> None:  # noqa: ANN001
    from monolayer.freeboundary.curves import Boundary, BoundaryCurve
    from monolayer.freeboundary.shaped_contact import detect_shaped_contact

    edge = BoundaryCurve.polar(radius, (0, np.pi / 4), 2001)
    assert detect_shaped_contact(Boundary({"edge": edge}), 4, h=0.05).kind == kind


def test_shaped_contact_of_a_thin_ring() -> None:
    from monolayer.freeboundary.curves import Boundary, BoundaryCurve
    from monolayer.freeboundary.shaped_contact import detect_shaped_contact

    def ring(width: float) -> Boundary:
        return Boundary(
            {
                "edge": BoundaryCurve.polar(lambda t: 1 + width + 0 * t, None, 200),
                "hole": BoundaryCurve.polar(lambda t: 1 + 0 * t, None, 200),
            }
        )

    assert detect_shaped_contact(ring(0.08), None, h=0.05).kind == "hole touching edge"
    assert detect_shaped_contact(ring(0.2), None, h=0.05).kind == "none"


def test_disc_configuration_attaches_the_shaped_contact_check() -> None:
    from pathlib import Path

    from monolayer.freeboundary.shaped_contact import ShapedContactStop

    example = Path(__file__).resolve().parents[1] / "examples" / "disc_fingering.toml"
    sim = Simulation.from_config(example)
    assert isinstance(sim.stop_conditions["contact"], ShapedContactStop)


# --- small and shrinking discs ------------------------------------------------------------------
TENSE_RETRACTING = Parameters(Lambda=4.0, beta=0.5, alpha=-1.0, Ca=0.05)


@pytest.mark.parametrize(("m", "amplitude"), [(None, 0.0), (3, 0.01)])
def test_retracting_disc_with_tension_follows_the_theory_until_too_small_to_resolve(
    m: int | None, amplitude: float
) -> None:
    """R0 = 0.6 below the critical radius (1.05): the disc retracts to nothing by t = 14.47
    (radial theory). It is meshed and followed down to the mesh size, where the run stops
    with status 1 and says so; while R > 2 h_edge it is within 1e-3 of radial.radius
    (measured 1.9e-4 whole, 4.5e-5 on the m = 3 wedge)."""
    sim = Simulation(TENSE_RETRACTING, geometry=Disc(R0=0.6, m=m), amplitude=amplitude)
    res = sim.run(20.0)
    assert res.status == RunStatus.STOPPED
    assert "too small to resolve" in res.message and "h_edge" in res.message
    h = sim.mesh_spec.h_edge
    steps = res.steps
    theory = np.asarray(radius(steps.t.values, 0.6, 4.0, 0.5, -1.0, 0.05))
    resolved = steps.R_mean.values > 2 * h
    assert steps.R_mean.values[-1] < 1.5 * h and resolved.sum() > 5
    np.testing.assert_allclose(steps.R_mean.values[resolved], theory[resolved], rtol=1e-3)


def test_a_disc_of_a_few_elements_across_meshes_whole() -> None:
    """R0 = 0.25 at h_edge = 0.05 (the straight mesh is 6e-3 short of the disc's area); the
    curved P2 mesh has its area to the P2 geometry's error, about (h/R)^4 / 100 (measured
    1.7e-5)."""
    sim = Simulation(TENSE_RETRACTING, geometry=Disc(R0=0.25, m=None), amplitude=0.0)
    res = sim.run(0.05)
    assert res.success
    assert res.steps.area.values[0] == pytest.approx(np.pi * 0.25**2, rel=1e-4)
