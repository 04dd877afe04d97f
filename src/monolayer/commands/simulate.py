"""``monolayer simulate CONFIG.toml``: run a free-boundary simulation from a TOML file.

``monolayer simulate --print-config`` writes the commented default configuration.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    p = subparsers.add_parser(
        "simulate",
        help="free-boundary (ALE finite-element) simulation of the monolayer edge",
        description="Run a free-boundary simulation described by a TOML configuration; "
        "see --print-config for all keys and their defaults.",
    )
    p.add_argument("config", nargs="?", help="TOML configuration file")
    p.add_argument(
        "--print-config", action="store_true", help="print the commented default config and exit"
    )
    p.add_argument("--output", "-o", help="output directory (overrides [output] directory)")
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

    from monolayer.freeboundary import Simulation
    from monolayer.freeboundary.output import EdgeWriter, TimeseriesWriter, VTKWriter
    from monolayer.freeboundary.schedules import AtEnd, TimeInterval, WallTimeInterval

    out = cfg.output
    directory = Path(args.output or out["directory"])
    directory.mkdir(parents=True, exist_ok=True)
    meta: dict[str, object] = {"config_file": str(args.config)}
    if cfg.physical is not None:
        meta.update({f"physical_{k}": v for k, v in cfg.physical.to_dict().items()})
        meta["time_scale_hours"] = cfg.physical.time_scale
        meta["length_scale_um"] = cfg.physical.length_scale
    sim = Simulation(cfg.params, metadata=meta, **cfg.simulation_kwargs())
    times = cfg.output_times()
    if out["timeseries"]:
        sim.add_writer("timeseries", TimeseriesWriter(directory / out["timeseries"]), AtEnd())
    if out["steps"]:
        # every accepted step; rewritten every 30 s of wall time so long runs leave
        # partial results on disk
        sim.add_writer(
            "steps",
            TimeseriesWriter(directory / out["steps"], every_step=True),
            WallTimeInterval(30.0),
        )
    if out["edges"]:
        sim.add_writer("edges", EdgeWriter(directory / out["edges"]), AtEnd())
    if out["vtk"]:
        interval = cfg.t_end / max(1, len(times) - 1)
        sim.add_writer("vtk", VTKWriter(directory / out["vtk"]), TimeInterval(interval))
    print(f"monolayer simulate: {sim}", file=sys.stderr)
    show = out["progress"] and not args.no_progress
    with tqdm.tqdm(
        total=cfg.t_end,
        disable=not show,
        unit="t",
        desc="simulate",
        bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}]",
    ) as bar:

        def progress(t: float, t_end: float) -> None:
            bar.update(t - bar.n)

        result = sim.run(cfg.t_end, output_times=times, progress=progress)
    s = result.stats
    print(
        f"monolayer simulate: {result.message}; {s['steps']} steps "
        f"({s['rejected']} rejected), {s['remeshes']} remeshes, {s['wall_time']:.1f} s; "
        f"output in {directory}",
        file=sys.stderr,
    )
    return 0 if result.status >= 0 else 1
