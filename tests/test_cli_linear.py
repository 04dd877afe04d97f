"""CLI of the base flow and linear theory, run as a user would."""

import json
import subprocess
import sys

import numpy as np
import pytest

from monolayer import critical_alpha, edge_speed, growth_rate
from monolayer.cli import main
from monolayer.io.netcdf import load_dataset

FIG0 = """[physical]
ell = 100.0
mu = 1.0e4
h = 5.0
T = 0.1
Lc = 12.5
zeta = -2.8
xi = 1.5
"""


def run_json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_base_flow_json(capsys):
    out = run_json(
        capsys, ["base-flow", "--Lambda", "1", "--beta", "1", "--alpha", "-0.9", "--json"]
    )
    assert out["edge_speed"] == pytest.approx(float(edge_speed(1, 1, 1, -0.9)), rel=1e-12)
    assert out["alpha_c"] == pytest.approx(float(critical_alpha(1, 1)), rel=1e-12)
    assert out["state"] == "spreading" and out["long_time_speed"] is None


def test_base_flow_table_and_physical(capsys, tmp_path):
    assert main(["base-flow", "--Lambda", "1", "--beta", "0.1"]) == 0
    text = capsys.readouterr().out
    assert "alpha_c" in text and "long-time speed" in text
    path = tmp_path / "fig0.toml"
    path.write_text(FIG0)
    out = run_json(capsys, ["base-flow", "--physical", str(path), "--json"])
    assert out["alpha"] == pytest.approx(-1.4) and out["Lambda"] == pytest.approx(8.0)
    assert out["edge_speed_um_per_h"] == pytest.approx(out["edge_speed"] * 1200.0)


def test_critical_alpha_command(capsys):
    out = run_json(capsys, ["critical-alpha", "--Lambda", "1", "--beta", "1", "--json"])
    assert out["alpha_c"] == pytest.approx(-0.9637, abs=1e-4)


def test_dispersion_outputs(capsys, tmp_path):
    nc, png = tmp_path / "d.nc", tmp_path / "d.png"
    out = run_json(
        capsys,
        [
            "dispersion",
            "--Lambda",
            "0",
            "--beta",
            "0",
            "--k",
            "0.01:10:50",
            "--log",
            "--out",
            str(nc),
            "--plot",
            str(png),
            "--json",
        ],
    )
    assert out["k_max"] == pytest.approx(1.474, abs=2e-3)
    ds = load_dataset(nc)
    np.testing.assert_allclose(ds.k, np.geomspace(0.01, 10, 50))
    np.testing.assert_allclose(ds.omega[:, 0], growth_rate(ds.k.values, 1.0, 0, 0, 0))
    assert png.stat().st_size > 10_000


def test_amplitude_and_map(capsys, tmp_path):
    out = run_json(
        capsys,
        [
            "amplitude",
            "--Lambda",
            "0",
            "--beta",
            "0",
            "--k",
            "0.1,1",
            "--t",
            "0:7:15",
            "--json",
            "--plot",
            str(tmp_path / "a.png"),
        ],
    )
    assert out["status"] == "blow-up" and out["t_last"] == pytest.approx(5.5)
    nc = tmp_path / "m.nc"
    assert (
        main(
            [
                "map",
                "--Lambda",
                "0:8:4",
                "--beta",
                "0:3.2:3",
                "--alpha",
                "-1",
                "--out",
                str(nc),
                "--plot",
                str(tmp_path / "m.png"),
            ]
        )
        == 0
    )
    ds = load_dataset(nc)
    assert ds.k_max.shape == (4, 3) and ds.attrs["alpha"] == -1.0


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["base-flow", "--Lambda", "-1", "--beta", "1"], "Lambda"),
        (["base-flow", "--beta", "1"], "--Lambda"),
        (["dispersion", "--Lambda", "1", "--beta", "0", "--k", "1:x"], "--k"),
        (["dispersion", "--Lambda", "1", "--beta", "0", "--k=-1:1:3", "--log"], "positive"),
        (["critical-alpha", "--physical", "/nonexistent.toml"], "does not exist"),
    ],
)
def test_bad_input_one_line_exit_2(argv, needle):
    proc = subprocess.run(
        [sys.executable, "-m", "monolayer.cli", *argv], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert needle in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_demo_writes_figures(tmp_path):
    from monolayer.demo import run

    summary = run(tmp_path, simulate=False)
    assert summary["alpha_c(Lambda=1,beta=1)"] == pytest.approx(-0.9637, abs=1e-4)
    for name in ("baseflow.png", "dispersion.png", "summary.json"):
        assert (tmp_path / name).stat().st_size > 500
