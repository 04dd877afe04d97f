"""The paper's Fig. 4(e, f) runs through their changes of topology, as a user would run them.

``Simulation.from_config("examples/fig4e.toml", amplitude=1e-2)`` (the trough on x = 0 pinches
against its mirror image from t = 19.86) and ``Simulation.from_config("examples/fig4f.toml")``
(sulcus walls meet from t = 112.16), each with the configuration's numerics and ``[contact]
mode = "merge"``. Recorded per run: status and time reached, the changes of topology by kind
(the run's event log), the hole and island columns of the time series, the smallest element
quality over every accepted step (a degenerate element has quality 0), evaluations and wall
time. Results: ``validation/results/topology_done_when.json``.

Run: ``python validation/topology_done_when.py [fig4e|fig4f ...]`` (about 10 and 20 minutes
on one core).
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from monolayer.freeboundary import Simulation

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "validation" / "results" / "topology_done_when.json"
RUNS = {
    "fig4e": ("examples/fig4e.toml", {"amplitude": 1e-2}),
    "fig4f": ("examples/fig4f.toml", {}),
}


def run(name: str) -> dict:
    """One run of :data:`RUNS` to its configuration's ``t_end``; what it did."""
    config, overrides = RUNS[name]
    sim = Simulation.from_config(ROOT / config, **overrides)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    res = sim.run()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    ts, steps = res.timeseries, res.steps
    events = [dict(ev) for ev in sim.state.events]
    return {
        "config": config,
        "overrides": overrides,
        "stepper": sim.stepper.name,
        "linear_solver": sim.linear_solver,
        "interpolate_outputs": sim.interpolate_outputs,
        "status": int(res.status),
        "message": res.message,
        "t_end": float(sim.config.t_end),
        "t_reached": float(res.t),
        "events": len(events),
        "events_by_kind": dict(Counter(str(ev.get("kind")) for ev in events)),
        "first_event_t": float(events[0]["t"]) if events else None,
        "timeseries_has": {
            k: k in ts for k in ("n_holes", "hole_area", "n_islands", "island_area")
        },
        "n_holes_final": float(ts.n_holes.values[-1]),
        "n_islands_final": float(ts.n_islands.values[-1]),
        "min_quality_over_steps": float(np.nanmin(steps.min_quality.values)),
        "steps": res.stats["steps"],
        "rejected": res.stats["rejected"],
        "evaluations": res.stats["evaluations"],
        "remeshes": res.stats["remeshes"],
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "L_mean_final": float(ts.L_mean.values[-1]),
    }


def main(names: list[str]) -> dict:
    results = json.loads(OUT.read_text()) if OUT.exists() else {}
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
    ).stdout.strip()
    for name in names:
        results[name] = {**run(name), "commit": commit}
        OUT.write_text(json.dumps(results, indent=1) + "\n")
        r = results[name]
        print(
            f"{name}: {r['message']}; {r['events']} events {r['events_by_kind']}; "
            f"min quality {r['min_quality_over_steps']:.3g}; {r['wall_s']} s"
        )
    return results


if __name__ == "__main__":
    main(sys.argv[1:] or list(RUNS))
