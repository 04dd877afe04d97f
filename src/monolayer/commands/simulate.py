"""``monolayer simulate CONFIG.toml --out DIR [--resume]``: a free-boundary run from a TOML file.

Writes into DIR the time series (``timeseries.nc``), the ParaView series (``fields.pvd``),
checkpoints (``checkpoint.npz``), pictures and movies; ``--resume`` continues from the last
checkpoint, exactly. ``monolayer simulate --print-config`` writes the commented default
configuration.

The driver (:func:`run_config`, :func:`simulate`) is: read and check the configuration,
build the run with :meth:`Simulation.from_config <monolayer.freeboundary.Simulation.
from_config>` and its writers, check a checkpoint before touching any file, run with a
progress bar, draw the pictures from the files, and turn the outcome into an exit code.

Exit codes: 0 reached ``t_end``, 1 the simulation failed (outputs up to the last good state
written), 2 bad input (configuration, options, output folder, checkpoint; nothing is created),
3 stopped before ``t_end`` by a criterion (edge contact, ``max_steps``, ``wall_time_limit``,
``L1_max``), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).

Everything is checked before any file or folder is created: the configuration, the options,
the output folder (a directory, writable, no directory where an output file goes), and on
``--resume`` the checkpoint and the field series. One run at a time writes into a folder: a
lock (``DIR/.monolayer.lock``, held while the run goes on) refuses a second one.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path
from typing import Any

__all__ = [
    "register",
    "run",
    "run_config",
    "simulate",
    "RunFailed",
    "OutputFolderError",
    "EXIT_STOPPED",
]

#: Exit code of a run stopped before ``t_end`` by a criterion (contact, limits).
EXIT_STOPPED = 3

LOCK = ".monolayer.lock"


class RunFailed(RuntimeError):
    """The run stopped on a failure (message says why); outputs so far are on disk."""


class OutputFolderError(ValueError):
    """The output folder cannot be used (not a directory, not writable, in use)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    p = subparsers.add_parser(
        "simulate",
        help="free-boundary (ALE finite-element) simulation of the monolayer edge",
        description="Run a free-boundary simulation described by a TOML configuration; "
        "see --print-config for all keys and their defaults. Exit codes: 0 done, 1 failed "
        "(outputs up to the last good state written), 2 bad config or checkpoint, "
        "3 stopped before t_end by a criterion (contact, limits), "
        "130 Ctrl-C, 143 SIGTERM (resume with --resume).",
    )
    p.add_argument("config", nargs="?", help="TOML configuration file")
    p.add_argument(
        "--print-config", action="store_true", help="print the commented default config and exit"
    )
    p.add_argument(
        "--out",
        "--output",
        "-o",
        dest="output",
        metavar="DIR",
        help="output directory (overrides [output] directory)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue from DIR/checkpoint.npz (same config; [time] max_steps, "
        "wall_time_limit and t_end may be raised)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the run that DIR holds (a finished one, or one of another config); "
        "without it such a folder is refused",
    )
    p.add_argument(
        "--checkpoint-steps",
        type=int,
        metavar="N",
        help="checkpoint every N steps (overrides [output] checkpoint_every_steps; 0 = never)",
    )
    p.add_argument(
        "--checkpoint-seconds",
        type=float,
        metavar="M",
        help="checkpoint every M wall seconds (overrides [output] checkpoint_every_seconds)",
    )
    p.add_argument("--no-pictures", action="store_true", help="no pictures or movies")
    p.add_argument("--no-movies", action="store_true", help="pictures, but no movies")
    p.add_argument("--gif", action="store_true", help="GIF movies instead of mp4")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    # only for testing kill-and-resume: sleep this long after every accepted step
    p.add_argument("--step-delay", type=float, default=0.0, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler of ``monolayer simulate``; returns the exit code."""
    from monolayer.freeboundary.config import DEFAULT_CONFIG, load_config

    if args.print_config:
        sys.stdout.write(DEFAULT_CONFIG)
        return 0
    if not args.config:
        raise ValueError("give a CONFIG.toml (or --print-config)")
    _check_options(args)
    cfg = load_config(args.config)  # every check happens here, before any mesh

    import tqdm

    # a progress bar only on a terminal (not in log files or pipes)
    show = cfg.output.progress and not args.no_progress and sys.stderr.isatty()
    with tqdm.tqdm(
        total=cfg.t_end,
        disable=not show,
        unit="t",
        desc="simulate",
        bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}]",
    ) as bar:

        def progress(t: float, t_end: float) -> None:
            bar.update(t - bar.n)

        return simulate(
            cfg,
            args.output,
            resume=args.resume,
            overwrite=args.overwrite,
            checkpoint_every_steps=args.checkpoint_steps,
            checkpoint_every_seconds=args.checkpoint_seconds,
            pictures=False if args.no_pictures else None,
            movies=False if args.no_movies or args.no_pictures else None,
            force_gif=args.gif,
            progress=progress,
            step_delay=args.step_delay,
        )


def _check_options(args: argparse.Namespace) -> None:
    """Refuse option values that cannot work (before anything is created)."""
    steps = args.checkpoint_steps
    if steps is not None and steps < 0:
        raise ValueError(f"--checkpoint-steps must be >= 0 (0 = never), got {steps}")
    for name, value in (
        ("--checkpoint-seconds", args.checkpoint_seconds),
        ("--step-delay", args.step_delay),
    ):
        if value is not None and not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value}")
    if args.output is not None and not str(args.output).strip():
        raise ValueError("--out must name a directory, got an empty string")
    if args.resume and args.overwrite:
        raise ValueError("--resume continues the run in DIR, --overwrite replaces it: give one")


def check_output_folder(out: Path, cfg: Any) -> None:
    """Refuse an output folder that cannot be used, before anything is created in it."""
    from monolayer.commands.common import check_output_dir

    check_output_dir(str(out), "--out")  # a folder, or creatable in a writable one
    if out.is_dir() and not os.access(out, os.W_OK | os.X_OK):
        raise OutputFolderError(f"no permission to write in {str(out)!r}")
    opts = cfg.output
    names = [opts.timeseries, opts.steps, opts.edges, "checkpoint.npz", LOCK]
    if opts.vtk:
        names.append(f"{opts.vtk}.pvd")
    if opts.pictures:
        names += ["edges.png", "snapshot_final.png"]
    for name in filter(None, names):
        if (out / name).is_dir():
            raise OutputFolderError(
                f"{str(out / name)!r} is a directory where the run writes a file"
            )


def run_files(cfg: Any) -> list[str]:
    """The files of ``cfg``'s run in its output folder (the ParaView pieces aside)."""
    from monolayer.io.outputs import CHECKPOINT

    opts = cfg.output
    names = [opts.timeseries, opts.steps, opts.edges, CHECKPOINT]
    if opts.vtk:
        names.append(f"{opts.vtk}.pvd")
    return [n for n in names if n]


def check_folder_owner(out: Path, cfg: Any, *, resume: bool, overwrite: bool) -> None:
    """Refuse a folder that holds another run's outputs, unless ``overwrite`` (or ``resume``,
    which checks the checkpoint itself).

    A folder is owned by one run: one that holds a finished run, an unfinished run of this
    configuration (continue it with ``--resume``), a run of another configuration, or
    outputs without a checkpoint is refused, so that no result is replaced without a word.
    """
    from monolayer.io.checkpoint import load_checkpoint
    from monolayer.io.outputs import CHECKPOINT

    if resume or overwrite or not out.is_dir():
        return
    found = [n for n in run_files(cfg) if (out / n).exists()]
    if not found:
        return
    where = f"output folder {str(out)!r}"
    try:
        state, header = load_checkpoint(out / CHECKPOINT, with_metadata=True)
        same = header.get("metadata", {}).get("config") == cfg.text
        status = int(state.get("final_status", -1))
    except Exception:  # noqa: BLE001 - no readable checkpoint: the outputs still belong to a run
        raise OutputFolderError(
            f"{where} holds the outputs of another run ({', '.join(found)}); choose another "
            "--out, or give --overwrite to replace them"
        ) from None
    if not same:
        raise OutputFolderError(
            f"{where} holds a run of a different configuration; choose another --out, or "
            "give --overwrite to replace it"
        )
    if status == 0:
        raise OutputFolderError(
            f"{where} holds a finished run of this configuration; give --overwrite to run it "
            "again (or choose another --out)"
        )
    raise OutputFolderError(
        f"{where} holds an unfinished run of this configuration: continue it with --resume, "
        "or start again with --overwrite"
    )


def _clear_run(out: Path, cfg: Any) -> None:
    """``--overwrite``: remove the outputs a new run writes (and the old field pieces)."""
    import re

    for name in run_files(cfg):
        (out / name).unlink(missing_ok=True)
    if cfg.output.vtk:
        piece = re.compile(re.escape(cfg.output.vtk) + r"_\d{6}\.vtu")
        for path in out.iterdir():
            if piece.fullmatch(path.name) and path.is_file():
                path.unlink()


@contextmanager
def output_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.monolayer.lock`` for the run; a second run into ``out`` is refused."""
    import fcntl

    out.mkdir(parents=True, exist_ok=True)
    fd = os.open(out / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(fd, 64, 0).decode(errors="replace").strip() or "another process"
            raise OutputFolderError(
                f"output folder {str(out)!r} is in use by another run (pid {owner}); "
                "wait for it or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            (out / LOCK).unlink(missing_ok=True)  # the folder holds only the run's files
    finally:
        os.close(fd)  # releases the lock


def _check_field_series(out: Path, cfg: Any) -> None:
    """On resume: the ParaView series must be readable before anything is rewritten."""
    from monolayer.io.checkpoint import CheckpointError
    from monolayer.io.vtk import read_pvd

    pvd = out / f"{cfg.output.vtk}.pvd"
    if not cfg.output.vtk or not pvd.exists():
        return
    try:
        read_pvd(pvd)
    except Exception as exc:  # noqa: BLE001 - any parse error means the same to the user
        raise CheckpointError(
            f"cannot resume: {str(pvd)!r} is unreadable ({exc}); move it away to resume "
            "without the earlier field snapshots"
        ) from None


def _resume_state(out: Path, cfg: Any) -> dict[str, Any] | None:
    """The checkpoint to resume from (``None``: the run already reached ``t_end``)."""
    from monolayer.freeboundary.runstate import RunState
    from monolayer.io.checkpoint import CheckpointError, load_checkpoint
    from monolayer.io.outputs import CHECKPOINT

    ckpt = out / CHECKPOINT
    state, header = load_checkpoint(ckpt, with_metadata=True)
    old_text = header.get("metadata", {}).get("config")
    extended = False
    if old_text != cfg.text:
        why = _resume_change(old_text, cfg, float(state.get("t", math.nan)))
        if why:
            raise CheckpointError(
                f"{cfg.source!r} differs from the configuration of checkpoint {str(ckpt)!r} "
                f"({why}); resume with the same file (only [time] max_steps, "
                "wall_time_limit and t_end may be raised)"
            )
        extended = True
    if int(state.get("final_status", -1)) == 0 and not extended:  # reached t_end
        return None
    try:
        RunState.from_checkpoint(state)
    except ValueError as exc:
        raise CheckpointError(f"checkpoint {str(ckpt)!r} cannot be resumed: {exc}") from None
    return state


#: ``[time]`` keys that ``--resume`` may raise (``t_end_hours`` is ``t_end`` in hours).
RAISABLE = ("max_steps", "wall_time_limit", "t_end", "t_end_hours")


def _resume_change(old_text: Any, cfg: Any, t_now: float) -> str:
    """Why the checkpoint's configuration ``old_text`` cannot be continued under ``cfg``
    ("" if it can: the two differ only by a raise of :data:`RAISABLE` keys)."""
    import tomllib
    from dataclasses import replace

    import numpy as np

    from monolayer.freeboundary.config import parse_config

    if not isinstance(old_text, str):
        return "the checkpoint has no configuration"
    base = Path(cfg.source).parent if cfg.source != "config" else None
    try:
        old = parse_config(tomllib.loads(old_text), where="checkpoint", base=base, text=old_text)
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        return f"its configuration does not parse here: {exc}"
    keep = {key: getattr(cfg.time, key) for key in RAISABLE}
    for table in ("params", "physical", "geometry", "initial", "mesh", "solver", "contact"):
        if getattr(old, table) != getattr(cfg, table):
            return f"[{table if table != 'params' else 'parameters'}] differs"
    if old.output != cfg.output:
        return "[output] differs"
    if replace(old.time, **keep) != cfg.time:
        changed = [
            f.name
            for f in fields(cfg.time)
            if getattr(old.time, f.name) != getattr(cfg.time, f.name) and f.name not in keep
        ]
        return f"time.{changed[0]} differs" if changed else "[time] differs"
    a, b = old.edge_points, cfg.edge_points
    if (a is None) != (b is None) or (a is not None and not np.array_equal(a, b)):
        return "the initial edge file differs"

    def limit(value: float) -> float:
        return math.inf if value == 0 else float(value)

    for key in ("max_steps", "wall_time_limit"):
        if limit(getattr(cfg.time, key)) < limit(getattr(old.time, key)):
            return f"time.{key} is lowered from {getattr(old.time, key)!r}"
    if cfg.t_end < old.t_end:
        return f"t_end is lowered from {old.t_end:g}"
    if cfg.t_end != old.t_end and not cfg.t_end > t_now:
        return f"t_end = {cfg.t_end:g} is not after the checkpoint's t = {t_now:g}"
    return ""


def run_config(
    config: Any,
    out_dir: str | Path | None = None,
    *,
    resume: bool = False,
    overwrite: bool = False,
    checkpoint_every_steps: int | None = None,
    checkpoint_every_seconds: float | None = None,
    pictures: bool | None = None,
    movies: bool | None = None,
    force_gif: bool = False,
    progress: bool | Callable[[float, float], Any] = False,
    log: Any = None,
    step_delay: float = 0.0,
) -> Any:
    """Run a configuration with its outputs into ``out_dir`` (``monolayer simulate``).

    Parameters
    ----------
    config : path, TOML text, mapping or RunConfig
        The run (:func:`~monolayer.freeboundary.config.load_config`).
    out_dir : str or Path, optional
        Output directory (default: ``[output] directory``, relative to the working
        directory).
    resume : bool
        Continue from ``out_dir/checkpoint.npz``.
    overwrite : bool
        Replace the run ``out_dir`` holds; without it a folder that holds another run's
        outputs is refused (:func:`check_folder_owner`).
    checkpoint_every_steps, checkpoint_every_seconds : optional
        Checkpoint schedule (default: ``[output]`` of the config; 0 = off).
    pictures, movies : bool, optional
        Draw pictures / movies after the run (default: ``[output] pictures`` / ``movie``).
    force_gif : bool
        GIF instead of mp4.
    progress : bool or callable
        ``True``: print the time after every step; a callable is called as
        ``progress(t, t_end)`` (e.g. a tqdm update).
    log : file, optional
        Where messages go (default ``sys.stderr``).
    step_delay : float
        Sleep this long after every accepted step (only to test kill-and-resume).

    Returns
    -------
    SimulationResult
        Or ``None`` when resuming a run that had already finished.

    Raises
    ------
    ValueError
        Bad configuration.
    CheckpointError
        Nothing (or something unusable) to resume from.
    RunFailed
        The simulation failed; outputs up to the last good state are written.
    """
    from monolayer.freeboundary import Simulation
    from monolayer.freeboundary.config import load_config

    log = log or sys.stderr
    cfg = load_config(config)
    opts = cfg.output
    out = Path(out_dir) if out_dir is not None else Path(opts.directory)
    check_output_folder(out, cfg)
    check_folder_owner(out, cfg, resume=resume, overwrite=overwrite)
    state = _resume_state(out, cfg) if resume else None
    if resume and state is None:
        print(f"monolayer simulate: {out} already finished; nothing to resume", file=log)
        return None
    if resume:
        _check_field_series(out, cfg)
    sim = Simulation.from_config(cfg)  # argument checks (mesh size, ...) before any file
    with output_lock(out):
        if overwrite:
            _clear_run(out, cfg)
        return _run_locked(
            sim, cfg, out, state, log, checkpoint_every_steps, checkpoint_every_seconds,
            pictures, movies, force_gif, progress, step_delay,
        )  # fmt: skip


def _run_locked(
    sim: Any,
    cfg: Any,
    out: Path,
    state: dict[str, Any] | None,
    log: Any,
    checkpoint_every_steps: int | None,
    checkpoint_every_seconds: float | None,
    pictures: bool | None,
    movies: bool | None,
    force_gif: bool,
    progress: bool | Callable[[float, float], Any],
    step_delay: float,
) -> Any:
    """The run itself, with the output folder locked."""
    from monolayer.io.outputs import attach_config_outputs, record_crash

    opts = cfg.output
    outputs = attach_config_outputs(
        sim,
        out,
        resume_state=state,
        checkpoint_every_steps=checkpoint_every_steps,
        checkpoint_every_seconds=checkpoint_every_seconds,
    )
    contact = sim.stop_conditions.get("contact")
    if step_delay > 0:
        sim.add_callback("step_delay", lambda s: time.sleep(step_delay))
    print(f"monolayer simulate: {sim} -> {out}" + (" (resumed)" if state else ""), file=log)

    seen = [len(sim.state.events)]

    def show(t: float, t_end: float) -> None:
        for event in sim.state.events[seen[0] :]:  # changes of topology ([contact] merge)
            where = f"(x, y) = ({event['x']:.4g}, {event['y']:.4g})"
            print(f"monolayer simulate: {event['kind']} at t = {event['t']:.6g}, {where}", file=log)
        seen[0] = len(sim.state.events)
        if callable(progress):
            progress(t, t_end)
        elif progress:
            print(f"t = {t:.6g} / {t_end:.6g}", file=log)

    def draw() -> None:
        if not bool(opts.pictures if pictures is None else pictures):
            return
        if not (out / opts.timeseries).is_file():
            return
        from monolayer.plotting.runs import make_pictures

        length = cfg.physical.length_scale if cfg.physical is not None else None
        try:
            make_pictures(
                out,
                None if sim.shaped else sim.k,
                length,
                movies=bool(opts.movie if movies is None else movies),
                force_gif=force_gif,
                timeseries_name=opts.timeseries,
                fields_name=opts.vtk or "fields",
            )
        except Exception as exc:  # noqa: BLE001 - pictures never lose the run's data
            print(f"monolayer simulate: pictures failed: {exc}", file=log)

    t0 = time.perf_counter()
    try:
        result = sim.run(progress=show, resume=state)
    except Exception as exc:
        record_crash(sim, outputs, exc)
        draw()  # of what was written before the failure
        raise RunFailed(f"simulation aborted: {type(exc).__name__}: {exc}") from exc
    s = result.stats
    print(
        f"monolayer simulate: {result.message}; {s.get('steps')} steps "
        f"({s.get('rejected')} rejected), {s.get('remeshes')} remeshes, "
        f"{time.perf_counter() - t0:.1f} s; area budget: numerical "
        f"{s.get('area_numerical_max', 0.0):.2g}, residual {s.get('area_residual_max', 0.0):.2g} "
        f"of the area; output in {out}",
        file=log,
    )
    # the contacts of a run that was told to go on ([contact] mode = "record")
    recording = contact is not None and getattr(contact, "continue_on_contact", False)
    for t_c, res_c in contact.events if recording else ():
        print(f"monolayer simulate: contact recorded: {res_c.describe(t_c)}", file=log)
    if not str(result.message).startswith("interrupted"):  # Ctrl-C/SIGTERM: exit promptly
        draw()
    if result.status < 0:
        raise RunFailed(result.message)
    return result


def simulate(config: Any, out_dir: str | Path | None = None, **kwargs: Any) -> int:
    """:func:`run_config` with the exit codes of ``monolayer simulate``.

    SIGTERM (a batch system's stop) ends the run like Ctrl-C: the last accepted state is
    checkpointed and the outputs are complete up to it. Messages go to ``sys.stderr``.

    Returns
    -------
    int
        0 done (``t_end`` or a stop criterion, or nothing left to resume), 1 the simulation
        failed (outputs up to the last good state written), 2 bad configuration or
        checkpoint, 130 interrupted (Ctrl-C), 143 terminated (SIGTERM); resume the last two
        with ``--resume``.
    """
    from monolayer.io.checkpoint import CheckpointError

    terminated = []

    def terminate(signum: int, frame: Any) -> None:
        # a batch system's SIGTERM stops the run like Ctrl-C: last good state written
        terminated.append(signum)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, terminate)
    except ValueError:  # not in the main thread: leave SIGTERM alone
        previous = None
    interrupted = stopped = False
    try:
        result = run_config(config, out_dir, **kwargs)
        interrupted = result is not None and str(result.message).startswith("interrupted")
        stopped = result is not None and result.status > 0 and not interrupted
    except (ValueError, TypeError, CheckpointError, OSError) as exc:
        print(f"monolayer simulate: error: {exc}", file=sys.stderr)
        return 2
    except RunFailed as exc:
        print(f"monolayer simulate: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    if terminated or interrupted:  # the solver stopped cleanly, but the run is not complete
        word = "terminated" if terminated else "interrupted"
        print(f"monolayer simulate: {word}; {_resume_hint(config, out_dir)}", file=sys.stderr)
        return 128 + signal.SIGTERM if terminated else 130
    if stopped:
        print(
            f"monolayer simulate: stopped before t_end (exit code {EXIT_STOPPED}): "
            f"{result.message}",
            file=sys.stderr,
        )
        return EXIT_STOPPED
    return 0


def _resume_hint(config: Any, out_dir: str | Path | None) -> str:
    """``resume with --resume`` when a checkpoint exists, else say that none was written."""
    try:
        from monolayer.freeboundary.config import load_config

        cfg = load_config(config)
        out = Path(out_dir) if out_dir is not None else Path(cfg.output.directory)
        if (out / "checkpoint.npz").is_file():
            return "resume with --resume"
    except Exception:  # noqa: BLE001 - only a hint
        return "resume with --resume"
    return "no checkpoint was written yet: run again from the start"
