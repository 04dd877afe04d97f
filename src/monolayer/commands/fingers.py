"""``monolayer fingers``: the finger statistics of a run (count, lengths, widths, tilts)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

TIMESERIES = "timeseries.nc"
PICTURE = "fingers.png"

#: Columns of the table: (variable, header, is a length).
COLUMNS = (
    ("count", "count", False),
    ("count_per_period", "per_2W", False),
    ("length_median", "length_median", True),
    ("length_max", "length_max", True),
    ("width_mean", "width_mean", True),
    ("spacing_mean", "spacing_mean", True),
    ("tilt_abs_mean", "|tilt|_mean [deg]", False),
    ("front_mean", "front_mean", True),
    ("roughness", "roughness", True),
)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fingers`` subcommand."""
    p = subparsers.add_parser(
        "fingers",
        help="finger statistics of a run: count, lengths, widths, spacings, tilts over time",
        description="Read RUN_DIR/timeseries.nc of a strip run (monolayer simulate), measure "
        "the fingers of the edge at every output time (monolayer.analysis.fingers: a finger "
        "is a crest standing more than PROMINENCE above the troughs on both its sides; its "
        "length runs from its tip to the line joining those troughs) and print a table and "
        "draw them against time. Lengths are in um when the run has physical units.",
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="output folder of a run")
    p.add_argument(
        "--prominence",
        type=float,
        default=None,
        metavar="D",
        help="threshold of a crest in the run's length unit (default 4 times each edge's "
        "median point spacing)",
    )
    p.add_argument(
        "--plot",
        metavar="PNG",
        default=None,
        help=f"picture to write (default RUN_DIR/{PICTURE}; PDF by extension)",
    )
    p.add_argument(
        "--out",
        metavar="FILE.nc",
        default=None,
        help="also write the statistics (per time and per finger) as NetCDF",
    )
    p.set_defaults(func=run_fingers)


def run_fingers(args: argparse.Namespace) -> int:
    """Handler: prints the table, writes the picture (and the NetCDF file)."""
    import xarray as xr

    from monolayer.commands.common import check_output_file

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"RUN_DIR {str(run_dir)!r} is not a folder")
    source = run_dir / TIMESERIES
    if not source.is_file():
        raise ValueError(f"no {TIMESERIES} in {str(run_dir)!r} (not a run folder?)")
    if args.prominence is not None and not (
        math.isfinite(args.prominence) and args.prominence >= 0
    ):
        raise ValueError(f"prominence must be a finite number >= 0, got {args.prominence}")
    picture = Path(args.plot) if args.plot is not None else run_dir / PICTURE
    check_output_file(str(picture), "--plot")
    check_output_file(args.out, "--out")
    with xr.open_dataset(source, engine="h5netcdf") as ds:
        ds = ds.load()
    if ds.sizes.get("t", 0) == 0:
        raise ValueError(f"{str(source)!r} holds no output times yet")

    from monolayer.analysis.finger_runs import finger_statistics_dataset
    from monolayer.plotting.fingers import finger_statistics_figure

    stats = finger_statistics_dataset(ds, args.prominence)
    picture.parent.mkdir(parents=True, exist_ok=True)
    finger_statistics_figure(stats, picture)
    if args.out is not None:
        from monolayer.io.netcdf import save_dataset

        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        save_dataset(stats, args.out)
    print_finger_table(stats)
    print(f"picture: {picture}")
    if args.out is not None:
        print(f"statistics: {args.out}")
    return 0


def print_finger_table(stats: Any) -> None:
    """One line per output time: the per-time summaries (lengths in um with a length scale)."""
    ell = stats.attrs.get("length_scale_um")
    hours = stats.attrs.get("time_scale_h")
    scale = float(ell) if ell is not None else 1.0
    unit = " [um]" if ell is not None else ""
    head = ["t"] + (["hours"] if hours is not None else [])
    head += [h + (unit if is_length else "") for _, h, is_length in COLUMNS]
    rows = []
    for i, t in enumerate(stats["t"].values):
        row = [f"{float(t):.6g}"] + ([f"{float(t) * float(hours):.4g}"] if hours else [])
        for name, _, is_length in COLUMNS:
            v = float(stats[name].values[i])
            if not math.isfinite(v):
                row.append("nan")
            elif name.startswith("count"):
                row.append(f"{v:.0f}")
            else:
                row.append(f"{v * scale if is_length else v:.4g}")
        rows.append(row)
    widths = [max(len(h), *(len(r[j]) for r in rows)) for j, h in enumerate(head)]
    print("  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)).rstrip())
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    delta = [float(d) for d in stats["prominence"].values if math.isfinite(float(d))]
    ok = np.array(delta)
    if ok.size:
        lo, hi = float(ok.min()) * scale, float(ok.max()) * scale
        text = f"{lo:.4g}" if lo == hi else f"{lo:.4g} to {hi:.4g}"
        print(f"prominence threshold: {text}{unit or ' (run length unit)'}")
