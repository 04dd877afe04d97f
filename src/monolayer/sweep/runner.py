"""Run a sweep: serially, on a local Dask cluster, or on an existing Dask scheduler.

The jobs are the same whichever way they run: :func:`execute_job` computes one point and
writes its record to the store as soon as it finishes (on the worker, so a result survives
a client crash), and the client writes it too if the worker could not (no shared disk).

Guarantees
----------
- Finished jobs are never lost: each record is written atomically when its job ends.
- Re-running a sweep computes only the jobs without a record (and, with
  ``retry_failed=True``, the failed ones).
- A job whose record has been written is not computed again, even if Dask reschedules it
  after losing the worker that held its result: :func:`execute_job` returns the stored
  record instead.
- A job that raises is recorded as failed with its error; the sweep goes on.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import traceback
import uuid
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from distributed.diagnostics.plugin import WorkerPlugin

from monolayer.sweep.dataset import assemble, check_format, results_path, write_dataset
from monolayer.sweep.kinds import get_kind
from monolayer.sweep.spec import Sweep, check_sweep
from monolayer.sweep.store import DONE, FAILED, PENDING, ResultStore, job_key, package_version

if TYPE_CHECKING:
    import xarray as xr
    from distributed import Client

__all__ = [
    "SweepRun",
    "SweepStatus",
    "auto_batch_size",
    "execute_batch",
    "execute_job",
    "run_sweep",
    "sweep_status",
]

Callback = Callable[[dict[str, Any]], None]


@dataclass
class SweepStatus:
    """Done / failed / pending counts of a sweep in a directory."""

    n_jobs: int
    n_done: int
    n_failed: int
    n_pending: int
    failed: list[dict[str, Any]] = field(default_factory=list, repr=False)

    def __str__(self) -> str:
        return (
            f"{self.n_jobs} jobs: {self.n_done} done, {self.n_failed} failed, "
            f"{self.n_pending} pending"
        )


@dataclass
class SweepRun:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    status : SweepStatus
        Counts after the run.
    n_computed : int
        Jobs run (successfully or not) during this call.
    n_skipped : int
        Jobs whose stored record was reused.
    elapsed : float
        Wall time of the call in seconds.
    dataset : xarray.Dataset
        The assembled results.
    path : Path or None
        Where the dataset was written.
    """

    status: SweepStatus
    n_computed: int
    n_skipped: int
    elapsed: float
    dataset: xr.Dataset = field(repr=False)
    path: Path | None = None

    @property
    def ok(self) -> bool:
        return self.status.n_failed == 0 and self.status.n_pending == 0


# ---------------------------------------------------------------------------------------
# One job (runs on a worker, or in-process with --serial)
# ---------------------------------------------------------------------------------------


def _scalar(value: Any) -> Any:
    if hasattr(value, "item") and getattr(value, "size", 1) == 1:
        value = value.item()
    if isinstance(value, bool | int | float | str):
        return value
    raise TypeError(f"not a scalar: {type(value).__name__}")


def _outputs(result: Any, names: tuple[str, ...], kind: str) -> dict[str, Any]:
    if not isinstance(result, Mapping):
        raise TypeError(f"kind {kind!r} returned {type(result).__name__}, expected a dict")
    missing = [n for n in names if n not in result]
    extra = [n for n in result if n not in names]
    if missing or extra:
        raise TypeError(f"kind {kind!r} returned outputs {sorted(result)}, declared {list(names)}")
    out = {}
    for name in names:
        try:
            out[name] = _scalar(result[name])
        except TypeError as exc:
            raise TypeError(f"kind {kind!r}: output {name!r} is {exc}") from None
    return out


def execute_job(
    func: Callable[..., Any],
    kind: str,
    outputs: tuple[str, ...],
    inputs: dict[str, Any],
    key: str,
    version: str,
    store_root: str | None,
    run_id: str,
) -> dict[str, Any]:
    """Compute one job and write its record; return the record.

    If the store already holds a finished record for ``key`` (done, or failed during this
    run), that record is returned and nothing is computed: Dask may run a task again after
    losing the worker that held its result, and such a job must not be computed twice.
    """
    store = ResultStore(store_root) if store_root else None
    if store is not None:
        existing = store.read(key)
        if existing is not None and (
            existing.get("status") == DONE or existing.get("run_id") == run_id
        ):
            return existing
    started = time.time()
    t0, c0 = time.perf_counter(), time.process_time()
    record: dict[str, Any] = {
        "key": key,
        "kind": kind,
        "inputs": dict(inputs),
        "version": version,
        "run_id": run_id,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "started": started,
    }
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            record["outputs"] = _outputs(func(**inputs), outputs, kind)
            record["status"] = DONE
        except Exception as exc:  # a failing job is a result, not a crash of the sweep
            record["status"] = FAILED
            record["outputs"] = {}
            record["error"] = f"{type(exc).__name__}: {exc}"
            record["traceback"] = traceback.format_exc(limit=20)
    record["warnings"] = sorted({str(w.message) for w in caught})[:20]
    record["wall_time"] = time.perf_counter() - t0
    record["cpu_time"] = time.process_time() - c0  # all threads of the process
    record["finished"] = time.time()
    if store is not None:
        try:
            store.write(record)
        except OSError as exc:  # the client writes it (no shared disk, read-only, ...)
            record["store_error"] = str(exc)
    return record


def execute_batch(
    jobs: list[tuple[str, dict[str, Any]]],
    *,
    kind_func: Callable[..., Any],
    kind: str,
    outputs: tuple[str, ...],
    version: str,
    store_root: str | None,
    run_id: str,
) -> list[dict[str, Any]]:
    """:func:`execute_job` for each ``(key, inputs)`` in turn; the list of records."""
    return [
        execute_job(kind_func, kind, outputs, inputs, key, version, store_root, run_id)
        for key, inputs in jobs
    ]


def auto_batch_size(n_jobs: int, n_workers: int) -> int:
    """Jobs per Dask task: about 20 tasks per worker, at most 100 jobs per task.

    Returns 1 when no worker is connected yet (an adaptive or queued cluster), since the
    final number of workers is unknown then; pass ``batch_size`` for such clusters.
    """
    if n_workers < 1:
        return 1
    return max(1, min(100, n_jobs // (20 * n_workers)))


def _lost_record(
    key: str, kind: str, inputs: dict[str, Any], version: str, run_id: str, exc: BaseException
) -> dict[str, Any]:
    """Record of a job that Dask could not run (e.g. it killed its worker repeatedly)."""
    return {
        "key": key,
        "kind": kind,
        "inputs": dict(inputs),
        "version": version,
        "run_id": run_id,
        "status": FAILED,
        "outputs": {},
        "error": f"{type(exc).__name__}: {exc}",
        "finished": time.time(),
        "wall_time": float("nan"),
    }


# ---------------------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------------------


def _jobs(sweep: Sweep, version: str) -> list[tuple[str, dict[str, Any]]]:
    return [(job_key(sweep.kind, point, version), point) for point in sweep.points()]


def _counts(
    sweep: Sweep,
    jobs: list[tuple[str, dict[str, Any]]],
    records: Mapping[str, Mapping[str, Any] | None],
) -> SweepStatus:
    done = failed = pending = 0
    failed_records = []
    for key, _ in jobs:
        rec = records.get(key)
        state = PENDING if rec is None else rec.get("status")
        if state == DONE:
            done += 1
        elif state == FAILED:
            failed += 1
            failed_records.append(dict(rec))  # type: ignore[arg-type]
        else:
            pending += 1
    return SweepStatus(len(jobs), done, failed, pending, failed_records)


def sweep_status(sweep: Sweep, out: str | os.PathLike[str]) -> SweepStatus:
    """Done / failed / pending jobs of ``sweep`` in the directory ``out`` (reads only)."""
    store = ResultStore(out)
    jobs = _jobs(sweep, package_version())
    return _counts(sweep, jobs, dict(store.read_many(k for k, _ in jobs)))


#: Thread-pool sizes of the numerical libraries in worker processes: the sweep's parallelism
#: is one single-threaded process per core, and threaded kernels (Numba ``parallel=True``,
#: OpenMP, BLAS) in each of them oversubscribe the cores (measured: 10-40x slower jobs).
THREAD_VARIABLES = (
    "NUMBA_NUM_THREADS",
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
)


def single_threaded_env() -> dict[str, str]:
    """Environment for local workers: each of :data:`THREAD_VARIABLES` set to 1 unless the
    user has set it."""
    return {name: os.environ.get(name, "1") for name in THREAD_VARIABLES}


def default_workers() -> int:
    """Worker processes of the default local cluster: one per available core."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_sweep(
    sweep: Sweep,
    out: str | os.PathLike[str],
    *,
    serial: bool = False,
    scheduler: str | None = None,
    client: Client | None = None,
    n_workers: int | None = None,
    batch_size: int | None = None,
    retry_failed: bool = False,
    progress: bool = True,
    echo: Callable[[str], None] | None = None,
    on_result: Callback | None = None,
    write_results: bool = True,
    max_jobs: int | None = None,
) -> SweepRun:
    """Run the missing jobs of ``sweep``, storing records in ``out``; assemble the dataset.

    Parameters
    ----------
    sweep : Sweep
        A validated sweep (:func:`~monolayer.sweep.spec.load_sweep`, :meth:`Sweep.build`).
    out : path
        Sweep directory: records in ``out/jobs``, dataset in ``out/results.nc``.
    serial : bool, default False
        Run in this process, one job after the other (debugging).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``) to connect to.
    client : distributed.Client, optional
        An existing client (e.g. of a ``dask_jobqueue.SLURMCluster``); left open.
    n_workers : int, optional
        Worker processes of the local cluster (default: one per core).
    batch_size : int, optional
        Jobs per Dask task (each job's record is still written as soon as it finishes).
        Default: :func:`auto_batch_size`, which groups tiny jobs so that Dask's per-task
        overhead does not dominate; 1 when no worker is connected yet.
    retry_failed : bool, default False
        Also run the jobs recorded as failed.
    progress : bool, default True
        Show a progress bar and messages on stderr.
    echo : callable, optional
        Receives the one-line messages (default: print to stderr when ``progress``).
    on_result : callable, optional
        Called with each job's record as it arrives (in the client process).
    write_results : bool, default True
        Write ``results.nc`` (or ``results.zarr``) into ``out``.
    max_jobs : int, optional
        Refuse sweeps of more jobs (default ``$MONOLAYER_MAX_JOBS`` or 100 000).

    Returns
    -------
    SweepRun
    """
    t_start = time.perf_counter()
    if echo is None:
        echo = (lambda msg: print(msg, file=sys.stderr)) if progress else (lambda msg: None)
    if write_results:
        check_format(sweep.format)
    check_sweep(sweep, max_jobs=max_jobs)  # every point, before any job or folder
    kind = get_kind(sweep.kind)
    version = package_version()
    store = ResultStore(Path(out).resolve())
    store.write_text("sweep.toml", sweep.source)
    jobs = _jobs(sweep, version)
    records: dict[str, dict[str, Any] | None] = dict(store.read_many(k for k, _ in jobs))

    def wanted(key: str) -> bool:
        rec = records[key]
        return (
            rec is None
            or rec.get("status") not in (DONE, FAILED)
            or (retry_failed and rec.get("status") == FAILED)
        )

    todo = [(key, point) for key, point in jobs if wanted(key)]
    n_skipped = len(jobs) - len(todo)
    if n_skipped:
        echo(f"{n_skipped} of {len(jobs)} jobs already in {store.root}; {len(todo)} to run")
    run_id = uuid.uuid4().hex
    computed = 0

    def accept(record: dict[str, Any]) -> None:
        nonlocal computed
        key = record["key"]
        if not store.path(key).exists() or record.get("store_error"):
            store.write(record)
        if record.get("run_id") == run_id:
            computed += 1
        records[key] = record
        if on_result is not None:
            on_result(record)

    if todo:
        args = (kind.func, kind.name, tuple(kind.outputs))
        bars: list[Any] = []

        def new_bar() -> Any:
            bars.append(_progress_bar(len(jobs), n_skipped, kind.name, progress))
            return bars[-1]

        try:
            if serial:
                bar = new_bar()
                for key, point in todo:
                    accept(execute_job(*args, point, key, version, str(store.root), run_id))
                    _advance(bar, records[key])
            else:
                _run_dask(
                    args,
                    todo,
                    version,
                    str(store.root),
                    run_id,
                    accept,
                    new_bar,
                    scheduler=scheduler,
                    client=client,
                    n_workers=n_workers,
                    batch_size=batch_size,
                    echo=echo,
                )
        except KeyboardInterrupt:
            for bar in bars:
                bar.close()
            bars.clear()
            done = sum(1 for k, _ in jobs if store.status(k) == DONE)  # on disk
            echo(
                f"interrupted: {done} of {len(jobs)} jobs stored in {store.root}; "
                "run the same sweep again to resume"
            )
            raise
        finally:
            for bar in bars:
                bar.close()

    status = _counts(sweep, jobs, records)
    ds = assemble(sweep, [k for k, _ in jobs], records)
    path = None
    if write_results:
        path = write_dataset(ds, results_path(store.root, sweep.format), sweep.format)
    elapsed = time.perf_counter() - t_start
    echo(
        f"{status} ({computed} computed, {n_skipped} reused) in {elapsed:.1f} s"
        + (f"; results in {path}" if path else "")
    )
    if status.failed:
        echo(f"{status.n_failed} failed job(s); rerun with --retry-failed (retry_failed=True):")
        for rec in status.failed[:20]:
            echo("  " + _describe(sweep, rec))
        if status.n_failed > 20:
            echo(f"  ... and {status.n_failed - 20} more (see the 'error' variable)")
    return SweepRun(status, computed, n_skipped, elapsed, ds, path)


def _describe(sweep: Sweep, record: Mapping[str, Any]) -> str:
    inputs = record.get("inputs", {})
    where = ", ".join(f"{k}={inputs.get(k)!r}" for k in sweep.swept)
    return f"{where}: {record.get('error', '?')}"


def _progress_bar(total: int, initial: int, name: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=name,
        unit="job",
        disable=not enabled,
        file=sys.stderr,
        dynamic_ncols=True,
    )


def _advance(bar: Any, record: Mapping[str, Any] | None) -> None:
    bar.update(1)
    if record is not None and record.get("status") == FAILED:
        bar.set_postfix_str(f"failed: {getattr(bar, '_failed', 0) + 1}", refresh=False)
        bar._failed = getattr(bar, "_failed", 0) + 1


def _run_dask(
    args: tuple[Any, ...],
    todo: list[tuple[str, dict[str, Any]]],
    version: str,
    store_root: str,
    run_id: str,
    accept: Callback,
    new_bar: Callable[[], Any],
    *,
    scheduler: str | None,
    client: Client | None,
    n_workers: int | None,
    batch_size: int | None,
    echo: Callable[[str], None],
) -> None:
    import logging

    import dask
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    own_client = client is None
    if client is None:
        if scheduler is not None:
            try:
                client = Client(scheduler)  # timeout: distributed.comm.timeouts.connect
            except (OSError, TimeoutError) as exc:
                raise ValueError(f"cannot connect to Dask scheduler {scheduler!r}: {exc}") from None
        else:
            dashboard = _has_bokeh()
            # Set before the worker processes spawn: they import the main module (e.g. the
            # CLI, hence NumPy and Numba) before a Nanny's ``env`` would apply.
            pre_spawn = {
                **dask.config.get("distributed.nanny.pre-spawn-environ", {}),
                **single_threaded_env(),
            }
            with dask.config.set({"distributed.nanny.pre-spawn-environ": pre_spawn}):
                cluster = LocalCluster(
                    n_workers=n_workers or default_workers(),
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0" if dashboard else None,
                    silence_logs=logging.ERROR,
                )
            client = Client(cluster)
            # Ctrl-C in a terminal reaches the whole process group: let the client alone
            # handle it (and close the cluster), rather than every worker with a traceback.
            client.register_plugin(_IgnoreSigint(), name="monolayer-ignore-sigint")
    try:
        n = len(client.scheduler_info().get("workers", {}))
        where = "local cluster" if cluster is not None else f"scheduler {client.scheduler.address}"
        echo(f"running {len(todo)} jobs on {where} ({n} workers now)")
        if _has_bokeh():
            echo(f"Dask dashboard: {client.dashboard_link}")
        else:
            echo("Dask dashboard: off (install bokeh to get it)")
        size = batch_size or auto_batch_size(len(todo), n)
        batches = [todo[i : i + size] for i in range(0, len(todo), size)]
        fut_list = client.map(
            execute_batch,
            batches,
            kind_func=args[0],
            kind=args[1],
            outputs=args[2],
            version=version,
            store_root=store_root,
            run_id=run_id,
            key=[f"monolayer-{args[1]}-{batch[0][0]}-{run_id[:8]}" for batch in batches],
            pure=False,
        )
        futures = {f.key: (f, batch) for f, batch in zip(fut_list, batches, strict=True)}
        del fut_list
        bar = new_bar()
        try:
            for fut in as_completed([f for f, _ in futures.values()]):
                _, batch = futures.pop(fut.key)
                try:
                    batch_records = fut.result()
                except Exception as exc:  # e.g. KilledWorker: a job crashed its workers
                    store = ResultStore(store_root)
                    batch_records = [
                        store.read(key) or _lost_record(key, args[1], point, version, run_id, exc)
                        for key, point in batch
                    ]
                fut.release()
                for record in batch_records:
                    accept(record)
                    _advance(bar, record)
        finally:
            if futures:
                client.cancel([f for f, _ in futures.values()])
    finally:
        if own_client:
            client.close()
        if cluster is not None:
            cluster.close()


class _IgnoreSigint(WorkerPlugin):
    """Worker plugin: ignore SIGINT in local worker processes (the client handles Ctrl-C)."""

    def setup(self, worker: Any) -> None:
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def _has_bokeh() -> bool:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return False
    return True
