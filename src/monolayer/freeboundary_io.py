"""Outputs, checkpoints and pictures of a free-boundary run (``monolayer simulate``).

``run_config(CONFIG.toml, out_dir)`` runs a :class:`~monolayer.freeboundary.Simulation`
with, in ``out_dir``:

* ``timeseries.nc``: every solver diagnostic and the edge curve at each output time
  (:mod:`monolayer.io.timeseries`), rewritten atomically at each output time, with the
  parameters, numerics, package version and finally ``status``/``message`` as attributes;
* ``fields.pvd`` and ``fields_NNNNNN.vtu``: ``u``, ``|u|``, ``p``, ``|p|`` and the stress on
  the moving, remeshed mesh at each output time (:mod:`monolayer.io.vtk`);
* ``checkpoint.npz``: an atomic checkpoint every ``N`` steps and every ``M`` wall seconds
  (:mod:`monolayer.io.checkpoint`), and once more when the run stops;
* ``steps.nc`` (diagnostics at every accepted step) and, when asked for, ``edges.nc`` (the
  edge curves alone), written before every checkpoint and at the end;
* ``edges.png``, ``snapshot_final.png`` (mirrored over ``periods`` wavelengths, in um when
  the run has physical parameters), ``edges.mp4`` and ``fields.mp4`` (GIF without ffmpeg),
  drawn from the files above after the run (:func:`make_pictures`).

File names, the checkpoint schedule and whether pictures and movies are drawn come from the
``[output]`` table of the configuration (:mod:`monolayer.freeboundary.config`).

``run_config(..., resume=True)`` continues from ``checkpoint.npz``. Exact continuation needs
two methods of the simulation (see :data:`RESTART_PROTOCOL`, implemented by
:class:`~monolayer.freeboundary.Simulation`); without them checkpoints are written with
``resumable = False`` and resuming stops with a message saying so.

Any failure stops the run with a specific message and a non-zero exit code: the timeseries
file then carries ``status = "failed"`` and the last good edge, and every file written so
far stays readable (all writes are atomic).

Run as ``monolayer simulate CONFIG.toml --out DIR [--resume]`` (or ``python -m
monolayer.freeboundary_io CONFIG.toml --out DIR [--resume]``). Exit codes:
0 reached ``t_end`` (or a stop criterion), 1 the simulation failed, 2 bad configuration or
checkpoint, 143 stopped by SIGTERM (cleanly, with a final checkpoint: resume it), 130
interrupted outside the time loop.
"""

from __future__ import annotations

import argparse
import functools
import math
import signal
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.io.checkpoint import (
    CheckpointError,
    CheckpointSchedule,
    load_checkpoint,
    save_checkpoint,
)
from monolayer.io.timeseries import TimeseriesRecorder, edges_from_dataset
from monolayer.io.vtk import PVDWriter, extract_fields, read_pvd

__all__ = [
    "RESTART_PROTOCOL",
    "AtOutputTimes",
    "TimeseriesOutput",
    "FieldsOutput",
    "CheckpointOutput",
    "StepsOutput",
    "EdgesOutput",
    "Outputs",
    "attach_outputs",
    "supports_restart",
    "make_pictures",
    "run_config",
    "simulate",
    "main",
]

TIMESERIES = "timeseries.nc"
FIELDS = "fields"
CHECKPOINT = "checkpoint.npz"
STEPS = "steps.nc"

#: What :func:`run_config` needs from the simulation to resume exactly.
RESTART_PROTOCOL = """\
sim.checkpoint_state() -> dict
    Called by a writer after an accepted step. Everything needed to continue exactly as the
    uninterrupted run continues from this point: t, n_steps, the controller's next trial
    step dt, the reference edge of the current mesh (the curve it was built from) and the
    displacement state y on it, the FSAL derivative f = F(y), the error scale, counters
    (rejected, evaluations, remeshes), the diagnostic rows so far and the output edges.
    Arrays, scalars, strings, lists and dicts only (io.checkpoint stores them bit-exactly).
sim.run(t_end, output_times=None, progress=None, restart=state)
    Rebuild the mesh from the reference edge (netgen is deterministic), set_state(y), take
    f, dt and the counters and histories from ``state``, and enter the loop where the
    writers returned (stop checks, then the remesh check, then the next step).
"""


def supports_restart(sim: Any) -> bool:
    """Whether ``sim`` implements :data:`RESTART_PROTOCOL`."""
    import inspect

    if not callable(getattr(sim, "checkpoint_state", None)):
        return False
    try:
        return "restart" in inspect.signature(sim.run).parameters
    except (TypeError, ValueError):
        return False


@dataclass
class AtOutputTimes:
    """Schedule firing when the simulation time is one of ``times`` (the solver steps onto them).

    Parameters
    ----------
    times : array
        Output times.
    """

    times: NDArray[np.float64]

    def __post_init__(self) -> None:
        self.times = np.unique(np.asarray(self.times, dtype=float))

    def matches(self, t: float) -> bool:
        return bool(np.any(np.abs(self.times - t) <= 1e-12 * max(1.0, abs(t))))

    def __call__(self, sim: Any) -> bool:
        return self.matches(float(sim.t))


def _attrs(sim: Any, extra: dict[str, Any]) -> dict[str, Any]:
    """Dataset attributes of the solver (parameters, numerics, version) plus ``extra``."""
    attrs = dict(sim.timeseries_so_far().attrs) if hasattr(sim, "timeseries_so_far") else {}
    if not attrs:
        from monolayer import __version__

        attrs = {"monolayer_version": __version__}
    attrs.update(extra)
    return attrs


def _last_row(sim: Any) -> dict[str, float]:
    """The solver's diagnostics of the last accepted step (its own row, not recomputed)."""
    last = getattr(sim, "last_record", None)  # a public accessor, when the solver has one
    if callable(last):
        return {k: float(v) for k, v in last().items() if k != "t"}
    rows = getattr(sim, "_rows", None)
    if rows:  # O(1); timeseries_so_far() rebuilds the whole history (O(steps) per output)
        return {k: float(v) for k, v in rows[-1].items() if k != "t"}
    ds = sim.timeseries_so_far()
    return {k: float(ds[k].values[-1]) for k in ds.data_vars}


class TimeseriesOutput:
    """Writer of ``timeseries.nc``: diagnostics and edge at each output time, then the result.

    The file is rewritten atomically at an output time when ``min_interval`` wall seconds
    have passed since the last write (0: at every output time), and always by :meth:`flush`
    (called before every checkpoint, so the file holds every output up to the checkpoint
    time) and at the end. ``close`` merges the solver's final time series (the authoritative
    rows and edges at the output times) and stores ``status``, ``message``, statistics and
    the last good edge (``last_edge_x``, ``last_edge_y`` at ``last_t``).
    """

    def __init__(
        self,
        path: str | Path,
        outputs: AtOutputTimes,
        attrs: dict[str, Any] | None = None,
        recorder: TimeseriesRecorder | None = None,
        min_interval: float = 0.0,
    ) -> None:
        self.path = Path(path)
        self.outputs = outputs
        self.extra = dict(attrs or {})
        self.recorder = recorder
        self.min_interval = float(min_interval)
        self._last_write = -math.inf
        self._dirty = False

    def flush(self) -> None:
        """Write the file now if it lacks recorded output times."""
        if self._dirty and self.recorder is not None:
            self.recorder.write()
            self._dirty = False
            self._last_write = time.monotonic()

    def _ensure(self, sim: Any) -> TimeseriesRecorder:
        if self.recorder is None:
            from monolayer.freeboundary.simulation import DIAGNOSTICS

            self.recorder = TimeseriesRecorder(self.path, _attrs(sim, self.extra), DIAGNOSTICS)
        return self.recorder

    def write(self, sim: Any) -> None:
        rec = self._ensure(sim)
        if not rec.times and self.outputs.matches(0.0) and sim.t > 0:
            # writers first run after the first step: record t = 0 from the solver's rows
            ds = sim.timeseries_so_far()
            row0 = {k: float(ds[k].values[0]) for k in ds.data_vars}
            rec.append(0.0, row0, sim.initial_edge.points, write=False)
            self._dirty = True
        if rec.times and not sim.t > rec.times[-1]:
            return
        rec.append(float(sim.t), _last_row(sim), sim.disc.edge_points(), write=False)
        self._dirty = True
        if time.monotonic() - self._last_write >= self.min_interval:
            self.flush()

    def close(self, sim: Any, result: Any) -> None:
        rec = self._ensure(sim)
        ds = result.timeseries
        diag = list(ds.data_vars)
        edges = result.edges
        for i, t in enumerate(ds["t"].values):
            if float(t) in edges:  # the solver's rows and edges at its output times
                rec.put(float(t), {k: float(ds[k].values[i]) for k in diag}, edges[float(t)])
        stats = getattr(result, "stats", {}) or {}
        status = "ok" if result.status == 0 else ("stopped" if result.status > 0 else "failed")
        rec.attrs.update(
            status=status,
            message=str(result.message),
            steps=int(stats.get("steps", -1)),
            rejected=int(stats.get("rejected", -1)),
            remeshes=int(stats.get("remeshes", -1)),
            wall_time=float(stats.get("wall_time", math.nan)),
        )
        ds_out = rec.dataset()
        last = np.asarray(result.edge.points, dtype=float)
        ds_out["last_edge_x"] = ("last_point", last[:, 0], {"long_name": "last good edge x"})
        ds_out["last_edge_y"] = ("last_point", last[:, 1], {"long_name": "last good edge y"})
        ds_out.attrs["last_t"] = float(result.t)
        from monolayer.io.timeseries import write_netcdf_atomic

        write_netcdf_atomic(ds_out, self.path)
        self._dirty = False


class FieldsOutput:
    """Writer of the ParaView series ``fields.pvd`` (a ``.vtu`` per call) on the current mesh."""

    def __init__(self, directory: str | Path, name: str = FIELDS, **kwargs: Any) -> None:
        self.pvd = PVDWriter(directory, name, **kwargs)
        self.last_t: float | None = None

    @staticmethod
    def snapshot(sim: Any) -> Any:
        """Extract the fields of the simulation's current state (see :func:`extract_fields`)."""
        d = sim.disc
        return extract_fields(d.mesh, d.fields.p, d.fields.u, sim.params.alpha, time=sim.t)

    def write(self, sim: Any) -> None:
        if self.last_t is not None and not sim.t > self.last_t:
            return
        self.pvd.write(self.snapshot(sim))
        self.last_t = float(sim.t)

    def close(self, sim: Any, result: Any) -> None:
        return None


class CheckpointOutput:
    """Writer of ``checkpoint.npz`` (atomic) on a :class:`CheckpointSchedule`, and at the end.

    Uses ``sim.checkpoint_state()`` when the simulation implements
    :data:`RESTART_PROTOCOL`; otherwise stores what it can see (time, step count, current
    and reference edge) with ``resumable = False``.
    """

    def __init__(
        self,
        path: str | Path,
        metadata: dict[str, Any] | None = None,
        before_save: Any = None,
    ) -> None:
        self.path = Path(path)
        self.metadata = dict(metadata or {})
        self.before_save = before_save
        self.count = 0

    def state(self, sim: Any) -> dict[str, Any]:
        if supports_restart(sim):
            state = dict(sim.checkpoint_state())
            state.setdefault("resumable", True)
        else:
            d = sim.disc
            state = {
                "t": float(sim.t),
                "n_steps": int(sim.n_steps),
                "edge": np.asarray(d.edge_points(), dtype=float),
                "edge_ref": np.asarray(d.edge0.points, dtype=float),
                "resumable": False,
            }
        return state

    def write(self, sim: Any) -> None:
        if self.before_save is not None:
            self.before_save()  # outputs up to this time are on disk before the checkpoint
        save_checkpoint(self.path, self.state(sim), metadata=self.metadata)
        self.count += 1

    def close(self, sim: Any, result: Any) -> None:
        if sim.disc is None:
            return
        state = self.state(sim)
        state["final_status"] = int(result.status)
        state["final_message"] = str(result.message)
        save_checkpoint(self.path, state, metadata=self.metadata)
        self.count += 1


def _status(code: int) -> str:
    return "ok" if code == 0 else ("stopped" if code > 0 else "failed")


class StepsOutput:
    """Writer of ``steps.nc``: the diagnostics of every accepted step (``sim.timeseries_so_far``).

    Rewritten atomically by :meth:`flush` (before a checkpoint, at most every
    ``min_interval`` wall seconds: the file grows with the run) and at the end, with
    ``status`` and ``message`` of the run. A resumed run rewrites it from the rows in the
    checkpoint, so a file lagging behind the last checkpoint loses nothing.
    """

    def __init__(
        self, path: str | Path, attrs: dict[str, Any] | None = None, min_interval: float = 30.0
    ) -> None:
        self.path = Path(path)
        self.extra = dict(attrs or {})
        self.min_interval = float(min_interval)
        self.sim: Any = None
        self._last_write = -math.inf

    def flush(self) -> None:
        if self.sim is None or time.monotonic() - self._last_write < self.min_interval:
            return
        from monolayer.io.timeseries import write_netcdf_atomic

        ds = self.sim.timeseries_so_far()
        ds.attrs.update({**self.extra, "status": "running"})
        write_netcdf_atomic(ds, self.path)
        self._last_write = time.monotonic()

    def write(self, sim: Any) -> None:
        self.sim = sim

    def close(self, sim: Any, result: Any) -> None:
        from monolayer.io.timeseries import write_netcdf_atomic

        ds = result.steps
        ds.attrs.update(
            {**self.extra, "status": _status(result.status), "message": str(result.message)}
        )
        write_netcdf_atomic(ds, self.path)


class EdgesOutput:
    """Writer of a separate edge file ``x(t, point)``, ``y(t, point)`` (NaN-padded) at the end.

    The same curves are in ``timeseries.nc``; this file is for ``[output] edges = "..."``.
    """

    def __init__(self, path: str | Path, attrs: dict[str, Any] | None = None) -> None:
        self.path = Path(path)
        self.extra = dict(attrs or {})

    def write(self, sim: Any) -> None:
        return None

    def close(self, sim: Any, result: Any) -> None:
        import xarray as xr

        from monolayer.io.timeseries import write_netcdf_atomic

        edges = {float(t): np.asarray(e, dtype=float) for t, e in result.edges.items()}
        times = sorted(edges)
        n = max((len(edges[t]) for t in times), default=0)
        x = np.full((len(times), n), np.nan)
        y = np.full((len(times), n), np.nan)
        for i, t in enumerate(times):
            x[i, : len(edges[t])] = edges[t][:, 0]
            y[i, : len(edges[t])] = edges[t][:, 1]
        counts = np.array([len(edges[t]) for t in times], dtype=np.int64)
        ds = xr.Dataset(
            {
                "x": (("t", "point"), x, {"long_name": "edge x (NaN-padded)"}),
                "y": (("t", "point"), y, {"long_name": "edge y (NaN-padded)"}),
                "n_points": ("t", counts, {"long_name": "edge points at this time"}),
            },
            coords={"t": np.array(times, dtype=float)},
            attrs={
                **dict(result.timeseries.attrs),
                **self.extra,
                "status": _status(result.status),
                "message": str(result.message),
            },
        )
        write_netcdf_atomic(ds, self.path)


@dataclass
class Outputs:
    """The writers attached by :func:`attach_outputs`."""

    directory: Path
    timeseries: TimeseriesOutput
    fields: FieldsOutput | None
    checkpoint: CheckpointOutput | None
    schedule: CheckpointSchedule | None
    info: dict[str, Any] = field(default_factory=dict)
    steps: StepsOutput | None = None
    edges: EdgesOutput | None = None


def attach_outputs(
    sim: Any,
    out_dir: str | Path,
    output_times: Sequence[float] | NDArray[np.float64],
    *,
    fields: bool = True,
    checkpoint_every_steps: int | None = 50,
    checkpoint_every_seconds: float | None = 600.0,
    attrs: dict[str, Any] | None = None,
    metadata: dict[str, Any] | None = None,
    resume_state: dict[str, Any] | None = None,
    timeseries_min_interval: float = 5.0,
    timeseries_name: str = TIMESERIES,
    fields_name: str = FIELDS,
    steps_name: str | None = None,
    edges_name: str | None = None,
) -> Outputs:
    """Attach the time-series, field and checkpoint writers to ``sim``.

    Parameters
    ----------
    sim : Simulation
        The simulation (writers are added with ``sim.add_writer``).
    out_dir : str or Path
        Output directory (created).
    output_times : array
        Times of the time series and field snapshots (pass the same to ``sim.run``).
    fields : bool
        Write the ParaView series.
    checkpoint_every_steps, checkpoint_every_seconds : optional
        Checkpoint schedule (both ``None``: only the final checkpoint).
    attrs : dict, optional
        Extra attributes of ``timeseries.nc`` (e.g. physical parameters).
    metadata : dict, optional
        JSON header entries of the checkpoints (e.g. the configuration text).
    resume_state : dict, optional
        The checkpoint being resumed: earlier outputs up to its time are kept.
    timeseries_min_interval : float
        Rewrite ``timeseries.nc`` at most this often (wall seconds; 0: at every output
        time); it is always written before a checkpoint and at the end.
    timeseries_name, fields_name : str
        File name of the time series and name of the ParaView series (``NAME.pvd``).
    steps_name, edges_name : str, optional
        Also write the diagnostics of every step / the edge curves alone to these files.

    Returns
    -------
    Outputs
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    times = AtOutputTimes(np.asarray(output_times, dtype=float))
    recorder = None
    t_resume = None if resume_state is None else float(resume_state["t"])
    if t_resume is not None and (out / timeseries_name).is_file():
        recorder = TimeseriesRecorder.load(out / timeseries_name)
        recorder.truncate(t_resume)
        recorder.attrs.update(status="running", message=f"resumed at t = {t_resume:.6g}")
    ts = TimeseriesOutput(out / timeseries_name, times, attrs, recorder, timeseries_min_interval)
    sim.add_writer("timeseries", ts, times)
    from monolayer.freeboundary.schedules import AtEnd, IterationInterval

    flushes = [ts.flush]
    steps = None
    if steps_name:
        steps = StepsOutput(out / steps_name, attrs)
        sim.add_writer("steps", steps, IterationInterval(1))
        flushes.append(steps.flush)
    edges = None
    if edges_name:
        edges = EdgesOutput(out / edges_name, attrs)
        sim.add_writer("edges", edges, AtEnd())
    fw = None
    if fields:
        fw = FieldsOutput(out, fields_name, resume_time=t_resume, attrs=attrs)
        if t_resume is not None:
            fw.last_t = t_resume if fw.pvd.entries else None
        sim.add_writer("fields", fw, times)
    sched = None

    def before_save() -> None:
        for flush in flushes:
            flush()

    ck = CheckpointOutput(out / CHECKPOINT, metadata, before_save=before_save)
    if checkpoint_every_steps is not None or checkpoint_every_seconds is not None:
        sched = CheckpointSchedule(checkpoint_every_steps, checkpoint_every_seconds)
        sim.add_writer("checkpoint", ck, sched)
    else:
        sim.add_writer("checkpoint", ck, AtEnd())
    return Outputs(out, ts, fw, ck, sched, {"resumed_from": t_resume}, steps, edges)


# --- pictures ---------------------------------------------------------------------------------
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
    (``k``; ``length_scale_um`` of a run from physical parameters).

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
    k = float(ds.attrs["k"]) if k is None else float(k)
    if length_scale is None and "length_scale_um" in ds.attrs:
        length_scale = float(ds.attrs["length_scale_um"])
    edges = edges_from_dataset(ds)
    written: list[Path] = []
    if not edges:
        return written
    unit = "" if length_scale is None else " (um)"
    scale = length_scale or 1.0
    ymax = 1.05 * scale * max(float(e[:, 1].max()) for e in edges.values())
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


# --- running a configuration --------------------------------------------------------------------
class RunFailed(RuntimeError):
    """The run stopped on a failure (message says why); outputs so far are on disk."""


def _config_attrs(cfg: Any, text: str, path: Path | None = None) -> dict[str, Any]:
    attrs: dict[str, Any] = {"config": text, "config_source": str(cfg.source)}
    if path is not None:
        attrs["config_file"] = str(path)
    if cfg.physical is not None:
        attrs.update({f"physical_{k}": v for k, v in cfg.physical.to_dict().items()})
        attrs["length_scale_um"] = float(cfg.physical.length_scale)
        attrs["time_scale_h"] = float(cfg.physical.time_scale)
        attrs["time_scale_hours"] = float(cfg.physical.time_scale)
    return attrs


def run_config(
    config: str | Path,
    out_dir: str | Path | None = None,
    *,
    resume: bool = False,
    checkpoint_every_steps: int | None = None,
    checkpoint_every_seconds: float | None = None,
    pictures: bool | None = None,
    movies: bool | None = None,
    force_gif: bool = False,
    progress: bool | Callable[[float, float], Any] = False,
    log: Any = None,
    step_delay: float = 0.0,
) -> Any:
    """Run ``monolayer simulate CONFIG.toml --out DIR [--resume]``.

    Parameters
    ----------
    config : str or Path
        TOML configuration (:mod:`monolayer.freeboundary.config`).
    out_dir : str or Path, optional
        Output directory (default: ``[output] directory`` of the config, relative to the
        working directory).
    resume : bool
        Continue from ``out_dir/checkpoint.npz``.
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
    config = Path(config)
    cfg = load_config(config)
    text = config.read_text()
    opts = cfg.output
    out = Path(out_dir) if out_dir is not None else Path(opts["directory"])

    def setting(value: Any, key: str) -> Any:
        value = opts[key] if value is None else value
        return value or None  # 0 = off

    every_steps = setting(checkpoint_every_steps, "checkpoint_every_steps")
    every_seconds = setting(checkpoint_every_seconds, "checkpoint_every_seconds")
    pictures = bool(opts["pictures"] if pictures is None else pictures)
    movies = bool(opts["movie"] if movies is None else movies)
    times = cfg.output_times()
    sim = Simulation(cfg.params, **cfg.simulation_kwargs())
    state = None
    if resume:
        ckpt = out / CHECKPOINT
        state, header = load_checkpoint(ckpt, with_metadata=True)
        if not state.get("resumable", False):
            raise CheckpointError(
                f"checkpoint {str(ckpt)!r} cannot be resumed: this Simulation does not provide "
                "checkpoint_state()/run(restart=...) (monolayer.freeboundary_io.RESTART_PROTOCOL)"
            )
        if header.get("metadata", {}).get("config") != text:
            raise CheckpointError(
                f"{str(config)!r} differs from the configuration of checkpoint {str(ckpt)!r}; "
                "resume with the same file"
            )
        if int(state.get("final_status", -1)) == 0:  # reached t_end (a stop can go on)
            print(f"monolayer simulate: {out} already finished; nothing to resume", file=log)
            return None
        if not supports_restart(sim):
            raise CheckpointError("this Simulation cannot restart (RESTART_PROTOCOL)")
    fields_name = opts["vtk"]
    outputs = attach_outputs(
        sim,
        out,
        times,
        fields=bool(fields_name),
        checkpoint_every_steps=every_steps,
        checkpoint_every_seconds=every_seconds,
        attrs=_config_attrs(cfg, text, config),
        metadata={"config": text},
        resume_state=state,
        timeseries_name=opts["timeseries"],
        fields_name=fields_name or FIELDS,
        steps_name=opts["steps"] or None,
        edges_name=opts["edges"] or None,
    )
    contact_opts = cfg.contact
    from monolayer.freeboundary.contact import attach_contact_stop

    contact = attach_contact_stop(
        sim,
        rel_distance=float(contact_opts["rel_distance"]),
        continue_on_contact=not contact_opts["stop"],
        options={"max_turn": float(contact_opts["max_turn"])},
    )
    if step_delay > 0:
        sim.add_callback("step_delay", lambda s: time.sleep(step_delay))
    print(f"monolayer simulate: {sim} -> {out}" + (" (resumed)" if state else ""), file=log)

    def show(t: float, t_end: float) -> None:
        if callable(progress):
            progress(t, t_end)
        elif progress:
            print(f"t = {t:.6g} / {t_end:.6g}", file=log)

    kwargs: dict[str, Any] = {"output_times": times, "progress": show}
    if state is not None:
        kwargs["restart"] = state
    length = cfg.physical.length_scale if cfg.physical is not None else None

    def draw() -> None:
        if not pictures or not (out / opts["timeseries"]).is_file():
            return
        try:
            make_pictures(
                out,
                sim.k,
                length,
                movies=movies,
                force_gif=force_gif,
                timeseries_name=opts["timeseries"],
                fields_name=fields_name or FIELDS,
            )
        except Exception as exc:  # noqa: BLE001 - pictures never lose the run's data
            print(f"monolayer simulate: pictures failed: {exc}", file=log)

    t0 = time.perf_counter()
    try:
        result = sim.run(cfg.t_end, **kwargs)
    except Exception as exc:
        _record_crash(sim, outputs, exc)
        draw()  # of what was written before the failure
        raise RunFailed(f"simulation aborted: {type(exc).__name__}: {exc}") from exc
    s = result.stats
    print(
        f"monolayer simulate: {result.message}; {s.get('steps')} steps "
        f"({s.get('rejected')} rejected), {s.get('remeshes')} remeshes, "
        f"{time.perf_counter() - t0:.1f} s; output in {out}",
        file=log,
    )
    # the contacts of a run that was told to go on ([contact] stop = false)
    for t_c, res_c in contact.events if contact.continue_on_contact else ():
        print(f"monolayer simulate: contact recorded: {res_c.describe(t_c)}", file=log)
    if not str(result.message).startswith("interrupted"):  # Ctrl-C/SIGTERM: exit promptly
        draw()
    if result.status < 0:
        raise RunFailed(result.message)
    return result


def _record_crash(sim: Any, outputs: Outputs, exc: BaseException) -> None:
    """After an exception: mark ``timeseries.nc`` as failed and checkpoint the last state.

    The time series keeps its output times; the checkpoint (``final_status = -1``) holds
    the last accepted state, so the run can be inspected or resumed from it.
    """
    detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    message = f"aborted by an exception: {detail}"
    rec = outputs.timeseries.recorder
    try:
        if rec is not None:
            rec.close("failed", message)
    except Exception:  # noqa: BLE001 - the original error matters more
        pass
    try:
        if outputs.checkpoint is not None and sim.disc is not None:
            state = outputs.checkpoint.state(sim)
            state.update(final_status=-1, final_message=message)
            save_checkpoint(outputs.checkpoint.path, state, metadata=outputs.checkpoint.metadata)
    except Exception:  # noqa: BLE001
        pass


def simulate(
    config: str | Path,
    out_dir: str | Path | None = None,
    *,
    resume: bool = False,
    **kwargs: Any,
) -> int:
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
    terminated = []

    def terminate(signum: int, frame: Any) -> None:
        # a batch system's SIGTERM stops the run like Ctrl-C: last good state written
        terminated.append(signum)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, terminate)
    except ValueError:  # not in the main thread: leave SIGTERM alone
        previous = None
    interrupted = False
    try:
        result = run_config(config, out_dir, resume=resume, **kwargs)
        interrupted = result is not None and str(result.message).startswith("interrupted")
    except (ValueError, CheckpointError) as exc:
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
    if terminated:  # the solver stopped cleanly, but the run is not complete
        print("monolayer simulate: terminated; resume with --resume", file=sys.stderr)
        return 128 + signal.SIGTERM
    if interrupted:
        print("monolayer simulate: interrupted; resume with --resume", file=sys.stderr)
        return 130
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m monolayer.freeboundary_io CONFIG.toml --out DIR [--resume]``; exit code."""
    p = argparse.ArgumentParser(
        prog="monolayer-simulate", description="free-boundary run with outputs and checkpoints"
    )
    p.add_argument("config")
    p.add_argument("--out", help="output directory (default: [output] directory)")
    p.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
    p.add_argument("--checkpoint-steps", type=int, help="default [output] checkpoint_every_steps")
    p.add_argument(
        "--checkpoint-seconds", type=float, help="default [output] checkpoint_every_seconds"
    )
    p.add_argument("--no-pictures", action="store_true")
    p.add_argument("--no-movies", action="store_true")
    p.add_argument("--gif", action="store_true", help="GIF movies instead of mp4")
    p.add_argument("--progress", action="store_true")
    p.add_argument("--step-delay", type=float, default=0.0, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    return simulate(
        args.config,
        args.out,
        resume=args.resume,
        checkpoint_every_steps=args.checkpoint_steps,
        checkpoint_every_seconds=args.checkpoint_seconds,
        pictures=False if args.no_pictures else None,
        movies=False if args.no_movies else None,
        force_gif=args.gif,
        progress=args.progress,
        step_delay=args.step_delay,
    )


if __name__ == "__main__":
    sys.exit(main())
