"""The SLURM route of docs/sweeps.md: the dask-jobqueue config object, and a real run through
dask-jobqueue's machinery with job scripts started as local processes (no queue here)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask_jobqueue")
pytestmark = pytest.mark.timeout(120)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load_example():
    spec = importlib.util.spec_from_file_location("sweep_slurm", EXAMPLES / "sweep_slurm.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_slurm_cluster_config(tmp_path: Path) -> None:
    example = load_example()
    cluster = example.make_cluster(
        cores=4,
        memory="8GiB",
        walltime="00:30:00",
        queue="normal",
        account="proj",
        log_directory=str(tmp_path),
        scheduler_options={"dashboard_address": None},
    )
    try:
        script = cluster.job_script()
        assert not cluster.workers  # nothing submitted until scale()
    finally:
        cluster.close()
    for line in (
        "#SBATCH -p normal",
        "#SBATCH -A proj",
        "#SBATCH --cpus-per-task=4",
        "#SBATCH -t 00:30:00",
        "export NUMBA_NUM_THREADS=1",
    ):
        assert line in script
    assert "--nthreads 1" in script and "--nworkers 4" in script  # 1 thread per worker
    assert sys.executable in script  # the workers run this environment


def test_slurm_dry_run_validates_the_sweep_first(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # the job logs' directory is made in the working directory
    example = load_example()
    assert example.main([str(EXAMPLES / "sweep_alpha_c.toml"), "--dry-run", "--cores", "2"]) == 0
    out = capsys.readouterr().out
    assert "#SBATCH --cpus-per-task=2" in out and "255 jobs" in out
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "critical_alpha"\n[swept]\nLambda = [1]\nbeta = []\n')
    with pytest.raises(ValueError, match=r"bad.toml:4: .*empty list"):
        example.main([str(bad), "--dry-run"])


def test_same_sweep_through_jobqueue_machinery(tmp_path: Path) -> None:
    """dask-jobqueue's LocalCluster runs the generated job scripts as local processes."""
    from dask_jobqueue.local import LocalCluster as JobQueueLocalCluster
    from distributed import Client

    from monolayer.sweep.runner import run_sweep
    from monolayer.sweep.spec import Sweep

    spec = Sweep.build("critical_alpha", swept={"Lambda": [1, 8], "beta": [0, 1]})
    serial = run_sweep(spec, tmp_path / "serial", serial=True, progress=False)
    with (
        JobQueueLocalCluster(cores=1, processes=1, memory="2GiB") as cluster,
        Client(cluster) as client,
    ):
        cluster.scale(jobs=1)
        client.wait_for_workers(1, timeout=60)
        run = run_sweep(spec, tmp_path / "jq", client=client, progress=False)
    assert run.n_computed == 4 and run.ok
    assert (run.dataset.alpha_c == serial.dataset.alpha_c).all()
