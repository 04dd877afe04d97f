"""Radius trajectories, ring trajectories, the critical radius and its map; the CLI."""

import json

import numpy as np
import pytest

from monolayer import radial
from monolayer.cli import main


def test_parameter_free_disc_blows_up_at_8_over_R0():
    R0 = 2.0
    t = np.array([0.0, 1.0, 3.0, 3.9, 4.5])
    tr = radial.radius(t, R0, 0.0, 0.0, 0.0)
    assert tr.status == "blow-up"
    assert tr.t_singular == pytest.approx(8.0 / R0, rel=1e-6)
    np.testing.assert_allclose(tr.R[:4], R0 / (1 - R0 * t[:4] / 8), rtol=1e-8)
    assert np.isnan(tr.R[4])


def test_retraction_to_zero_radius():
    tr = radial.radius(np.linspace(0, 50, 11), 0.5, 1.0, 1.0, -1.0, 0.1)
    assert tr.status == "retracted" and "zero radius" in tr.message
    assert np.all(np.isnan(tr.R[np.asarray(tr.t) > tr.t_end]))
    # Lambda = beta = alpha = 0, Ca > 0, small R: dR/dt = R^2/8 - Ca/2 (exact)
    tr = radial.radius([0.0, 1.0], 0.5, 0.0, 0.0, 0.0, 0.5)
    a = np.sqrt(0.5 / 2 * 8)  # R^2/8 - Ca/2 = (R^2 - a^2)/8
    c = (0.5 - a) / (0.5 + a)
    exact = a * (1 + c * np.exp(a / 4)) / (1 - c * np.exp(a / 4))
    assert tr.R[1] == pytest.approx(exact, rel=1e-8)


def test_ring_trajectory_events():
    t = np.linspace(0.0, 20.0, 21)
    closing = radial.ring_radii(t, 0.2, 1.0, 1.0, 1.0, 0.0, 0.5)
    assert closing.status == "hole-closed"
    blow = radial.ring_radii(t, 0.5, 2.0, 0.0, 0.0, 0.0)
    assert blow.status == "blow-up" and np.isnan(blow.R_out[-1])
    ok = radial.ring_radii([0.0, 1.0], 0.5, 2.0, 1.0, 1.0, -0.5, 0.05)
    assert ok.status == "completed" and np.all(ok.R_in < ok.R_out)
    u_in, u_out = radial.ring_speeds(0.5, 2.0, 1.0, 1.0, -0.5, 0.05)
    sol = radial.ring_radii([0.0, 1e-3], 0.5, 2.0, 1.0, 1.0, -0.5, 0.05)
    assert (sol.R_out[1] - 2.0) / 1e-3 == pytest.approx(float(u_out), rel=1e-3)
    assert (sol.R_in[1] - 0.5) / 1e-3 == pytest.approx(float(u_in), rel=1e-3)


@pytest.mark.parametrize(
    ("lam", "beta", "alpha", "Ca"), [(0, 0, -1.0, 0.1), (1, 1, -0.5, 0), (8, 1.5, -1.4, 0.01)]
)
def test_critical_radius_is_a_root(lam, beta, alpha, Ca):
    res = radial.critical_radius(lam, beta, alpha, Ca)
    assert res.status == "found" and res.unstable
    assert abs(float(radial.edge_speed(res.R, lam, beta, alpha, Ca))) < 1e-10
    if lam == 0 and beta == 0:
        assert res.R == pytest.approx((-alpha + np.sqrt(alpha**2 + 16 * Ca)) / 2, rel=1e-13)


def test_no_critical_radius_is_nan_with_reason():
    res = radial.critical_radius(1.0, 1.0, 0.0, 0.0)
    assert np.isnan(res.R) and res.status == "none" and "spread" in res.message


def test_critical_radius_map_monotone():
    Lam = np.array([0.5, 1.0, 2.0, 4.0])
    beta = np.array([0.1, 0.5, 1.0, 2.0])
    ds = radial.critical_radius_map(Lam, beta, -0.5)
    Rc = ds.R_c.values
    assert ds.R_c.dims == ("Lambda", "beta") and np.all(np.isfinite(Rc))
    assert ds.attrs["alpha"] == -0.5 and "monolayer_version" in ds.attrs
    # contractile, Ca = 0: friction raises R_c, broader polarity (small Lambda) too
    assert np.all(np.diff(Rc, axis=1) > 0) and np.all(np.diff(Rc, axis=0) < 0)
    # surface tension only: friction and polarity screening both raise R_c
    Rc2 = radial.critical_radius_map(Lam, beta, 0.0, 0.05).R_c.values
    assert np.all(np.diff(Rc2, axis=1) > 0) and np.all(np.diff(Rc2, axis=0) > 0)


@pytest.mark.parametrize(
    "call",
    [
        lambda: radial.radius([0, 1], -1.0, 1, 1, 0),
        lambda: radial.radius([0, np.nan], 1.0, 1, 1, 0),
        lambda: radial.radius([1, 0], 1.0, 1, 1, 0),
        lambda: radial.ring_radii([0, 1], 1.0, 0.5, 1, 1, 0),
        lambda: radial.ring_radii([0, 1], np.nan, 0.5, 1, 1, 0),
        lambda: radial.critical_radius(np.nan, 1, 0),
        lambda: radial.critical_radius_map([1.0], [-1.0], 0.0),
    ],
)
def test_bad_input_refused(call):
    with pytest.raises(ValueError):
        call()


def test_cli_edge_speed_json(capsys):
    assert main(["disc", "--Lambda", "0", "--beta", "0", "--R", "1,2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["edge_speed"] == pytest.approx([1 / 8, 4 / 8])


def test_cli_trajectory_and_critical(capsys):
    args = ["disc", "--Lambda", "0", "--beta", "0", "--alpha", "-1", "--Ca", "0.1"]
    assert main([*args, "--R0", "2", "--t", "0,0.5", "--critical", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["R_c"] == pytest.approx((1 + np.sqrt(2.6)) / 2)
    assert out["status"] == "completed" and len(out["radius"]) == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["--R", "-1"],
        ["--R", "nan"],
        ["--R", "1", "--R-in", "2"],
        ["--R-in", "0.5"],
        ["--R0", "1"],
        ["--R0", "-1", "--t", "0,1"],
        [],
    ],
)
def test_cli_bad_input_is_one_line_exit_2(argv, capsys):
    assert main(["disc", "--Lambda", "1", "--beta", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("monolayer disc: error:")


def test_package_exports_radial_lazily():
    import subprocess
    import sys

    code = (
        "import sys, monolayer; assert 'monolayer.radial' not in sys.modules; "
        "assert abs(float(monolayer.radial.edge_speed(2.0, 0, 0, 0)) - 0.5) < 1e-14"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_second_root_is_a_stable_size_reached_from_both_sides() -> None:
    """Lambda = 0, beta = 0.7, alpha = -2: the disc edge speed changes sign twice; discs
    between the roots grow to R_2, larger ones shrink to it."""
    import numpy as np

    from monolayer.radial import critical_radius, edge_speed, radius

    c = critical_radius(0.0, 0.7, -2.0)
    assert len(c.roots) == 2 and "stable size" in c.message
    R2 = c.roots[1]
    assert (
        edge_speed(0.5 * (c.roots[0] + R2), 0.0, 0.7, -2.0) > 0 > edge_speed(2 * R2, 0.0, 0.7, -2.0)
    )
    t = np.array([0.0, 1000.0])
    for R0 in (0.5 * (c.roots[0] + R2), 2.0 * R2):
        assert radius(t, R0, 0.0, 0.7, -2.0).R[-1] == pytest.approx(R2, rel=1e-3)
