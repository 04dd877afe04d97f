"""Kill and resume: SIGKILL a run after its first checkpoint, resume, same final edge.

A tiny configuration is run three times through the ``monolayer simulate`` command line:
uninterrupted (in this process); killed with SIGKILL once a checkpoint exists and resumed with
``--resume`` (both ``python -m monolayer.cli simulate`` subprocesses). The resumed run must
reach the same final edge as the uninterrupted one (to 1e-10 relative; exact continuation
makes it bit-identical) and leave complete, readable outputs. The resume goes through
``Simulation.checkpoint_state()`` and ``Simulation.run(..., restart=state)``; a simulation
without them fails these tests.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from monolayer.cli import main as cli_main
from monolayer.io.checkpoint import CheckpointError, load_checkpoint
from monolayer.io.timeseries import edges_from_dataset
from monolayer.io.vtk import read_pvd

CONFIG = """\
[parameters]
Lambda = 1.0
beta = 0.5
alpha = -0.5
Ca = 0.0

[initial]
k = 1.0
amplitude = 0.1

[mesh]
h_edge = 0.15
h_bulk = 0.3

[time]
t_end = 0.6
dt_max = 0.07
rtol = 1e-6

[output]
n_outputs = 4
progress = false
"""


def _cmd(cfg, out, *extra):
    return [sys.executable, "-m", "monolayer.cli", *_args(cfg, out, *extra)]


def _args(cfg, out, *extra):
    return ["simulate", str(cfg), "--out", str(out), "--no-pictures", *extra]


def _read(path):
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def _env():
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


# Lambda = 0: the front accelerates towards the finite-time singularity at t = 6 and the
# stretched mesh is rebuilt several times after t ~ 4, i.e. after the checkpoint.
REMESHING = (
    CONFIG.replace("Lambda = 1.0", "Lambda = 0.0")
    .replace("beta = 0.5", "beta = 0.0")
    .replace("amplitude = 0.1", "amplitude = 0.2")
    .replace("h_edge = 0.15", "h_edge = 0.2")
    .replace("t_end = 0.6", "t_end = 4.8")
    .replace("dt_max = 0.07", "dt_max = 0.1")
)


@pytest.mark.parametrize(
    ("config", "every", "kill_after", "delay", "sig"),
    [
        pytest.param(CONFIG, 2, 4, 0.2, signal.SIGKILL, id="sigkill"),
        pytest.param(CONFIG, 2, 4, 0.2, signal.SIGTERM, id="sigterm", marks=pytest.mark.slow),
        pytest.param(
            REMESHING, 10, 30, 0.05, signal.SIGKILL, id="remeshing", marks=pytest.mark.slow
        ),
    ],
)
def test_kill_then_resume_gives_the_same_final_edge(
    tmp_path, config, every, kill_after, delay, sig
):
    cfg = tmp_path / "sim.toml"
    cfg.write_text(config)
    t_end = float(config.split("t_end = ")[1].split()[0])
    ref, run = tmp_path / "ref", tmp_path / "run"

    # the killed run: checkpoints every few steps, slowed so that it cannot finish first
    proc = subprocess.Popen(
        _cmd(cfg, run, "--checkpoint-steps", str(every), "--step-delay", str(delay)),
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    ckpt = run / "checkpoint.npz"
    deadline = time.monotonic() + 120
    state = None
    while time.monotonic() < deadline and proc.poll() is None:
        if ckpt.is_file():
            try:
                state = load_checkpoint(ckpt)
            except CheckpointError:  # pragma: no cover - atomic writes make this impossible
                state = None
            if state is not None and state["n_steps"] >= kill_after:
                break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed: " + (
        proc.stderr.read().decode() if proc.stderr else ""
    )
    os.kill(proc.pid, sig)
    proc.wait(timeout=60)
    proc.stderr.close()
    killed = load_checkpoint(ckpt)
    assert 0 < killed["t"] < t_end and killed["n_steps"] >= kill_after
    partial = _read(run / "timeseries.nc")  # outputs so far are readable after the kill
    if sig == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
        assert "final_status" not in killed  # really killed mid-way, not finished
        assert partial.attrs["status_name"] == "running"
    else:  # SIGTERM: a clean stop with a final checkpoint, and a non-zero exit code
        assert proc.returncode == 128 + signal.SIGTERM
        assert killed["final_status"] == 1 and "interrupted" in killed["final_message"]
        assert partial.attrs["status"] == 1

    # the uninterrupted reference run, in this process (while the other is dead)
    assert cli_main(_args(cfg, ref)) == 0

    resumed = subprocess.run(_cmd(cfg, run, "--resume"), env=_env(), capture_output=True,
                             timeout=300)  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr.decode()
    assert b"(resumed)" in resumed.stderr

    a, b = _read(ref / "timeseries.nc"), _read(run / "timeseries.nc")
    np.testing.assert_array_equal(a["t"].values, b["t"].values)
    ea, eb = edges_from_dataset(a), edges_from_dataset(b)
    final_a, final_b = ea[t_end], eb[t_end]
    assert final_a.shape == final_b.shape
    rel = np.max(np.abs(final_a - final_b)) / np.max(np.abs(final_a))
    assert rel <= 1e-10, rel
    np.testing.assert_allclose(a["L1"].values, b["L1"].values, rtol=1e-10, atol=0)
    assert b.attrs["status"] == 0 and a.attrs["steps"] == b.attrs["steps"]
    assert a.attrs["remeshes"] == b.attrs["remeshes"]
    if config is REMESHING:  # the resumed part of the run remeshed
        assert b.attrs["remeshes"] > killed["remeshes"]
    assert [t for t, _ in read_pvd(run / "fields.pvd")] == [t for t, _ in read_pvd(
        ref / "fields.pvd")]  # fmt: skip
    for _, f in read_pvd(run / "fields.pvd"):
        assert f.is_file()


def test_ctrl_c_exits_130_and_resumes_exactly(tmp_path, monkeypatch, capsys):
    """Ctrl-C in the time loop: exit code 130, a final checkpoint, and an exact resume."""
    cfg = tmp_path / "sim.toml"
    cfg.write_text(CONFIG)
    ref, run = tmp_path / "ref", tmp_path / "run"
    assert cli_main(_args(cfg, ref)) == 0
    calls = []

    def ctrl_c(seconds):
        calls.append(seconds)
        if len(calls) == 5:
            raise KeyboardInterrupt

    monkeypatch.setattr(time, "sleep", ctrl_c)  # the --step-delay callback sleeps
    assert cli_main(_args(cfg, run, "--step-delay", "1.0")) == 130
    monkeypatch.undo()
    assert "resume with --resume" in capsys.readouterr().err
    state = load_checkpoint(run / "checkpoint.npz")
    assert state["final_status"] == 1 and state["n_steps"] == 5
    assert _read(run / "timeseries.nc").attrs["status"] == 1
    assert cli_main(_args(cfg, run, "--resume")) == 0
    a, b = _read(ref / "timeseries.nc"), _read(run / "timeseries.nc")
    np.testing.assert_array_equal(a["edge_y"].values, b["edge_y"].values)
    np.testing.assert_array_equal(a["L1"].values, b["L1"].values)
    assert b.attrs["status"] == 0 and a.attrs["steps"] == b.attrs["steps"]
    steps_a, steps_b = _read(ref / "steps.nc"), _read(run / "steps.nc")
    np.testing.assert_array_equal(steps_a["t"].values, steps_b["t"].values)
    # a finished run has nothing to resume
    assert cli_main(_args(cfg, run, "--resume")) == 0
    assert "nothing to resume" in capsys.readouterr().err
