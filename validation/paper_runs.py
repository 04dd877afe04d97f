"""The paper's long free-boundary runs (Figs. 0, 4e,f, 5e-g, 7) from ``examples/fig*.toml``.

Each run is the configuration's :class:`~monolayer.freeboundary.Simulation` with the
standard outputs (:func:`monolayer.io.outputs.attach_outputs`), the edge self-contact
stop (:class:`monolayer.freeboundary.contact.ContactStop`) and a wall-time budget; the runs
go one at a time in order of cost. For each run it records wall time, steps, rejected steps,
remeshes, final time, final L1, finger count and status/message in
``validation/results/paper_runs.json`` (merged with earlier invocations) and a markdown table
``validation/results/paper_runs.md``, and copies the pictures ``edges.png`` and
``snapshot_final.png`` (drawn by :func:`monolayer.plotting.runs.make_pictures`, no movies)
to ``validation/results/<name>/``. The raw outputs (NetCDF, VTU) stay in ``--raw`` (default
``/work/runs/paper``; not for git).

``l10`` compares ``fig4e`` with ``fig4e_L1e-2`` (the same run from ``L10 = 1e-2``): the
smaller start lags by a time shift; at equal ``L1`` the finger count and the edge shape
(heights relative to the mean, divided by ``L1``) should agree.

Usage::

    nice -n 10 python validation/paper_runs.py fig5e fig5f fig5g --budget 180
    nice -n 10 python validation/paper_runs.py fig4e fig4e_L1e-2 l10
    python validation/paper_runs.py --list

Expected cost on the 2-core test machine: fig5*, fig7* 1-3 min each, fig4e and fig4f
~1 min each, fig0 under a minute (it stops at t = 60 of 216: docs/paper_runs.md).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import shutil
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import monolayer

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
RESULTS = Path(__file__).with_name("results")
RAW = Path("/work/runs/paper")


@dataclass(frozen=True)
class PaperRun:
    """One run: a config of ``examples/``, its budget and optional overrides."""

    name: str
    config: str
    budget: float  # wall seconds
    cost: int  # order of cost (cheapest first)
    overrides: dict[str, Any] = field(default_factory=dict)
    note: str = ""
    go_on: bool = False  # record edge contacts and go on (the solver's own stops still apply)


RUNS = {
    r.name: r
    for r in [
        PaperRun("fig5g", "fig5g.toml", 180, 1),
        PaperRun("fig5e", "fig5e.toml", 180, 2),
        PaperRun("fig5f", "fig5f.toml", 180, 3),
        PaperRun("fig7_L1_b1", "fig7_L1_b1.toml", 180, 4),
        PaperRun("fig7_L1_b0p1", "fig7_L1_b0p1.toml", 180, 5),
        PaperRun("fig7_L1_b0", "fig7_L1_b0.toml", 180, 6),
        PaperRun("fig7_L8_b1", "fig7_L8_b1.toml", 180, 7),
        PaperRun("fig7_L8_b0p1", "fig7_L8_b0p1.toml", 180, 8),
        PaperRun("fig7_L8_b0", "fig7_L8_b0.toml", 180, 9),
        PaperRun("fig4e", "fig4e.toml", 300, 10),
        PaperRun(
            "fig4e_L1e-2",
            "fig4e.toml",
            300,
            11,
            {"amplitude": 1e-2},
            "fig4e from L10 = 1e-2: the trough at x = 0 pinches off before t = 31.6",
        ),
        PaperRun(
            "fig4e_L1e-2_h0.025",
            "fig4e.toml",
            420,
            11,
            {"amplitude": 1e-2, "h_edge": 0.025},
            "fig4e_L1e-2 with half the edge element size: the pinch-off time converges",
        ),
        PaperRun(
            "fig4e_L3e-4",
            "fig4e.toml",
            300,
            11,
            {"amplitude": 3e-4},
            "fig4e from L10 = 3e-4 (L10 independence check)",
        ),
        PaperRun(
            "fig4e_noise",
            "fig4e.toml",
            300,
            11,
            {"random_modes": 16, "random_amplitude": 1e-5},
            "fig4e plus random modes m = 1..16 of 1e-5: noise-seeded secondary fingers and cusps",
        ),
        PaperRun(
            "fig4e_Ca5e-2",
            "fig4e.toml",
            300,
            11,
            {"amplitude": 1e-2, "Ca": 5e-2},
            "fig4e_L1e-2 with Ca = 0.05 (top of Table 1): surface tension does not stop the pinch",
        ),
        PaperRun(
            "fig4f",
            "fig4f.toml",
            720,
            12,
            note="contacts recorded, not stopping (the sulci get narrower than 2 h_edge)",
            go_on=True,
        ),
        PaperRun(
            "fig4f_L3e-4",
            "fig4f.toml",
            300,
            12,
            {"amplitude": 3e-4},
            "fig4f from L10 = 3e-4: a secondary sulcus still closes at t ~ 110 (L10 check)",
        ),
        PaperRun(
            "fig4f_L1e-2",
            "fig4f.toml",
            300,
            12,
            {"amplitude": 1e-2},
            "fig4f from L10 = 1e-2: the trough at x = 0 pinches off at t = 75",
        ),
        PaperRun(
            "fig0",
            "fig0.toml",
            2400,
            13,
            note="random modes m = 1..24 of 1e-3 (seed 1) on a 785 um half-cell, k = 0.4",
        ),
        PaperRun(
            "fig0_k3",
            "fig0.toml",
            600,
            14,
            {"k": 3.25, "amplitude": 1e-2, "random_modes": 0},
            "fig0 with the single mode k_S,m = 3.25 (wavelength 193 um) from L10 = 1e-2",
        ),
        PaperRun(
            "fig0_k3_Ca1e-2",
            "fig0.toml",
            600,
            14,
            {"k": 3.25, "amplitude": 1e-2, "random_modes": 0, "Ca": 1e-2},
            "fig0_k3 with a small surface tension Ca = 0.01 (does it round the cusps?)",
        ),
    ]
}


def run_one(run: PaperRun, raw: Path, budget: float | None = None) -> dict[str, Any]:
    """Run one configuration with outputs, contact stop and wall-time budget; summary dict."""
    from monolayer.freeboundary import Simulation
    from monolayer.freeboundary.config import load_config
    from monolayer.io.outputs import attach_outputs, config_attrs
    from monolayer.plotting.runs import make_pictures

    budget = run.budget if budget is None else budget
    path = EXAMPLES / run.config
    cfg = load_config(path)
    sim = Simulation.from_config(
        cfg,
        contact={"stop": not run.go_on},
        wall_time_limit=float(budget),
        **run.overrides,
    )
    params = sim.params
    out = raw / run.name
    if out.exists():
        shutil.rmtree(out)
    times = cfg.output_times()
    length = float(cfg.physical.length_scale) if cfg.physical is not None else None
    attach_outputs(
        sim,
        out,
        times,
        checkpoint_every_steps=None,
        checkpoint_every_seconds=None,
        attrs=config_attrs(cfg),
    )
    contact = sim.stop_conditions["contact"]
    summary: dict[str, Any] = {
        "name": run.name,
        "config": f"examples/{run.config}",
        "overrides": run.overrides,
        "note": run.note,
        "params": params.to_dict(),
        "k": sim.k,
        "amplitude": float(run.overrides.get("amplitude", cfg.initial.amplitude)),
        "t_end": cfg.t_end,
        "budget_s": budget,
        "h_edge": sim.mesh_spec.h_edge,
        "h_bulk": sim.mesh_spec.h_bulk,
        "rtol": sim.rtol,
        "started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
    }
    print(f"[paper_runs] {run.name}: {sim} to t = {cfg.t_end:g}, budget {budget:g} s", flush=True)
    t0 = time.perf_counter()
    try:
        res = sim.run(cfg.t_end, output_times=times)
    except Exception as exc:  # noqa: BLE001 - recorded, next run goes on
        summary.update(
            status="crashed",
            message=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(),
            wall_s=time.perf_counter() - t0,
            t_final=float(sim.t),
            steps=int(sim.n_steps),
        )
        return summary
    wall = time.perf_counter() - t0
    st = res.stats
    steps = res.steps
    if res.status == 0:
        status = "complete"
    elif res.status < 0:
        status = "failed"
    elif "wall_time_limit" in res.message:
        status = "partial (budget)"
    elif "self-contact" in res.message:
        status = "stopped (contact)"
    elif "unresolved edge" in res.message:
        status = "stopped (kink)"
    else:
        status = "stopped"
    if run.go_on and contact.events:
        status += f" (contact from t = {contact.events[0][0]:.4g})"
    last = contact.last
    summary.update(
        status=status,
        solver_status=int(res.status),
        message=res.message,
        wall_s=wall,
        steps=int(st["steps"]),
        rejected=int(st["rejected"]),
        remeshes=int(st["remeshes"]),
        evaluations=int(st["evaluations"]),
        n_nodes_final=int(st["n_nodes_final"]),
        t_final=float(res.t),
        L1_final=float(steps.L1.values[-1]),
        L1_cos_final=float(steps.L1_cos.values[-1]),
        L_mean_final=float(steps.L_mean.values[-1]),
        fingers_final=int(steps.fingers.values[-1]),
        fingers_max=int(np.nanmax(steps.fingers.values)),
        closest_approach=None if last is None else float(last.distance),
        contact_events=[(t, r.describe(t)) for t, r in contact.events],
    )
    dest = RESULTS / run.name
    dest.mkdir(parents=True, exist_ok=True)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            files = make_pictures(out, sim.k, length, movies=False)
        for f in files:
            shutil.copy2(f, dest / f.name)
        summary["pictures"] = [str((dest / f.name).relative_to(ROOT)) for f in files]
    except Exception as exc:  # noqa: BLE001
        summary["pictures_error"] = f"{type(exc).__name__}: {exc}"
    np.savez_compressed(
        dest / "edges.npz", **{f"t={t:.6g}": e.astype(np.float32) for t, e in res.edges.items()}
    )
    # the last accepted edge (where a stop criterion fired), not always an output time
    np.save(dest / "edge_final.npy", res.edge.points.astype(np.float32))
    _history(res, dest / "history.csv")
    (dest / "summary.json").write_text(json.dumps(summary, indent=2, default=_json))
    return summary


def _history(res: Any, path: Path) -> None:
    ts = res.timeseries
    cols = ["t", "L1", "L1_cos", "L_mean", "fingers", "n_nodes", "remeshes", "min_quality"]
    data = np.column_stack([ts["t"].values] + [ts[c].values for c in cols[1:]])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.6g")


# --- L10 independence -------------------------------------------------------------------------
def _load_edges(name: str) -> dict[float, np.ndarray]:
    with np.load(RESULTS / name / "edges.npz") as z:
        return {float(key[2:]): z[key].astype(float) for key in z.files}


def _shape(edge: np.ndarray, n: int = 400) -> np.ndarray:
    """Edge heights minus their mean, over x in [0, W] by arclength-uniform resampling."""
    seg = np.linalg.norm(np.diff(edge, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(seg)])
    u = np.linspace(0, s[-1], n)
    y = np.interp(u, s, edge[:, 1])
    return y - y.mean()


def l10_check(a: str = "fig4e", b: str = "fig4e_L1e-2") -> dict[str, Any]:
    """Compare two runs from different L10 at equal L1 (time-shifted); summary dict."""
    from monolayer.freeboundary import diagnostics as diag

    ea, eb = _load_edges(a), _load_edges(b)
    la = {t: diag.amplitude_L1(e) for t, e in ea.items()}
    lb = {t: diag.amplitude_L1(e) for t, e in eb.items()}
    # comparison levels: L1 values both runs reached at an output time
    top = min(max(la.values()), max(lb.values()))
    rows = []

    def t_at(series: dict[float, float], level: float) -> float:
        ts = np.array(sorted(series))
        ls = np.log(np.array([series[t] for t in ts]))
        return float(np.interp(np.log(level), np.maximum.accumulate(ls), ts))

    for level in (0.25 * top, 0.5 * top, top):
        ta = min(la, key=lambda t: abs(la[t] - level))
        tb = min(lb, key=lambda t: abs(lb[t] - level))
        sa, sb = _shape(ea[ta]), _shape(eb[tb])
        amp = max(np.ptp(sa), np.ptp(sb)) / 2
        rows.append(
            {
                "L1_level": level,
                "t_a": ta,
                "t_b": tb,
                "time_shift": tb - ta,
                "time_shift_interp": t_at(lb, level) - t_at(la, level),
                "L1_a": la[ta],
                "L1_b": lb[tb],
                "fingers_a": diag.finger_count(ea[ta], prominence=0.05),
                "fingers_b": diag.finger_count(eb[tb], prominence=0.05),
                "shape_diff_rel": float(
                    np.max(np.abs(sa / max(la[ta], 1e-12) - sb / max(lb[tb], 1e-12)))
                ),
                "half_ptp": float(amp),
            }
        )
    return {"name": "l10", "a": a, "b": b, "levels": rows}


# --- records ------------------------------------------------------------------------------------
def _load_json() -> dict[str, Any]:
    path = RESULTS / "paper_runs.json"
    if path.is_file():
        return json.loads(path.read_text())
    return {"runs": {}}


def _save(data: dict[str, Any]) -> None:
    RESULTS.mkdir(exist_ok=True)
    data["monolayer_version"] = monolayer.__version__
    data["machine"] = platform.platform()
    data["updated_utc"] = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
    (RESULTS / "paper_runs.json").write_text(json.dumps(data, indent=2, default=_json))
    (RESULTS / "paper_runs.md").write_text(markdown(data))


def _json(o: Any) -> Any:
    if isinstance(o, np.integer | np.floating):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def _f(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return format(v, fmt) if isinstance(v, int | float) else str(v)


def markdown(data: dict[str, Any]) -> str:
    """The results table (and the L10 check) as markdown."""
    lines = [
        "# Paper runs (validation/paper_runs.py)",
        "",
        f"Updated {data.get('updated_utc', '')} UTC, monolayer {data.get('monolayer_version')}.",
        "",
        "| run | Lambda | beta | alpha | k | L10 | t_end | t reached | wall (s) | steps |"
        " rejected | remeshes | nodes | final L1 | linear L1 | final L_mean | flat L0 |"
        " fingers (final/max) |"
        " fingers > h_edge (final/max) | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    runs = sorted(
        data["runs"].values(), key=lambda r: RUNS[r["name"]].cost if r["name"] in RUNS else 99
    )
    for r in runs:
        p = r.get("params", {})
        lines.append(
            f"| {r['name']} | {_f(p.get('Lambda'))} | {_f(p.get('beta'))} | "
            f"{_f(p.get('alpha'), '.6g')} | {_f(r.get('k'))} | {_f(r.get('amplitude'))} | "
            f"{_f(r.get('t_end'))} | {_f(r.get('t_final'))} | {_f(r.get('wall_s'), '.0f')} | "
            f"{_f(r.get('steps'))} | {_f(r.get('rejected'))} | {_f(r.get('remeshes'))} | "
            f"{_f(r.get('n_nodes_final'))} | {_f(r.get('L1_final'))} | "
            f"{_f(r.get('L1_linear'))} | {_f(r.get('L_mean_final'))} | "
            f"{_f(r.get('L0_flat'))} | {_f(r.get('fingers_final'))}/"
            f"{_f(r.get('fingers_max'))} | {_f(r.get('fingers_robust_final'))}/"
            f"{_f(r.get('fingers_robust_max'))} | {r.get('status')} |"
        )
    lines += ["", "Messages:", ""]
    for r in runs:
        lines.append(f"* **{r['name']}**: {r.get('message')}")
    chk = data.get("l10")
    if chk:
        lines += [
            "",
            f"## L10 independence: {chk['a']} vs {chk['b']} at equal L1",
            "",
            f"| L1 level | t ({chk['a']}) | t ({chk['b']}) | shift (outputs) "
            "| shift (interpolated) | fingers "
            "| max diff of (y - mean)/L1 |",
            "|---|---|---|---|---|---|---|",
        ]
        for row in chk["levels"]:
            lines.append(
                f"| {row['L1_level']:.3g} | {row['t_a']:.4g} | {row['t_b']:.4g} | "
                f"{row['time_shift']:.3g} | {row.get('time_shift_interp', math.nan):.3g} | "
                f"{row['fingers_a']} / {row['fingers_b']} | "
                f"{row['shape_diff_rel']:.3g} |"
            )
    return "\n".join(lines) + "\n"


def shrink_png(path: Path, max_width: int = 1000) -> None:
    """Downscale and palette-quantise a PNG in place (small files for git)."""
    from PIL import Image

    with Image.open(path) as im:
        im = im.convert("RGB")
        if im.width > max_width:
            im = im.resize(
                (max_width, round(im.height * max_width / im.width)), Image.Resampling.LANCZOS
            )
        im.quantize(256).save(path, optimize=True)


def linear_reference(r: dict[str, Any]) -> dict[str, float]:
    """Linear-theory L1 (``None`` for a run seeded by random modes only) and flat-front L0
    at the run's final time (cross-method check)."""
    p, t_f = r["params"], float(r.get("t_final", 0.0))
    if not t_f > 0:
        return {}
    t = np.linspace(0.0, t_f, 400)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        amp = monolayer.perturbation_amplitude(
            [r["k"]], t, p["Lambda"], p["beta"], p["alpha"], Ca=p.get("Ca", 0.0)
        )
        front = monolayer.front_position(t, p["Lambda"], p["beta"], p["alpha"])
    seeded = float(r["amplitude"]) != 0.0  # random modes alone: no single-mode reference
    return {
        "L1_linear": float(amp.amplitude[-1, 0]) * float(r["amplitude"]) if seeded else None,
        "L0_flat": float(np.asarray(front.L0)[-1]),
    }


def report(data: dict[str, Any]) -> dict[str, Any]:
    """Add robust finger counts (crests more than one edge element high) from the edges.

    The solver's ``fingers`` diagnostic counts crests above ``1e-3 h_edge`` and so also
    counts grid-scale roughness of the edge (amplitude ~1e-4 in these runs); the robust
    count uses a prominence of ``h_edge``.
    """
    from monolayer.freeboundary.diagnostics import finger_count

    for path in sorted(RESULTS.glob("*/summary.json")):
        r = json.loads(path.read_text())
        old = data["runs"].get(r["name"])
        if old is None or old.get("started_utc", "") < r.get("started_utc", ""):
            data["runs"][r["name"]] = r
    for name, r in data["runs"].items():
        if r.get("status") == "stopped" and "unresolved edge" in str(r.get("message")):
            r["status"] = "stopped (kink)"
        npz = RESULTS / name / "edges.npz"
        if not npz.is_file():
            continue
        edges = _load_edges(name)
        if npz.stat().st_size > 300_000 and any(e.dtype != np.float32 for e in edges.values()):
            np.savez_compressed(
                npz,
                **{
                    k: v
                    for k, v in zip(
                        (f"t={t:.6g}" for t in edges),
                        (e.astype(np.float32) for e in edges.values()),
                        strict=True,
                    )
                },
            )
        t_last = max(edges)
        h = float(r.get("h_edge", 0.05))
        r.update(linear_reference(r))
        final = RESULTS / name / "edge_final.npy"
        last = np.load(final).astype(float) if final.is_file() else edges[t_last]
        r["fingers_robust_final"] = finger_count(last, prominence=h)
        r["fingers_robust_max"] = max(
            [finger_count(e, prominence=h) for e in edges.values()] + [r["fingers_robust_final"]]
        )
        for png in (RESULTS / name).glob("*.png"):
            if png.stat().st_size > 250_000:
                shrink_png(png)
    if all((RESULTS / n / "edges.npz").is_file() for n in ("fig4e", "fig4e_L1e-2")):
        data["l10"] = l10_check()
    return data


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="*", help="run names (see --list), 'all', or 'l10'")
    ap.add_argument("--budget", type=float, help="wall seconds per run (overrides the table)")
    ap.add_argument("--deadline", help="UTC HH:MM: no run may go past it (budget shortened)")
    ap.add_argument("--raw", type=Path, default=RAW, help="directory of the raw outputs")
    ap.add_argument("--list", action="store_true")
    ap.add_argument(
        "--report",
        action="store_true",
        help="only recompute robust finger counts, shrink pictures, rewrite the table",
    )
    args = ap.parse_args(argv)
    if args.list:
        for r in sorted(RUNS.values(), key=lambda r: r.cost):
            print(f"{r.name:14s} {r.config:20s} budget {r.budget:5.0f} s  {r.note}")
        return 0
    if args.report:
        _save(report(_load_json()))
        print((RESULTS / "paper_runs.md").read_text())
        return 0
    names = list(RUNS) if args.runs == ["all"] else args.runs
    unknown = [n for n in names if n not in RUNS and n != "l10"]
    if unknown:
        ap.error(f"unknown run(s) {unknown}; see --list")
    todo = sorted((n for n in names if n in RUNS), key=lambda n: RUNS[n].cost)
    data = _load_json()
    warnings.filterwarnings("ignore", category=monolayer.ParameterRangeWarning)
    for name in todo:
        budget = args.budget if args.budget is not None else RUNS[name].budget
        if args.deadline:
            hh, mm = (int(v) for v in args.deadline.split(":"))
            now = time.gmtime()
            left = (hh * 60 + mm) * 60 - (now.tm_hour * 3600 + now.tm_min * 60 + now.tm_sec)
            left -= 60  # mesh building, pictures
            if left < 30:
                print(f"[paper_runs] {name}: skipped, deadline {args.deadline} UTC", flush=True)
                continue
            budget = min(budget, left)
        summary = run_one(RUNS[name], args.raw, budget)
        data["runs"][name] = summary
        _save(data)
        print(
            f"[paper_runs] {name}: {summary['status']} t = {summary.get('t_final')}, "
            f"{summary.get('steps')} steps, {summary.get('wall_s', 0):.0f} s: "
            f"{summary.get('message')}",
            flush=True,
        )
    if "l10" in names:
        data["l10"] = l10_check()
        _save(data)
        print(json.dumps(data["l10"], indent=1, default=_json))
    return 0


if __name__ == "__main__":
    sys.exit(main())
