"""``monolayer spectrum``: the wavelength selection of a strip run (fingers, edge spectrum)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

TIMESERIES = "timeseries.nc"
PICTURE = "spectrum.png"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``spectrum`` subcommand."""
    p = subparsers.add_parser(
        "spectrum",
        help="wavelength selection of a strip run: finger count and edge spectrum over time",
        description="Read RUN_DIR/timeseries.nc of a strip run (monolayer simulate) and draw "
        "the fingers per wavelength 2W and the spectrogram log10|a_m| of the edge's cosine "
        "modes against time, with the most amplified wavenumber k_S,m of the linear theory "
        "(docs/freeboundary.md, Wavelength selection).",
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="output folder of a strip run")
    p.add_argument(
        "--out",
        metavar="PNG",
        default=None,
        help=f"picture to write (default RUN_DIR/{PICTURE}; PDF by extension)",
    )
    p.set_defaults(func=run_spectrum)


def run_spectrum(args: argparse.Namespace) -> int:
    """Handler: writes the picture, prints a summary; ValueError for bad input."""
    import xarray as xr

    from monolayer.commands.common import check_output_file, print_table

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"RUN_DIR {str(run_dir)!r} is not a folder")
    source = run_dir / TIMESERIES
    if not source.is_file():
        raise ValueError(f"no {TIMESERIES} in {str(run_dir)!r} (not a run folder?)")
    out = Path(args.out) if args.out is not None else run_dir / PICTURE
    check_output_file(str(out), "--out")
    with xr.open_dataset(source, engine="h5netcdf") as ds:
        ds = ds.load()
    kind = ds.attrs.get("geometry_kind")
    if kind in ("disc", "ring"):
        raise ValueError(
            f"{str(source)!r} is a {kind} run: the spectrum is of a strip's edge in x "
            "(use the disc pictures of monolayer simulate)"
        )
    if ds.sizes.get("t", 0) == 0:
        raise ValueError(f"{str(source)!r} holds no output times yet")

    from monolayer.analysis.spectrum import (
        dominant_wavenumber,
        finger_history,
        linear_most_amplified,
        mean_wavenumber,
        spectrum_history,
    )
    from monolayer.plotting.spectrum import wavelength_selection_figure

    k_linear = linear_most_amplified(ds)
    out.parent.mkdir(parents=True, exist_ok=True)
    wavelength_selection_figure(ds, out, linear_k=k_linear)
    fingers = finger_history(ds).values
    spectrum = spectrum_history(ds)
    peak = dominant_wavenumber(spectrum).values
    band = 3.0 * k_linear if math.isfinite(k_linear) else None  # as in the picture
    mean = mean_wavenumber(spectrum, band).values
    width = math.pi / float(ds.attrs["k"])
    t_last = float(ds["t"].values[-1])
    print_table(
        [
            ("k_S,m (linear theory)", k_linear, ""),
            ("fingers per 2W at k_S,m", k_linear * width / math.pi, ""),
            (f"fingers per 2W at t = {t_last:g}", float(fingers[-1]), ""),
            (f"largest mode at t = {t_last:g}", float(peak[-1]), "wavenumber"),
            (
                f"mean wavenumber at t = {t_last:g}",
                float(mean[-1]),
                "power-weighted, k <= 3 k_S,m" if band else "power-weighted",
            ),
            ("picture", str(out), ""),
        ]
    )
    return 0
