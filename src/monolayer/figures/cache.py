"""Cache of nonlinear runs, keyed by a hash of their inputs.

Each :class:`~monolayer.figures.runner.RunRecord` is stored as one NetCDF file
``<cache>/<key>.nc`` (the key hashes the :class:`~monolayer.figures.runner.RunSpec`, the
package version and the solver's source fingerprint). A file holds the diagnostics on ``t``,
the edge curves (padded with NaN) on ``(edge_t, point)`` (after changes of topology a row of
NaN separates the edge from each hole's and island's curve, as in
:attr:`~monolayer.freeboundary.topology.StripBoundary.points`) and the sampled fields on
``(field_t, element, node)`` (six nodes per element: vertices and edge midpoints); its
attributes carry the spec as JSON, the status and the message, so it describes itself.
The folder is a :class:`monolayer.io.store.HashStore`: files are written to a temporary
name and renamed, so an interrupted run never leaves a truncated entry, and an unreadable
entry is run again. Runs that could not start at all (``"unavailable"``) are not cached.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from monolayer._version import __version__
from monolayer.figures.runner import RunRecord, RunSpec, run_simulation, solver_fingerprint
from monolayer.io.store import HashStore

__all__ = ["RunCache"]


def _pad(arrays: list[np.ndarray], shape_tail: tuple[int, ...]) -> np.ndarray:
    n = max((a.shape[0] for a in arrays), default=0)
    out = np.full((len(arrays), n, *shape_tail), np.nan)
    for i, a in enumerate(arrays):
        out[i, : a.shape[0]] = a
    return out


def _unpad(e: np.ndarray) -> np.ndarray:
    """The stored points without the trailing padding: rows of NaN *between* curves (the
    edge, then each hole's or island's, after changes of topology) are kept."""
    finite = np.flatnonzero(np.isfinite(e[:, 0]))
    return e[: finite[-1] + 1] if finite.size else e[:0]


def record_to_dataset(rec: RunRecord) -> xr.Dataset:
    """The NetCDF layout of one record (see the module docstring)."""
    et = sorted(rec.edges)
    ft = sorted(rec.fields)
    data: dict[str, tuple] = {
        "L1": ("t", rec.L1),
        "L1_cos": ("t", rec.L1_cos),
        "L_mean": ("t", rec.L_mean),
        "edge": (("edge_t", "point", "xy"), _pad([rec.edges[t] for t in et], (2,))),
    }
    for name in ("x", "y", "u", "p"):
        data[f"field_{name}"] = (
            ("field_t", "element", "node"),
            _pad([rec.fields[t][name] for t in ft], (6,)),
        )
    attrs = {
        "spec": json.dumps(rec.spec.to_dict(), sort_keys=True),
        "status": rec.status,
        "message": rec.message,
        "wall_time": float(rec.wall_time),
        **(
            {"topology_events": json.dumps(rec.events, default=float)}
            if rec.events is not None
            else {}
        ),
        "monolayer_version": __version__,
        "solver_fingerprint": solver_fingerprint(),
        "description": "free-boundary run behind a paper figure (monolayer figures)",
    }
    return xr.Dataset(
        data,
        coords={"t": rec.t, "edge_t": np.asarray(et, float), "field_t": np.asarray(ft, float)},
        attrs=attrs,
    )


def dataset_to_record(ds: xr.Dataset, spec: RunSpec) -> RunRecord:
    """Inverse of :func:`record_to_dataset` (padding removed)."""
    edges = {}
    for i, t in enumerate(ds["edge_t"].values):
        edges[float(t)] = _unpad(ds["edge"].values[i])
    fields = {}
    for i, t in enumerate(ds["field_t"].values):
        x = ds["field_x"].values[i]
        ok = np.all(np.isfinite(x), axis=1)
        fields[float(t)] = {n: ds[f"field_{n}"].values[i][ok] for n in ("x", "y", "u", "p")}
    return RunRecord(
        spec=spec,
        status=str(ds.attrs["status"]),
        message=str(ds.attrs["message"]),
        t=np.asarray(ds["t"].values, float),
        L1=np.asarray(ds["L1"].values, float),
        L1_cos=np.asarray(ds["L1_cos"].values, float),
        L_mean=np.asarray(ds["L_mean"].values, float),
        edges=edges,
        fields=fields,
        wall_time=float(ds.attrs.get("wall_time", 0.0)),
        cached=True,
        events=json.loads(ds.attrs["topology_events"]) if "topology_events" in ds.attrs else None,
    )


class RunCache:
    """Directory of cached runs.

    Parameters
    ----------
    folder : path
        Cache directory (created on first write).
    runner : callable
        ``runner(spec) -> RunRecord`` used on a miss (default
        :func:`~monolayer.figures.runner.run_simulation`).
    log : callable, optional
        ``log(message)`` for one line per run.
    """

    def __init__(
        self,
        folder: str | Path,
        runner: Callable[[RunSpec], RunRecord] = run_simulation,
        log: Callable[[str], object] | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.runner = runner
        self.log = log or (lambda _msg: None)
        self.hits = 0
        self.misses = 0
        self._files = HashStore(self.folder, ".nc")

    def path(self, spec: RunSpec) -> Path:
        """File of the cached run ``spec``."""
        return self._files.path(spec.key())

    def get(self, spec: RunSpec) -> RunRecord | None:
        """The cached record, or ``None`` (also for an unreadable or mismatching file)."""
        wanted = json.loads(json.dumps(spec.to_dict(), sort_keys=True))

        def load(path: Path) -> RunRecord | None:
            with xr.open_dataset(path, engine="h5netcdf") as ds:
                ds.load()
                if json.loads(ds.attrs["spec"]) != wanted:
                    return None
                return dataset_to_record(ds, spec)

        return self._files.read(spec.key(), load)

    def put(self, rec: RunRecord) -> None:
        """Write atomically (temporary file in the same folder, then rename)."""
        ds = record_to_dataset(rec)
        self._files.write(rec.spec.key(), lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))

    def run(self, spec: RunSpec) -> RunRecord:
        """Cached record or a fresh run (stored unless ``"unavailable"``)."""
        rec = self.get(spec)
        if rec is not None:
            self.hits += 1
            self.log(f"  cached   {spec.label()} ({rec.status})")
            return rec
        self.misses += 1
        self.log(f"  running  {spec.label()} ...")
        rec = self.runner(spec)
        self.log(f"           {rec.status} in {rec.wall_time:.1f} s: {rec.message}")
        if rec.status != "unavailable":
            try:
                self.put(rec)
            except OSError as exc:
                self.log(f"           (not cached: {exc})")
        return rec
