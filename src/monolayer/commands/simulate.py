"""``monolayer simulate CONFIG.toml --out DIR [--resume]``: a free-boundary run from a TOML file.

Writes into DIR the time series (``timeseries.nc``), the ParaView series (``fields.pvd``),
checkpoints (``checkpoint.npz``), pictures and movies; ``--resume`` continues from the last
checkpoint. All of it is :func:`monolayer.freeboundary_io.simulate`; this module only parses.
``monolayer simulate --print-config`` writes the commented default configuration.

Exit codes: 0 done, 1 the simulation failed (outputs up to the last good state written), 2 bad
configuration or checkpoint, 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    p = subparsers.add_parser(
        "simulate",
        help="free-boundary (ALE finite-element) simulation of the monolayer edge",
        description="Run a free-boundary simulation described by a TOML configuration; "
        "see --print-config for all keys and their defaults. Exit codes: 0 done, 1 failed "
        "(outputs up to the last good state written), 2 bad config or checkpoint, "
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
        "--resume", action="store_true", help="continue from DIR/checkpoint.npz (same config)"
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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler of ``monolayer simulate``; returns the exit code."""
    from monolayer.freeboundary.config import DEFAULT_CONFIG, load_config

    if args.print_config:
        sys.stdout.write(DEFAULT_CONFIG)
        return 0
    if not args.config:
        raise ValueError("give a CONFIG.toml (or --print-config)")
    cfg = load_config(args.config)  # every check happens here, before any mesh

    import tqdm

    from monolayer.freeboundary_io import simulate

    show = cfg.output["progress"] and not args.no_progress
    with tqdm.tqdm(
        total=cfg.t_end,
        disable=not show,
        unit="t",
        desc="simulate",
        bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}]",
    ) as bar:

        def progress(t: float, t_end: float) -> None:
            bar.update(t - bar.n)

        options: dict[str, Any] = {
            "resume": args.resume,
            "checkpoint_every_steps": args.checkpoint_steps,
            "checkpoint_every_seconds": args.checkpoint_seconds,
            "pictures": False if args.no_pictures else None,
            "movies": False if args.no_movies or args.no_pictures else None,
            "force_gif": args.gif,
            "progress": progress,
        }
        return simulate(args.config, args.output, **options)
