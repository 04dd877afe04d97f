"""The wheel of this checkout, installed in a fresh virtual environment, runs ``monolayer demo``
in an empty folder (the example configurations ship as package data).

Opt-in (a fresh environment with NGSolve takes about a minute to install, the demo one to a
few more): ``MONOLAYER_WHEEL_TEST=1 .venv/bin/python -m pytest tests/test_examples_wheel.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(
    os.environ.get("MONOLAYER_WHEEL_TEST") != "1",
    reason="builds and installs a wheel in a fresh venv (set MONOLAYER_WHEEL_TEST=1)",
)


def _run(args: list[str], cwd: Path, timeout: float) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    proc = subprocess.run(
        args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert proc.returncode == 0, f"{args}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.mark.timeout(1800)
def test_wheel_runs_demo_in_an_empty_folder(tmp_path: Path) -> None:
    wheels = tmp_path / "wheels"
    _run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w", str(wheels)],
        tmp_path,
        600,
    )
    (wheel,) = wheels.glob("monolayer-*.whl")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    bin_dir = env_dir / "bin"
    _run([str(bin_dir / "python"), "-m", "pip", "install", "-q", str(wheel)], tmp_path, 1200)

    work = tmp_path / "empty"
    work.mkdir()
    exe = str(bin_dir / "monolayer")
    version = _run([exe, "--version"], work, 120).stdout
    assert version.startswith("monolayer ")
    listing = _run([exe, "examples"], work, 120).stdout
    assert "demo" in listing and "sweep_kmax" in listing
    assert str(ROOT) not in listing  # the package's own copy, not this checkout's
    _run([exe, "examples", "sim_tiny"], work, 120)
    assert (work / "sim_tiny.toml").read_text() == (ROOT / "examples/sim_tiny.toml").read_text()

    _run([exe, "demo", "--out", "out"], work, 1500)
    summary = json.loads((work / "out/summary.json").read_text())
    assert summary["simulation_exit_code"] == 0
    assert summary["simulation"]["t_final"] == pytest.approx(9.0)
    for name in ("baseflow.png", "dispersion.png", "nonlinear_vs_linear.png"):
        assert (work / "out" / name).stat().st_size > 10_000
    assert (work / "out/demo_run/timeseries.nc").is_file()
