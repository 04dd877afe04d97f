"""Benchmark: convergence in the time-step tolerance of the Fig. 4(e) run's final L1, the
defaults against the baseline method, and their speed at each tolerance.

``Simulation.from_config("examples/fig4e.toml", rtol=rtol, **method)`` to t = 31.613 for
the baseline (``linear_solver="direct", stepper="rk45"``) and the defaults (``"reuse"``,
``"abm4"``) at ``rtol`` = 1e-4, 3e-5, 1e-5, 3e-6, 1e-6 (the configuration's ``atol``, mesh
and output times). At each tolerance the two methods run in one process, one after the
other (as in ``bench_fig4e.py``); a method whose run took more than ``--max-wall`` seconds
is not run at finer tolerances. For each run: wall and CPU time, steps, rejections,
evaluations, the remesh times, L1 at t = 20 and 25 (interpolated in log L1 between the
accepted steps) and at t = 31.613, L1 at the output times, L1_cos, L_mean and the fingers
at t = 31.613.

Two probes of what fixes L1(31.613), run after the study unless ``--no-probes``:

* *sensitivity*: each method at ``0.99 rtol`` at the finest tolerance, a change far below
  the error that tolerance allows;
* *mesh*: each method at ``rtol = 1e-4`` and ``0.99e-4`` with half the edge element size
  (``h_edge = 0.025``; the configuration's ``"auto"`` is 0.05 at ``Lambda = 1``).

The analysis (``analysis`` in the JSON) gives, per tolerance, each run's relative distance
from the mean of the two methods' finest-tolerance values, the two methods' distance and
the speed-ups; the loosest tolerance from which on all three are below 1 % (``None`` if
there is none); and the spread (largest less smallest over the mean) of L1 at t = 20, 25,
31.613 over the runs of the study, and the mean and standard deviation of L1(31.613) over
the runs at the configuration's mesh, per method and together. Writes
``benchmarks/results/fig4e_rtol.json`` (after every run; ``--resume`` keeps the runs already
there) and the table ``fig4e_rtol.md``.

*Speed*: ``--speed-repeats`` (default 3) more pairs at the configuration's ``rtol = 1e-4``,
baseline then defaults in one process, with the study's pair there: the speed-up of each
pair and their median (``speed`` in the JSON).

Run: ``.venv/bin/python benchmarks/bench_fig4e_rtol.py [--resume] [--no-probes]``
(about 15 minutes for the study, 10 for the probes and 2 for the speed on an idle
machine).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "fig4e.toml"
RESULTS = ROOT / "benchmarks" / "results"
JSON = RESULTS / "fig4e_rtol.json"
MD = RESULTS / "fig4e_rtol.md"
RTOLS = (1e-4, 3e-5, 1e-5, 3e-6, 1e-6)
METHODS = {
    "baseline": {"linear_solver": "direct", "stepper": "rk45"},
    "defaults": {},
}
TIMES = ("20", "25", "31.613")
T_END = TIMES[-1]
RTOL_CONFIG = 1e-4  # examples/fig4e.toml's
AGREE = 0.01  # the criterion: L1(31.613) within 1 %
H_FINE = 0.025


def _interp_L1(t: np.ndarray, L1: np.ndarray, at: float) -> float:
    """L1 at time ``at``: linear interpolation of log L1 between the accepted steps."""
    if not t[0] <= at <= t[-1]:
        return float("nan")
    if np.all(L1 > 0):
        return float(np.exp(np.interp(at, t, np.log(L1))))
    return float(np.interp(at, t, L1))


def run(method: str, rtol: float, variant: str | None = None, **extra) -> dict:
    """One run of the configuration with ``method``'s overrides (and ``extra``) at ``rtol``.

    Parameters
    ----------
    method : str
        A key of ``METHODS``.
    rtol : float
        The step tolerance.
    variant : str, optional
        A label for the run of a probe (``None``: a run of the study).
    **extra
        Further :meth:`Simulation.from_config` overrides (``h_edge``).

    Returns
    -------
    dict
        The run's statistics and diagnostics.
    """
    from monolayer.freeboundary import Simulation

    sim = Simulation.from_config(CONFIG, rtol=rtol, **METHODS[method], **extra)
    t0, c0 = time.perf_counter(), time.process_time()
    res = sim.run()  # to the configuration's t_end, at its output times
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    st, ts, steps = res.stats, res.timeseries, res.steps
    t, L1 = steps.t.values, steps.L1.values
    # a step's row is recorded before its remesh check: the count rises at the next row
    counts = np.append(steps.remeshes.values, st["remeshes"]).astype(int)
    remeshed = np.repeat(np.arange(len(t)), np.diff(counts))
    out = {
        "method": method,
        "variant": variant,
        "overrides": {"rtol": rtol, **METHODS[method], **extra},
        "linear_solver": sim.linear_solver,
        "stepper": sim.stepper.name,
        "rtol": rtol,
        "status": res.message,
        "t_final": float(res.t),
        "wall_s": round(wall, 2),
        "cpu_s": round(cpu, 2),
        "steps": st["steps"],
        "rejected": st["rejected"],
        "evaluations": st["evaluations"],
        "remeshes": st["remeshes"],
        "remesh_times": [round(float(x), 4) for x in t[remeshed]],
        "nodes_final": st["n_nodes_final"],
        "L1": {
            "20": _interp_L1(t, L1, 20.0),
            "25": _interp_L1(t, L1, 25.0),
            T_END: float(ts.L1.values[-1]),
        },
        "L1_cos_final": float(ts.L1_cos.values[-1]),
        "L_mean_final": float(ts.L_mean.values[-1]),
        "fingers_final": float(ts.fingers.values[-1]),
        "L1_outputs": {"t": ts.t.values.round(4).tolist(), "L1": ts.L1.values.tolist()},
        "pid": os.getpid(),
    }
    brief = {k: v for k, v in out.items() if k not in ("L1_outputs", "overrides")}
    print(json.dumps(brief), flush=True)
    return out


def _spread(values: list[float]) -> float:
    """(largest - smallest) / mean."""
    return float((max(values) - min(values)) / np.mean(values))


def analyse(runs: list[dict]) -> dict:
    """Distances from the finest tolerance and between the methods, the loosest tolerance
    within ``AGREE``, and the spread of L1 over the study's runs and in the probes."""
    by = {(r["method"], r["rtol"]): r for r in runs if r.get("variant") is None}
    refs = {}
    for m in METHODS:
        done = sorted(rt for (mm, rt) in by if mm == m)
        if done:
            refs[m] = {"rtol": done[0], "L1": by[m, done[0]]["L1"][T_END]}
    if len(refs) < 2:
        return {"references": refs}
    converged = float(np.mean([r["L1"] for r in refs.values()]))
    table = []
    for rtol in sorted({rt for (_, rt) in by}, reverse=True):
        pair = [by.get((m, rtol)) for m in METHODS]
        if None in pair:
            continue
        base, new = (p["L1"][T_END] for p in pair)
        row = {
            "rtol": rtol,
            "baseline_vs_finest": base / converged - 1,
            "defaults_vs_finest": new / converged - 1,
            "defaults_vs_baseline": new / base - 1,
            **{
                f"defaults_vs_baseline_{t}": pair[1]["L1"][t] / pair[0]["L1"][t] - 1
                for t in TIMES[:-1]
            },
            "speedup_wall": round(pair[0]["wall_s"] / pair[1]["wall_s"], 2),
            "speedup_cpu": round(pair[0]["cpu_s"] / pair[1]["cpu_s"], 2),
        }
        row["within_1pc"] = all(
            abs(row[k]) <= AGREE
            for k in ("baseline_vs_finest", "defaults_vs_finest", "defaults_vs_baseline")
        )
        table.append(row)
    loosest = None  # the loosest tolerance from which on (to the finest) every pair agrees
    for row in reversed(table):
        if not row["within_1pc"]:
            break
        loosest = row["rtol"]
    study = list(by.values())
    spread = {
        t: {
            "mean": float(np.mean([r["L1"][t] for r in study])),
            "min": min(r["L1"][t] for r in study),
            "max": max(r["L1"][t] for r in study),
            "spread": _spread([r["L1"][t] for r in study]),
            **{
                f"spread_{m}": _spread([r["L1"][t] for r in study if r["method"] == m])
                for m in METHODS
            },
        }
        for t in TIMES
    }
    config_mesh = [r for r in runs if "h_edge" not in r["overrides"]]
    ensemble = {}
    for name, group in [(m, [r for r in config_mesh if r["method"] == m]) for m in METHODS] + [
        ("all", config_mesh)
    ]:
        v = np.array([r["L1"][T_END] for r in group])
        ensemble[name] = {
            "n": len(v),
            "mean": float(v.mean()),
            "std": float(v.std(ddof=1)) if len(v) > 1 else float("nan"),
            "standard_error": float(v.std(ddof=1) / np.sqrt(len(v)))
            if len(v) > 1
            else float("nan"),
        }
    b, d = ensemble["baseline"], ensemble["defaults"]
    ensemble["difference_of_means_in_standard_errors"] = abs(d["mean"] - b["mean"]) / np.hypot(
        b["standard_error"], d["standard_error"]
    )
    probes = {}
    for r in runs:
        if r.get("variant") is None:
            continue
        key = r["variant"].replace("0.99 rtol", "").strip(", ") or "finest tolerance"
        probes.setdefault(f"{r['method']}, {key}", []).append(r)
    probe_rows = {
        name: {
            "runs": [(p["rtol"], p["L1"][T_END]) for p in ps],
            "L1_final_spread": _spread([p["L1"][T_END] for p in ps]),
        }
        for name, ps in probes.items()
    }
    for name, row in probe_rows.items():  # the sensitivity probe's partner: the finest run
        method, key = name.split(", ", 1)
        if key == "finest tolerance":
            ref = by[method, refs[method]["rtol"]]
            row["runs"].insert(0, (ref["rtol"], ref["L1"][T_END]))
            row["L1_final_spread"] = _spread([x[1] for x in row["runs"]])
    return {
        "references": refs,
        "mean_of_finest": converged,
        "finest_difference": refs["defaults"]["L1"] / refs["baseline"]["L1"] - 1,
        "pairs": table,
        "loosest_rtol_within_1pc": loosest,
        "spread_over_study": spread,
        "probes": probe_rows,
        "ensemble_L1_final": ensemble,
    }


def markdown(out: dict) -> str:
    """The runs and the analysis as Markdown tables."""
    lines = [
        "| rtol | method | L1(31.613) | L1(20) | L1(25) | L1_cos(31.613) | steps (rejected) "
        "| evaluations | remeshes | wall (s) | CPU (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in out["runs"]:
        name = r["method"] + (f" ({r['variant']})" if r.get("variant") else "")
        L1 = r["L1"]
        lines.append(
            f"| {r['rtol']:.3g} | {name} | {L1[T_END]:.4f} | {L1['20']:.5f} | {L1['25']:.4f} "
            f"| {r['L1_cos_final']:.4f} | {r['steps']} ({r['rejected']}) | {r['evaluations']} "
            f"| {r['remeshes']} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} |"
        )
    a = out["analysis"]
    if "pairs" not in a:
        return "\n".join(lines) + "\n"
    lines += [
        "",
        f"Mean of the two finest-tolerance L1(31.613): {a['mean_of_finest']:.4f} (the two "
        f"{100 * abs(a['finest_difference']):.1f} % apart). Loosest tolerance with all three "
        f"distances within 1 %: {a['loosest_rtol_within_1pc']}.",
        "",
        "| rtol | baseline vs mean of finest | defaults vs mean of finest "
        "| defaults vs baseline | at t = 20 | at t = 25 | speed-up wall | speed-up CPU "
        "| all within 1 % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in a["pairs"]:
        lines.append(
            f"| {p['rtol']:.3g} | {100 * p['baseline_vs_finest']:+.2f} % "
            f"| {100 * p['defaults_vs_finest']:+.2f} % "
            f"| {100 * p['defaults_vs_baseline']:+.2f} % "
            f"| {100 * p['defaults_vs_baseline_20']:+.2f} % "
            f"| {100 * p['defaults_vs_baseline_25']:+.2f} % | {p['speedup_wall']} "
            f"| {p['speedup_cpu']} | {'yes' if p['within_1pc'] else 'no'} |"
        )
    lines += [
        "",
        "Spread (largest - smallest over the mean) of L1 over the study's runs:",
        "",
        "| t | mean | min | max | spread, all | " + " | ".join(METHODS) + " |",
        "|---|---|---|---|---|" + "---|" * len(METHODS),
    ]
    for t, s in a["spread_over_study"].items():
        per = " | ".join(f"{100 * s[f'spread_{m}']:.1f} %" for m in METHODS)
        lines.append(
            f"| {t} | {s['mean']:.4f} | {s['min']:.4f} | {s['max']:.4f} "
            f"| {100 * s['spread']:.1f} % | {per} |"
        )
    if a["probes"]:
        lines += ["", "| probe | (rtol, L1(31.613)) | spread |", "|---|---|---|"]
        for name, p in a["probes"].items():
            pts = ", ".join(f"({rt:.3g}, {v:.4f})" for rt, v in p["runs"])
            lines.append(f"| {name} | {pts} | {100 * p['L1_final_spread']:.1f} % |")
    sp = out.get("speed", {})
    if sp.get("pairs"):
        lines += [
            "",
            f"Speed at rtol = {sp['rtol']:g}, pairs in one process (baseline, then defaults):",
            "",
            "| pair | baseline wall / CPU (s) | defaults wall / CPU (s) | speed-up wall "
            "| speed-up CPU |",
            "|---|---|---|---|---|",
        ]
        for i, r in enumerate(sp["pairs"]):
            b, d = r["baseline"], r["defaults"]
            lines.append(
                f"| {i + 1} | {b['wall_s']:.1f} / {b['cpu_s']:.1f} "
                f"| {d['wall_s']:.1f} / {d['cpu_s']:.1f} | {r['speedup_wall']} "
                f"| {r['speedup_cpu']} |"
            )
        lines.append(
            f"| median | | | {sp['median_speedup_wall']:.2f} | {sp['median_speedup_cpu']:.2f} |"
        )
    e = a["ensemble_L1_final"]
    lines += [
        "",
        "L1(31.613) over the runs at the configuration's mesh (every tolerance):",
        "",
        "| runs | n | mean | std | standard error |",
        "|---|---|---|---|---|",
    ]
    for name in (*METHODS, "all"):
        s = e[name]
        lines.append(
            f"| {name} | {s['n']} | {s['mean']:.4f} | {s['std']:.4f} | {s['standard_error']:.4f} |"
        )
    lines += [
        "",
        "Difference of the two methods' means: "
        f"{e['difference_of_means_in_standard_errors']:.2f} standard errors.",
    ]
    return "\n".join(lines) + "\n"


def speed(out: dict) -> dict:
    """The speed-ups of the pairs at ``RTOL_CONFIG`` (the study's and the repeats)."""
    study = {
        r["method"]: r for r in out["runs"] if r["rtol"] == RTOL_CONFIG and r.get("variant") is None
    }
    pairs = [p for p in [study, *out.get("speed_pairs", [])] if len(p) == len(METHODS)]
    rows = [
        {
            **{m: {k: p[m][k] for k in ("wall_s", "cpu_s")} for m in METHODS},
            "L1_final": {m: p[m]["L1"][T_END] for m in METHODS},
            "speedup_wall": round(p["baseline"]["wall_s"] / p["defaults"]["wall_s"], 2),
            "speedup_cpu": round(p["baseline"]["cpu_s"] / p["defaults"]["cpu_s"], 2),
        }
        for p in pairs
    ]
    if not rows:
        return {"rtol": RTOL_CONFIG, "pairs": []}
    return {
        "rtol": RTOL_CONFIG,
        "pairs": rows,
        "median_speedup_wall": float(np.median([r["speedup_wall"] for r in rows])),
        "median_speedup_cpu": float(np.median([r["speedup_cpu"] for r in rows])),
    }


def write(out: dict) -> None:
    """The results so far to ``JSON`` and ``MD``."""
    import monolayer._version

    out["analysis"] = analyse(out["runs"])
    out["speed"] = speed(out)
    out["monolayer_version"] = monolayer._version.__version__
    out["machine"] = platform.platform()
    out["date_utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    RESULTS.mkdir(exist_ok=True)
    JSON.write_text(json.dumps(out, indent=2))
    MD.write_text(markdown(out))


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rtols", type=float, nargs="+", default=list(RTOLS))
    parser.add_argument("--max-wall", type=float, default=300.0, help="seconds (default 300)")
    parser.add_argument("--resume", action="store_true", help="keep the runs done")
    parser.add_argument("--no-probes", action="store_true", help="the study only")
    parser.add_argument("--speed-repeats", type=int, default=3, help="pairs at rtol = 1e-4")
    args = parser.parse_args(argv)

    out = {
        "case": "examples/fig4e.toml (Lambda = 1, beta = 0.1, k = 0.25, L10 = 1e-3, t = 31.613)",
        "methods": METHODS,
        "runs": [],
    }
    if args.resume and JSON.exists():
        old = json.loads(JSON.read_text())
        out["runs"], out["speed_pairs"] = old["runs"], old.get("speed_pairs", [])
    done = {(r["method"], r["rtol"], r.get("variant")) for r in out["runs"]}

    def once(method: str, rtol: float, variant: str | None = None, **extra) -> dict | None:
        if (method, rtol, variant) in done:
            return None
        r = run(method, rtol, variant, **extra)
        out["runs"].append(r)
        write(out)
        return r

    active = set(METHODS)
    for r in out["runs"]:  # a method too slow at a tolerance goes no finer
        if r.get("variant") is None and r["wall_s"] > args.max_wall:
            active.discard(r["method"])
    for rtol in sorted(args.rtols, reverse=True):
        for m in [m for m in METHODS if m in active]:
            r = once(m, rtol)
            if r is not None and r["wall_s"] > args.max_wall:
                active.discard(m)
    if not args.no_probes:
        for m in METHODS:
            study = [r for r in out["runs"] if r["method"] == m and not r.get("variant")]
            finest = min(r["rtol"] for r in study)
            once(m, 0.99 * finest, "0.99 rtol")
        fine = f"h_edge = {H_FINE}"
        for m in METHODS:
            once(m, 1e-4, fine, h_edge=H_FINE)
            once(m, 0.99e-4, f"{fine}, 0.99 rtol", h_edge=H_FINE)
    pairs = out.setdefault("speed_pairs", [])
    while len(pairs) < args.speed_repeats:
        pair = {}
        for m in METHODS:
            r = run(m, RTOL_CONFIG, "speed")
            pair[m] = {k: r[k] for k in ("wall_s", "cpu_s", "steps", "evaluations", "L1")}
        pairs.append(pair)
        write(out)
    write(out)
    print(MD.read_text())
    return out


if __name__ == "__main__":
    main()
