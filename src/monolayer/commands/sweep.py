"""``monolayer sweep SWEEP.toml``: run a parameter sweep on Dask (see ``docs/sweeps.md``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

DESCRIPTION = """\
Run the jobs of a sweep file on a local Dask cluster (default), an existing Dask scheduler
(--scheduler) or in this process (--serial). Each finished job is stored in DIR/jobs at
once; re-running the same command skips finished jobs. The results go to DIR/results.nc,
one dataset whose dimensions are the swept parameters.

Exit codes: 0 all jobs done, 1 some jobs failed (see --status, --retry-failed), 2 bad input,
130 interrupted (finished jobs are kept). Details: docs/sweeps.md."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand to the CLI's subparsers."""
    p = subparsers.add_parser(
        "sweep",
        help="run a parameter sweep (serial, local Dask cluster or existing scheduler)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("sweep_file", nargs="?", metavar="SWEEP.toml", help="the sweep file")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="sweep directory for job records and results.nc (default: out/<file stem>)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--serial", action="store_true", help="run in this process (debugging)")
    where.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="connect to a running Dask scheduler"
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    p.add_argument(
        "--batch",
        type=int,
        metavar="N",
        help="jobs per Dask task (default: automatic; tiny jobs are grouped)",
    )
    p.add_argument("--retry-failed", action="store_true", help="run failed jobs again")
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="run into a DIR that holds a different sweep (its results are replaced; stored "
        "jobs with the same inputs are reused); without it such a folder is refused",
    )
    p.add_argument(
        "--status", action="store_true", help="report done / failed / pending jobs, run nothing"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list-kinds", action="store_true", help="list the job kinds and exit")
    p.add_argument(
        "--max-jobs",
        type=int,
        metavar="N",
        default=None,
        help="refuse sweeps of more than N jobs, before any point is built (default "
        "$MONOLAYER_MAX_JOBS or 100,000; one range holds at most $MONOLAYER_MAX_POINTS "
        "or 10,000,000 values)",
    )
    p.set_defaults(func=run)


def default_out(sweep_file: str | Path) -> Path:
    """``out/<stem>`` for ``SWEEP.toml`` (in the current directory)."""
    return Path("out") / Path(sweep_file).stem


def check_sweep_folder(out: Path, spec: Any) -> None:
    """Refuse a sweep folder that holds a different sweep (its ``sweep.toml``).

    The same sweep again is the intended use (finished jobs are skipped); another one would
    replace the folder's ``results.nc`` and ``sweep.toml`` without a word.
    """
    from monolayer.sweep.spec import load_sweep

    stored = out / "sweep.toml"
    if not stored.is_file():
        return
    where = f"output folder {str(out)!r}"
    try:
        old = load_sweep(stored, max_jobs=sys.maxsize)
    except (ValueError, OSError, UnicodeDecodeError):
        raise ValueError(
            f"{where} holds a sweep whose sweep.toml does not parse; choose another --out, "
            "or give --overwrite to replace it"
        ) from None
    fields = ("kind", "fixed", "swept", "combine", "format")
    changed = [f for f in fields if getattr(old, f) != getattr(spec, f)]
    if changed:
        raise ValueError(
            f"{where} holds a different sweep ({changed[0]} differs: kind {old.kind!r}, "
            f"{' x '.join(f'{n} ({len(v)})' for n, v in old.swept.items()) or 'one point'}); "
            "choose another --out, or give --overwrite to replace its results"
        )


def run(args: argparse.Namespace) -> int:
    """Handle ``monolayer sweep``; returns the exit code (1 if jobs failed)."""
    from monolayer.sweep.kinds import available_kinds
    from monolayer.sweep.spec import load_sweep

    if args.list_kinds:
        for kind in available_kinds():
            params = ", ".join(
                p.name if p.required else f"{p.name}={p.default!r}"
                for p in kind.parameters.values()
            )
            print(f"{kind.name}({params}) -> {', '.join(kind.outputs)}")
            if kind.description:
                print(f"    {kind.description}")
        return 0
    if args.sweep_file is None:
        raise ValueError("give a sweep file (SWEEP.toml), or --list-kinds")
    for flag, value in (("--workers", args.workers), ("--batch", args.batch)):
        if value is not None and value < 1:
            raise ValueError(f"{flag} must be >= 1, got {value}")
    if args.workers is not None and (args.serial or args.scheduler):
        raise ValueError(
            "--workers sizes the local cluster; it cannot go with --serial/--scheduler"
        )
    from monolayer.commands.common import check_output_dir

    path = Path(args.sweep_file)
    if path.is_dir():
        raise ValueError(f"sweep file {str(path)!r} is a directory")
    if not path.is_file():
        raise FileNotFoundError(f"sweep file {str(path)!r} does not exist")
    out = Path(args.out) if args.out is not None else default_out(path)
    check_output_dir(str(out) if args.out is None else args.out, "--out")
    try:
        spec = load_sweep(path, max_jobs=args.max_jobs)
    except UnicodeDecodeError:
        raise ValueError(f"sweep file {str(path)!r} is not a text (UTF-8 TOML) file") from None

    if args.status:
        from monolayer.sweep.runner import sweep_status

        status = sweep_status(spec, out)
        print(f"{path} in {out}: {status}")
        for rec in status.failed[:50]:
            inputs = rec.get("inputs", {})
            where = ", ".join(f"{k}={inputs.get(k)!r}" for k in spec.swept)
            print(f"  failed: {where}: {rec.get('error', '?')}")
        if status.n_failed > 50:
            print(f"  ... and {status.n_failed - 50} more (variable 'error' of results.nc)")
        return 0

    if not args.overwrite:
        check_sweep_folder(out, spec)

    from monolayer.sweep.runner import run_sweep

    result = run_sweep(
        spec,
        out,
        serial=args.serial,
        scheduler=args.scheduler,
        n_workers=args.workers,
        batch_size=args.batch,
        retry_failed=args.retry_failed,
        progress=not args.no_progress,
        echo=lambda msg: print(msg, file=sys.stderr),
        max_jobs=args.max_jobs,
    )
    return 0 if result.status.n_failed == 0 else 1
