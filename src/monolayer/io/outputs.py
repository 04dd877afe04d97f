"""The output files of a free-boundary run, as writers on schedules.

:func:`attach_outputs` adds to a :class:`~monolayer.freeboundary.Simulation`, writing into
one directory:

* ``timeseries.nc`` (:class:`TimeseriesOutput`): every solver diagnostic and the edge curve
  at each output time, appended as the run goes (:mod:`monolayer.io.timeseries`), with the
  parameters, numerics, package version and finally ``status``/``success``/``message`` (the
  :class:`~monolayer.freeboundary.result.RunStatus` vocabulary) and the last good edge;
* ``fields.pvd`` and ``fields_NNNNNN.vtu`` (:class:`FieldsOutput`): ``u``, ``|u|``, ``p``,
  ``|p|`` and the stress on the moving, remeshed mesh at each output time;
* ``checkpoint.npz`` (:class:`CheckpointOutput`): an atomic checkpoint of the run state every
  ``N`` steps and every ``M`` wall seconds, and once more when the run stops;
* ``steps.nc`` (:class:`StepsOutput`): diagnostics at every accepted step, written before
  every checkpoint and at the end; ``edges.nc`` (:class:`EdgesOutput`): the edge curves alone.

Writers follow :class:`~monolayer.freeboundary.schedules.Writer` (``initialize``, ``write``,
``finalize``); the output times are given once, to the :class:`AtOutputTimes` schedule of
the time-series and field writers, and the stepper lands on them.
"""

from __future__ import annotations

import json
import math
import traceback
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from monolayer.freeboundary.result import DIAGNOSTICS, RunStatus, status_name
from monolayer.freeboundary.schedules import AtEnd, AtOutputTimes, IterationInterval
from monolayer.io.atomic import write_netcdf_atomic
from monolayer.io.checkpoint import CheckpointSchedule, save_checkpoint
from monolayer.io.timeseries import TimeseriesRecorder, pad_edges
from monolayer.io.vtk import PVDWriter, extract_fields

__all__ = [
    "AtOutputTimes",
    "TimeseriesOutput",
    "FieldsOutput",
    "CheckpointOutput",
    "StepsOutput",
    "EdgesOutput",
    "Outputs",
    "attach_outputs",
    "attach_config_outputs",
    "config_attrs",
    "record_crash",
    "run_status_attrs",
    "TIMESERIES",
    "FIELDS",
    "CHECKPOINT",
    "STEPS",
]

TIMESERIES = "timeseries.nc"
FIELDS = "fields"
CHECKPOINT = "checkpoint.npz"
STEPS = "steps.nc"


def run_status_attrs(status: int, message: str) -> dict[str, Any]:
    """NetCDF attributes of how a run ended: ``status`` (int), ``success``, ``message``."""
    return {
        "status": int(status),
        "status_name": status_name(status),
        "success": int(status >= 0),
        "message": str(message),
    }


#: Attributes of a file whose run goes on (or was killed): stopped before t_end, "running".
RUNNING = {**run_status_attrs(RunStatus.STOPPED, "running"), "status_name": "running"}


def _descriptions(sim: Any) -> dict[str, str]:
    """The diagnostics a run records, with their descriptions (the strip's, a disc's)."""
    return dict(getattr(sim, "diagnostic_descriptions", DIAGNOSTICS))


def _boundary_points(disc: Any) -> Any:
    """Points of every free edge (the strip's edge, then its holes', NaN-separated)."""
    curve = getattr(disc, "edge_curve", None)
    return curve().points if callable(curve) else disc.edge_points()


def _last_row(sim: Any) -> dict[str, float]:
    """The solver's diagnostics of the last accepted step (its own row, not recomputed)."""
    return {k: float(v) for k, v in sim.last_record().items() if k != "t"}


class TimeseriesOutput:
    """Writer of ``timeseries.nc``: diagnostics and edge at each output time, then the result.

    Each output time is appended to the file when it is reached. ``finalize`` stores
    ``status``, ``success``, ``message``, statistics and the last good edge
    (``last_edge_x``, ``last_edge_y`` at ``last_t``).
    """

    def __init__(
        self,
        path: str | Path,
        outputs: AtOutputTimes,
        attrs: dict[str, Any] | None = None,
        recorder: TimeseriesRecorder | None = None,
    ) -> None:
        self.path = Path(path)
        self.outputs = outputs
        self.extra = dict(attrs or {})
        self.recorder = recorder

    def initialize(self, sim: Any) -> None:
        if self.recorder is None:
            self.recorder = TimeseriesRecorder(
                self.path, {**sim.attrs(), **self.extra}, _descriptions(sim)
            )
        self.recorder.attrs.update(RUNNING)

    def flush(self) -> None:
        """Nothing to do: every output time is on disk when it is reached."""

    def write(self, sim: Any) -> None:
        rec = self.recorder
        assert rec is not None, "initialize() first"
        if rec.times and not sim.t > rec.times[-1]:
            return
        rec.append(float(sim.t), _last_row(sim), _boundary_points(sim.disc))

    def finalize(self, sim: Any, result: Any) -> None:
        if self.recorder is None:
            self.initialize(sim)
        rec = self.recorder
        assert rec is not None
        stats = getattr(result, "stats", {}) or {}
        rec.attrs.update(
            run_status_attrs(result.status, result.message),
            steps=int(stats.get("steps", -1)),
            rejected=int(stats.get("rejected", -1)),
            remeshes=int(stats.get("remeshes", -1)),
            wall_time=float(stats.get("wall_time", math.nan)),
            topology_events=json.dumps(getattr(getattr(sim, "state", None), "events", [])),
        )
        ds = rec.dataset()
        last = np.asarray(result.edge.points, dtype=float)
        ds["last_edge_x"] = ("last_point", last[:, 0], {"long_name": "last good edge x"})
        ds["last_edge_y"] = ("last_point", last[:, 1], {"long_name": "last good edge y"})
        ds.attrs["last_t"] = float(result.t)
        write_netcdf_atomic(ds, self.path)


class FieldsOutput:
    """Writer of the ParaView series ``fields.pvd`` (a ``.vtu`` per call) on the current mesh."""

    def __init__(self, directory: str | Path, name: str = FIELDS, **kwargs: Any) -> None:
        self.pvd = PVDWriter(directory, name, **kwargs)
        self.last_t: float | None = None
        #: the fields of the resumed state are due (an output time the run was stopped at
        #: before writing them)
        self.pending = False

    def initialize(self, sim: Any) -> None:
        if self.pending:
            self.pending = False
            self.write(sim)

    @staticmethod
    def snapshot(sim: Any) -> Any:
        """Extract the fields of the simulation's current state (see :func:`extract_fields`)."""
        d = sim.disc
        return extract_fields(d.mesh, d.fields.p, d.fields.u, sim.params.alpha, time=sim.t)

    def write(self, sim: Any) -> None:
        if self.last_t is not None and not sim.t > self.last_t:
            return
        entries = self.pvd.entries
        if entries and not sim.t > entries[-1][0]:  # (written, then interrupted: done)
            self.last_t = float(entries[-1][0])
            return
        self.pvd.write(self.snapshot(sim))
        self.last_t = float(sim.t)

    def finalize(self, sim: Any, result: Any) -> None:
        return None


class CheckpointOutput:
    """Writer of ``checkpoint.npz`` (atomic) on a :class:`CheckpointSchedule`, and at the end.

    ``before_save`` (e.g. the steps writer's flush) runs before each checkpoint, so every
    file holds the outputs up to the checkpoint time.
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

    def write(self, sim: Any) -> None:
        if self.before_save is not None:
            self.before_save()
        save_checkpoint(self.path, sim.checkpoint_state(), metadata=self.metadata)
        self.count += 1

    def finalize(self, sim: Any, result: Any) -> None:
        if sim.disc is None:
            return
        state = sim.checkpoint_state()  # the other writers finalize their own files
        state["final_status"] = int(result.status)
        state["final_message"] = str(result.message)
        save_checkpoint(self.path, state, metadata=self.metadata)
        self.count += 1


class StepsOutput:
    """Writer of ``steps.nc``: the diagnostics of every accepted step.

    Rewritten atomically by :meth:`flush` (called before every checkpoint) and at the end,
    with ``status`` and ``message`` of the run. A resumed run rewrites it from the rows in
    the checkpoint, so nothing up to the last checkpoint is lost.
    """

    def __init__(self, path: str | Path, attrs: dict[str, Any] | None = None) -> None:
        self.path = Path(path)
        self.extra = dict(attrs or {})
        self.sim: Any = None

    def initialize(self, sim: Any) -> None:
        self.sim = sim

    def flush(self) -> None:
        if self.sim is None:
            return
        ds = self.sim.timeseries_so_far()
        ds.attrs.update({**self.extra, **RUNNING})
        write_netcdf_atomic(ds, self.path)

    def write(self, sim: Any) -> None:
        self.sim = sim

    def finalize(self, sim: Any, result: Any) -> None:
        ds = result.steps
        ds.attrs.update({**self.extra, **run_status_attrs(result.status, result.message)})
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

    def finalize(self, sim: Any, result: Any) -> None:
        times = sorted(result.edges)
        x, y, n = pad_edges([result.edges[t] for t in times])
        ds = xr.Dataset(
            {
                "x": (("t", "point"), x, {"long_name": "edge x (NaN-padded)"}),
                "y": (("t", "point"), y, {"long_name": "edge y (NaN-padded)"}),
                "n_points": ("t", n, {"long_name": "edge points at t"}),
            },
            coords={"t": np.array(times, dtype=float)},
            attrs={
                **dict(result.timeseries.attrs),
                **self.extra,
                **run_status_attrs(result.status, result.message),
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
    timeseries_name: str = TIMESERIES,
    fields_name: str = FIELDS,
    steps_name: str | None = None,
    edges_name: str | None = None,
) -> Outputs:
    """Attach the time-series, field, step, edge and checkpoint writers to ``sim``.

    Parameters
    ----------
    sim : Simulation
        The simulation (writers are added with ``sim.add_writer``).
    out_dir : str or Path
        Output directory (created).
    output_times : array
        Times of the time series and field snapshots (the stepper lands on them).
    fields : bool
        Write the ParaView series.
    checkpoint_every_steps, checkpoint_every_seconds : optional
        Checkpoint schedule (both ``None``: only the final checkpoint).
    attrs : dict, optional
        Extra attributes of the NetCDF files (e.g. physical parameters).
    metadata : dict, optional
        JSON header entries of the checkpoints (e.g. the configuration text).
    resume_state : dict, optional
        The checkpoint being resumed: earlier outputs up to its time are kept.
    timeseries_name, fields_name : str
        File name of the time series and name of the ParaView series (``NAME.pvd``).
    steps_name, edges_name : str, optional
        Also write the diagnostics of every step / the edge curves alone to these files.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    times = AtOutputTimes(np.asarray(output_times, dtype=float))
    recorder = None
    t_resume = None if resume_state is None else float(resume_state["t"])
    if resume_state is not None:
        # the checkpoint holds the diagnostics and edges at every output time so far: the
        # time series is rebuilt from it (a damaged or missing file loses nothing)
        recorder = _recorder_from_checkpoint(out / timeseries_name, sim, attrs, resume_state)
    ts = TimeseriesOutput(out / timeseries_name, times, attrs, recorder)
    sim.add_writer("timeseries", ts, times)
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
            entries = fw.pvd.entries
            tol = 1e-12 * max(1.0, abs(t_resume))
            written = bool(entries) and abs(entries[-1][0] - t_resume) <= tol
            on_time = times.matches(t_resume)
            # an interrupt between the checkpoint of an output time and its fields: they
            # are written when the resumed run starts (FieldsOutput.initialize)
            fw.pending = on_time and not written
            fw.last_t = entries[-1][0] if entries else None
        sim.add_writer("fields", fw, times)

    def before_save() -> None:
        for flush in flushes:
            flush()

    ck = CheckpointOutput(out / CHECKPOINT, metadata, before_save=before_save)
    sched = None
    if checkpoint_every_steps is not None or checkpoint_every_seconds is not None:
        sched = CheckpointSchedule(checkpoint_every_steps, checkpoint_every_seconds)
        sim.add_writer("checkpoint", ck, sched)
    else:
        sim.add_writer("checkpoint", ck, AtEnd())
    return Outputs(out, ts, fw, ck, sched, {"resumed_from": t_resume}, steps, edges)


def _recorder_from_checkpoint(
    path: Path, sim: Any, attrs: dict[str, Any] | None, state: dict[str, Any]
) -> TimeseriesRecorder:
    from monolayer.freeboundary.runstate import RunState

    run = RunState.from_checkpoint(state)
    rec = TimeseriesRecorder(path, {**sim.attrs(), **dict(attrs or {})}, _descriptions(sim))
    rec.attrs.update(RUNNING, message=f"running, resumed at t = {run.t:.6g}")
    for row in run.out_rows:
        t = float(row["t"])
        if t in run.edges:
            rec.append(t, row, run.edges[t], write=False)
    return rec


def config_attrs(cfg: Any) -> dict[str, Any]:
    """NetCDF attributes of a run from a configuration: its text, source, physical scales."""
    attrs: dict[str, Any] = {"config": cfg.text, "config_source": str(cfg.source)}
    if cfg.physical is not None:
        attrs.update({f"physical_{k}": v for k, v in cfg.physical.to_dict().items()})
        attrs["length_scale_um"] = float(cfg.physical.length_scale)
        attrs["time_scale_h"] = float(cfg.physical.time_scale)
        attrs["time_scale_hours"] = float(cfg.physical.time_scale)
    return attrs


def attach_config_outputs(
    sim: Any,
    out_dir: str | Path,
    *,
    resume_state: dict[str, Any] | None = None,
    checkpoint_every_steps: int | None = None,
    checkpoint_every_seconds: float | None = None,
) -> Outputs:
    """The writers of ``sim.config``'s ``[output]`` table, into ``out_dir``.

    ``checkpoint_every_*`` override the table (0 = never); checkpoints carry the
    configuration text, which a resume must match.
    """
    cfg = sim.config
    if cfg is None:
        raise ValueError("attach_config_outputs needs a simulation made by from_config")
    opts = cfg.output
    every_steps = (
        opts.checkpoint_every_steps if checkpoint_every_steps is None else checkpoint_every_steps
    )
    every_seconds = (
        opts.checkpoint_every_seconds
        if checkpoint_every_seconds is None
        else checkpoint_every_seconds
    )
    return attach_outputs(
        sim,
        out_dir,
        cfg.output_times(),
        fields=bool(opts.vtk),
        checkpoint_every_steps=every_steps or None,
        checkpoint_every_seconds=every_seconds or None,
        attrs=config_attrs(cfg),
        metadata={"config": cfg.text},
        resume_state=resume_state,
        timeseries_name=opts.timeseries,
        fields_name=opts.vtk or FIELDS,
        steps_name=opts.steps or None,
        edges_name=opts.edges or None,
    )


def record_crash(sim: Any, outputs: Outputs, exc: BaseException) -> None:
    """After an exception: mark ``timeseries.nc`` as failed and checkpoint the last state.

    The time series keeps its output times; the checkpoint (``final_status = -1``) holds
    the last accepted state, so the run can be inspected or resumed from it.
    """
    detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    message = f"aborted by an exception: {detail}"
    rec = outputs.timeseries.recorder
    try:
        if rec is not None:
            rec.attrs.update(run_status_attrs(RunStatus.FAILED, message))
            rec.write()
    except Exception:  # noqa: BLE001 - the original error matters more
        pass
    try:
        if outputs.checkpoint is not None and sim.disc is not None:
            state = sim.checkpoint_state()
            state.update(final_status=-1, final_message=message)
            save_checkpoint(outputs.checkpoint.path, state, metadata=outputs.checkpoint.metadata)
    except Exception:  # noqa: BLE001
        pass
