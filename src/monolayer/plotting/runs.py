"""Pictures and movies of a free-boundary run, drawn from its output files.

:func:`make_pictures` reads ``timeseries.nc`` and ``fields.pvd`` of a run directory (it
never recomputes physics) and writes ``edges.png``, ``snapshot_final.png`` and, on request,
``edges.mp4`` and ``fields.mp4`` (GIF without ffmpeg). Disc and ring runs (attribute
``geometry_kind``) are drawn by :func:`monolayer.plotting.discs.disc_pictures`.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.io.timeseries import edges_from_dataset
from monolayer.io.vtk import read_pvd

__all__ = ["make_pictures"]

TIMESERIES = "timeseries.nc"
FIELDS = "fields"


def make_pictures(
    out_dir: str | Path,
    k: float | None = None,
    length_scale: float | None = None,
    periods: int = 3,
    movies: bool = True,
    force_gif: bool = False,
    dpi: float = 80.0,
    timeseries_name: str = TIMESERIES,
    fields_name: str = FIELDS,
) -> list[Path]:
    """Pictures and movies of a run, read from ``timeseries.nc`` and ``fields.pvd``.

    Writes ``edges.png`` (all output times), ``snapshot_final.png`` (|u| and |p| at the last
    field snapshot) and, with ``movies``, ``edges.mp4`` and ``fields.mp4`` (GIF if ffmpeg is
    missing or ``force_gif``). ``k`` and ``length_scale`` default to the file attributes
    (``k``; ``length_scale_um`` of a run from physical parameters). A disc or ring run
    (``geometry_kind`` "disc" or "ring") goes to :func:`monolayer.plotting.discs.disc_pictures`
    (which ignores ``k`` and ``periods``: it shows the whole shape).

    Returns
    -------
    list of Path
        The files written.
    """
    import xarray as xr

    from monolayer.plotting.movies import write_movie
    from monolayer.plotting.snapshots import edges_figure, plot_edges, plot_snapshot_file

    out = Path(out_dir)
    with xr.open_dataset(out / timeseries_name, engine="h5netcdf") as ds:
        ds = ds.load()
    if ds.attrs.get("geometry_kind") in ("disc", "ring"):
        from monolayer.plotting.discs import disc_pictures

        return disc_pictures(
            out,
            length_scale,
            movies=movies,
            force_gif=force_gif,
            dpi=dpi,
            timeseries_name=timeseries_name,
            fields_name=fields_name,
        )
    k = float(ds.attrs["k"]) if k is None else float(k)
    if length_scale is None and "length_scale_um" in ds.attrs:
        length_scale = float(ds.attrs["length_scale_um"])
    edges = edges_from_dataset(ds)
    written: list[Path] = []
    if not edges:
        return written
    unit = "" if length_scale is None else " (um)"
    scale = length_scale or 1.0
    ymax = 1.05 * scale * max(float(np.nanmax(e[:, 1])) for e in edges.values())
    times = sorted(edges)
    tlim = (times[0], times[-1])
    written.append(plot_edges(edges, k, out / "edges.png", length_scale, periods, tlim=tlim))
    pvd = out / f"{fields_name}.pvd"
    entries = read_pvd(pvd) if pvd.is_file() else []

    def edge_at(t: float) -> NDArray[np.float64]:
        near = min(times, key=lambda s: abs(s - t))
        return edges[near]

    if entries:
        t_last, vtu = entries[-1]
        written.append(
            plot_snapshot_file(
                vtu,
                edge_at(t_last),
                k,
                out / "snapshot_final.png",
                length_scale,
                periods,
                title=f"t = {t_last:.4g}{unit and ''}",
            )
        )
    if movies:
        frames = [
            (
                lambda i=i: edges_figure(
                    {t: edges[t] for t in times[: i + 1]},
                    k,
                    length_scale,
                    periods,
                    tlim=tlim,
                    ylim=(0.0, ymax),
                )
            )
            for i in range(len(times))
        ]
        written.append(write_movie(frames, out / "edges.mp4", fps=5, force_gif=force_gif, dpi=dpi))
        if entries:
            import meshio

            umax = max(float(np.max(meshio.read(f).point_data["|u|"])) for _, f in entries)
            from monolayer.plotting.snapshots import snapshot_figure

            def field_frame(t: float, f: Path) -> Any:
                m = meshio.read(f)
                return snapshot_figure(
                    m.points[:, :2],
                    m.cells[0].data,
                    m.point_data["|u|"],
                    m.point_data["|p|"],
                    edge_at(t),
                    k,
                    length_scale,
                    periods,
                    title=f"t = {t:.4g}",
                    vmax={"speed": umax or 1.0, "polarity": 1.0},
                    ylim=(0.0, ymax),
                )

            frames = [functools.partial(field_frame, t, f) for t, f in entries]
            written.append(
                write_movie(frames, out / "fields.mp4", fps=5, force_gif=force_gif, dpi=dpi)
            )
    return written
