"""Sweep machinery on real Dask clusters: serial == cluster, killed workers, resume, failures.

The jobs are toy kinds registered here (tiny pure functions), so these tests check the
sweep layer alone; ``test_sweep_kinds.py`` runs the physics kinds.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import uuid
from pathlib import Path

import cloudpickle
import numpy as np
import pytest
import xarray as xr

from monolayer.cli import main
from monolayer.sweep import sweep
from monolayer.sweep.kinds import register_kind
from monolayer.sweep.runner import execute_job, run_sweep, sweep_status
from monolayer.sweep.spec import Sweep, load_sweep
from monolayer.sweep.store import ResultStore, job_key

pytestmark = pytest.mark.timeout(120)

# Worker processes receive the toy functions by value: they need not import this file.
cloudpickle.register_pickle_by_value(sys.modules[__name__])
HERE = Path(__file__).parent


@register_kind(outputs={"u": "a b + c", "v": "a - b"}, replace=True)
def toy_linear(*, a: float, b: float, c: float = 1.0) -> dict[str, float]:
    """A tiny pure function standing in for a linear-theory quantity."""
    return {"u": a * b + c, "v": a - b}


@register_kind(outputs={"y": "i squared"}, replace=True)
def toy_logged(*, i: int, log: str, delay: float = 0.0, slow: int = -1, fail: str = "") -> dict:
    """Writes a start marker (job, pid, time) to ``log``, sleeps, returns i**2.

    Job ``slow`` sleeps 2 s; a job whose number is in the file ``fail`` raises.
    """
    marker = {"i": i, "pid": os.getpid(), "t": time.time()}
    Path(log, f"{i}-{uuid.uuid4().hex}.start").write_text(json.dumps(marker))
    time.sleep(2.0 if i == slow else delay)
    if fail and str(i) in Path(fail).read_text().split():
        raise ValueError(f"job {i} was told to fail")
    return {"y": i * i}


def starts(log: Path) -> list[dict]:
    """The start records so far (one being written by a worker is skipped until complete)."""
    out = []
    for p in log.glob("*.start"):
        try:
            out.append(json.loads(p.read_text()))
        except json.JSONDecodeError:
            continue
    return out


def toy_sweep(log: Path, n: int, **fixed) -> Sweep:
    return Sweep.build("toy_logged", {"log": str(log), **fixed}, {"i": list(range(n))})


# --- store and single jobs -------------------------------------------------------------


def test_job_key_depends_on_all_inputs_and_version() -> None:
    base = {"a": 1.0, "b": 2.0, "c": 1.0}
    key = job_key("toy_linear", base, "1.0")
    assert key == job_key("toy_linear", dict(reversed(base.items())), "1.0")
    assert key != job_key("toy_linear", {**base, "c": 1.5}, "1.0")
    assert key != job_key("toy_linear", base, "1.1")
    assert key != job_key("other", base, "1.0")


def test_execute_job_writes_atomically_and_never_recomputes(tmp_path: Path) -> None:
    calls = []

    def func(**kw):
        calls.append(kw)
        return {"u": np.float64(2.5)}

    store = ResultStore(tmp_path)
    args = (func, "k", ("u",), {"a": 1.0}, "ab12", "0", str(tmp_path))
    rec = execute_job(*args, "run1")
    assert rec["status"] == "done" and rec["outputs"] == {"u": 2.5}
    assert store.read("ab12")["outputs"] == {"u": 2.5}
    assert [p.name for p in store.path("ab12").parent.iterdir()] == ["ab12.json"]  # no temp
    # Dask may run a task again after losing the worker that held its result: not computed
    again = execute_job(*args, "run2")
    assert again == rec and len(calls) == 1


def test_failing_job_is_recorded(tmp_path: Path) -> None:
    def bad(**kw):
        raise ZeroDivisionError("boom")

    rec = execute_job(bad, "k", ("u",), {}, "cd34", "0", str(tmp_path), "r")
    assert rec["status"] == "failed" and rec["error"] == "ZeroDivisionError: boom"
    assert "Traceback" in rec["traceback"]
    rec = execute_job(lambda: {"w": 1}, "k", ("u",), {}, "ef56", "0", None, "r")
    assert rec["status"] == "failed" and "declared ['u']" in rec["error"]


# --- serial and LocalCluster give the same dataset -----------------------------------


def test_local_cluster_matches_serial(tmp_path: Path) -> None:
    from monolayer.baseflow import critical_alpha

    spec = Sweep.build(
        "critical_alpha",
        {"L0": 1.0},
        {"Lambda": [1, 2, 8], "beta": {"start": 0, "stop": 3.2, "num": 5}},
    )
    t0 = time.perf_counter()
    serial = run_sweep(spec, tmp_path / "serial", serial=True, progress=False)
    t1 = time.perf_counter()
    cluster = run_sweep(spec, tmp_path / "cluster", n_workers=2, progress=False)
    t2 = time.perf_counter()
    print(f"15 jobs: serial {t1 - t0:.2f} s, LocalCluster(2 processes) {t2 - t1:.2f} s")
    assert serial.n_computed == cluster.n_computed == 15
    records = [json.loads(p.read_text()) for p in (tmp_path / "cluster" / "jobs").rglob("*.json")]
    assert len({r["pid"] for r in records} - {os.getpid()}) >= 1  # ran in worker processes

    a, b = serial.dataset, cluster.dataset
    for ds in (a, b):
        ds.attrs.pop("created")
    xr.testing.assert_identical(a.drop_vars("wall_time"), b.drop_vars("wall_time"))
    assert a.alpha_c.dims == ("Lambda", "beta") and (a.status == "done").all()
    expected = critical_alpha(a.Lambda.values[:, None], a.beta.values[None, :])
    np.testing.assert_allclose(a.alpha_c.values, expected, rtol=1e-14)
    assert abs(float(a.alpha_c.sel(Lambda=1.0, beta=0.8)) - (-0.98)) < 0.05
    assert a.attrs["L0"] == 1.0 and a.attrs["kind"] == "critical_alpha"
    assert a.attrs["monolayer_version"] and 'kind = "critical_alpha"' in a.attrs["sweep_file"]
    on_disk = xr.load_dataset(cluster.path)
    np.testing.assert_array_equal(on_disk.alpha_c.values, a.alpha_c.values)
    assert on_disk.attrs["sweep_file"] == a.attrs["sweep_file"]


# --- a killed worker loses nothing and recomputes nothing that was written -------------


def test_killed_worker(tmp_path: Path) -> None:
    from distributed import Client, LocalCluster

    log = tmp_path / "log"
    log.mkdir()
    n, slow = 10, 3
    spec = toy_sweep(log, n, delay=0.1, slow=slow)
    killed: dict[str, float] = {}

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        worker_pids = set(client.run(os.getpid).values())

        def killer() -> None:  # kill the worker running the slow job, mid-job
            deadline = time.time() + 60
            while time.time() < deadline:
                for m in starts(log):
                    if m["i"] == slow and m["pid"] in worker_pids:
                        os.kill(m["pid"], signal.SIGKILL)
                        killed.update(pid=m["pid"], t=time.time())
                        return
                time.sleep(0.02)

        thread = threading.Thread(target=killer, daemon=True)
        thread.start()
        run = run_sweep(spec, tmp_path / "out", client=client, progress=False)
        thread.join(5)

    assert killed, "the slow job never started"
    assert run.status.n_done == n and run.ok  # every job, despite the kill
    store = ResultStore(tmp_path / "out")
    records = {
        r["inputs"]["i"]: r
        for r in (store.read(k) for k in map(lambda p: job_key("toy_logged", p), spec.points()))
    }
    assert records[slow]["pid"] != killed["pid"]  # the slow job was redone elsewhere
    computed = {i: [m for m in starts(log) if m["i"] == i] for i in range(n)}
    for i, calls in computed.items():
        # nothing started after its result had been written
        assert all(m["t"] < records[i]["finished"] for m in calls), i
    assert len(computed[slow]) == 2  # killed once, then completed
    assert all(len(calls) == 1 for i, calls in computed.items() if i != slow)
    assert run.dataset.y.values.tolist() == [i * i for i in range(n)]


# --- interrupted (Ctrl-C) and re-run: only the missing jobs are computed --------------

RUN_CLI = """\
import sys
sys.path.insert(0, {here!r})
import test_sweep  # registers the toy kinds
from monolayer.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("mode", ["--serial", "--workers=2"])
def test_ctrl_c_then_resume(tmp_path: Path, mode: str) -> None:
    log = tmp_path / "log"
    log.mkdir()
    n = 12
    path = tmp_path / "toy.toml"
    path.write_text(
        textwrap.dedent(f"""\
        kind = "toy_logged"
        [fixed]
        log = "{log}"
        delay = 0.25
        [swept]
        i = {{start = 0, stop = {n - 1}, step = 1}}
        """)
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            RUN_CLI.format(here=str(HERE)),
            "sweep",
            str(path),
            mode,
            "--out",
            str(out),
            "--no-progress",
        ],
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    spec = load_sweep(path)
    deadline = time.time() + 60
    while sweep_status(spec, out).n_done < 3 and time.time() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C: the whole process group, workers too
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "run the same sweep again to resume" in err

    before = sweep_status(spec, out)
    assert 3 <= before.n_done < n and before.n_failed == 0
    n_starts = len(starts(log))
    run = run_sweep(spec, out, serial=True, progress=False)
    print(f"{mode}: {before.n_done} jobs kept after Ctrl-C, {run.n_computed} computed on resume")
    assert run.n_skipped == before.n_done
    assert run.n_computed == n - before.n_done  # only the missing ones
    assert len(starts(log)) == n_starts + run.n_computed
    assert run.status.n_done == n
    # a third run computes nothing
    assert run_sweep(spec, out, serial=True, progress=False).n_computed == 0


# --- failures are recorded, listed, and retried on request ----------------------------


def test_failed_jobs_listed_and_retried(tmp_path: Path, capsys) -> None:
    log = tmp_path / "log"
    log.mkdir()
    fail = tmp_path / "fail.txt"
    fail.write_text("2 5")
    path = tmp_path / "toy.toml"
    path.write_text(
        f'kind = "toy_logged"\n[fixed]\nlog = "{log}"\nfail = "{fail}"\n'
        "[swept]\ni = [0, 1, 2, 3, 4, 5]\n"
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--serial", "--out", str(out), "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "6 jobs: 4 done, 2 failed, 0 pending" in err
    assert "i=2: ValueError: job 2 was told to fail" in err and "--retry-failed" in err
    ds = xr.load_dataset(out / "results.nc")
    assert list(ds.status.values) == ["done", "done", "failed", "done", "done", "failed"]
    assert np.isnan(ds.y.values[2]) and ds.y.values[3] == 9
    assert "told to fail" in str(ds.error.values[5])

    assert main(["sweep", "--status", str(path), "--out", str(out)]) == 0
    report = capsys.readouterr().out
    assert "4 done, 2 failed, 0 pending" in report and "failed: i=5" in report

    n_starts = len(starts(log))
    assert main(["sweep", str(path), "--serial", "--out", str(out), "--no-progress"]) == 1
    assert len(starts(log)) == n_starts  # failed jobs are not retried unless asked
    fail.write_text("")
    assert (
        main(["sweep", str(path), "--serial", "--out", str(out), "--retry-failed", "--no-progress"])
        == 0
    )
    assert len(starts(log)) == n_starts + 2
    assert "(2 computed, 4 reused)" in capsys.readouterr().err
    assert xr.load_dataset(out / "results.nc").y.values.tolist() == [0, 1, 4, 9, 16, 25]


# --- an existing scheduler, the CLI and the Python API --------------------------------


def test_cli_existing_scheduler_and_api(tmp_path: Path, capsys) -> None:
    from distributed import LocalCluster

    path = tmp_path / "toy.toml"
    path.write_text(
        'kind = "toy_linear"\ncombine = "zip"\n[swept]\na = [1, 2, 3]\nb = [0.5, 0.25, 0.125]\n'
    )
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        code = main(
            [
                "sweep",
                str(path),
                "--scheduler",
                cluster.scheduler_address,
                "--out",
                str(tmp_path / "out"),
                "--no-progress",
                "--batch",
                "2",  # 3 jobs in 2 Dask tasks
            ]
        )
    assert code == 0
    err = capsys.readouterr().err
    assert f"scheduler {cluster.scheduler_address}" in err and "Dask dashboard" in err
    ds = xr.load_dataset(tmp_path / "out" / "results.nc")
    assert ds.u.dims == ("point",) and ds.u.values.tolist() == [1.5, 1.5, 1.375]
    assert ds.a.values.tolist() == [1.0, 2.0, 3.0]

    api = sweep(
        "toy_linear",
        swept={"a": [1, 2, 3], "b": [0.5, 0.25, 0.125]},
        combine="zip",
        serial=True,
        progress=False,
    )
    np.testing.assert_array_equal(api.u.values, ds.u.values)
    from_file = sweep(path, out=tmp_path / "out", serial=True, progress=False)
    assert from_file.attrs["n_done"] == 3

    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        assert (
            main(
                [
                    "sweep",
                    str(path),
                    "--scheduler",
                    "tcp://127.0.0.1:9",
                    "--out",
                    str(tmp_path / "o2"),
                ]
            )
            == 2
        )
    assert "cannot connect to Dask scheduler" in capsys.readouterr().err


# --- packaging details -----------------------------------------------------------------


def test_monolayer_sweep_is_the_function_and_submodules_still_import(monkeypatch) -> None:
    """``monolayer/__init__`` re-exports the function over the package's name."""
    import importlib

    import monolayer
    from monolayer.sweep import sweep as sweep_function

    monkeypatch.setattr(monolayer, "sweep", sweep_function)
    assert callable(monolayer.sweep)
    for name in ("spec", "kinds", "store", "runner", "dataset"):
        assert importlib.import_module(f"monolayer.sweep.{name}")
    ds = monolayer.sweep("toy_linear", swept={"a": [1], "b": [2]}, serial=True, progress=False)
    assert float(ds.u[0, 0]) == 3.0
    assert cloudpickle.loads(cloudpickle.dumps(execute_job)) is execute_job  # by reference


@pytest.mark.skipif(
    __import__("importlib").util.find_spec("zarr") is not None, reason="zarr is installed"
)
def test_zarr_without_zarr_fails_before_any_job(tmp_path: Path) -> None:
    spec = Sweep.build("toy_linear", swept={"a": [1], "b": [2]}, format="zarr")
    with pytest.raises(ValueError, match="zarr package"):
        run_sweep(spec, tmp_path, serial=True, progress=False)
    assert not (tmp_path / "jobs").exists()
