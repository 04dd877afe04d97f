"""Run a sweep file on a SLURM cluster through ``dask-jobqueue``.

The sweep itself is the same file you run on a laptop (``monolayer sweep SWEEP.toml``);
only where the Dask workers live changes. This script starts a Dask scheduler here (on the
login node), submits SLURM jobs that each start single-threaded worker processes (one per
core), and hands the resulting client to :func:`monolayer.sweep.runner.run_sweep`.

Requirements
------------
- ``pip install dask-jobqueue`` (in the project's ``dev`` extra) in an environment that the
  compute nodes see (the job script runs this same Python);
- ``--out`` on a shared filesystem (workers write each job's record there as it finishes).

Run
---
::

    python examples/sweep_slurm.py examples/sweep_kmax.toml --out $SCRATCH/sweep_kmax \\
        --jobs 4 --cores 16 --memory 32GiB --walltime 01:00:00 --queue normal --account myproj

    python examples/sweep_slurm.py examples/sweep_kmax.toml --dry-run   # print the job script

Re-running the same command resumes: finished jobs are skipped, so a sweep that outlives
the jobs' walltime just needs to be started again. ``--retry-failed`` runs failed jobs again.
Expected run time: that of the sweep on one core, divided by ``jobs x cores``, plus the
queue wait.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


def make_cluster(
    *,
    cores: int = 8,
    memory: str = "16GiB",
    walltime: str = "01:00:00",
    queue: str | None = None,
    account: str | None = None,
    log_directory: str | None = "dask-logs",
    **kwargs: Any,
) -> Any:
    """A ``dask_jobqueue.SLURMCluster`` of single-threaded workers, one per core.

    Nothing is submitted until ``cluster.scale(jobs=...)`` or ``cluster.adapt(...)``.
    Options not given here come from Dask's configuration (``~/.config/dask/jobqueue.yaml``,
    section ``jobqueue: slurm:``), so site defaults can live there instead.
    """
    from dask_jobqueue import SLURMCluster

    return SLURMCluster(
        cores=cores,
        processes=cores,  # cores / processes = 1 thread per worker: the jobs are NumPy-bound
        memory=memory,
        walltime=walltime,
        queue=queue,
        account=account,
        log_directory=log_directory,
        job_script_prologue=[
            # one single-threaded process per core: threaded kernels would oversubscribe
            "export NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1",
        ],
        **kwargs,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_file")
    parser.add_argument("--out", help="sweep directory on a shared filesystem")
    parser.add_argument("--jobs", type=int, default=2, help="SLURM jobs (default 2)")
    parser.add_argument("--cores", type=int, default=8, help="cores per job (default 8)")
    parser.add_argument("--memory", default="16GiB", help="memory per job (default 16GiB)")
    parser.add_argument("--walltime", default="01:00:00")
    parser.add_argument("--queue")
    parser.add_argument("--account")
    parser.add_argument("--retry-failed", action="store_true")
    parser.add_argument("--dry-run", action="store_true", help="print the job script only")
    args = parser.parse_args(argv)

    # Parameters
    from monolayer.commands.sweep import default_out
    from monolayer.sweep.spec import load_sweep

    spec = load_sweep(args.sweep_file)  # bad files fail here, before anything is submitted
    out = args.out or str(default_out(args.sweep_file))

    # Cluster
    cluster = make_cluster(
        cores=args.cores,
        memory=args.memory,
        walltime=args.walltime,
        queue=args.queue,
        account=args.account,
    )
    if args.dry_run:
        print(cluster.job_script())
        print(f"# {spec}: would run in {out} on {args.jobs} job(s) of {args.cores} workers")
        cluster.close()
        return 0

    # Main loop
    from distributed import Client

    from monolayer.sweep.runner import run_sweep

    with cluster, Client(cluster) as client:
        cluster.scale(jobs=args.jobs)
        print(f"Dask dashboard: {client.dashboard_link}", file=sys.stderr)
        result = run_sweep(spec, out, client=client, retry_failed=args.retry_failed)
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
