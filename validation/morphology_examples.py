"""The morphology classifier on real runs: one of each class, and the sensitivity of a split.

Three points of the (alpha, beta) diagram at Lambda = 2, k = 0.5 with the numerics of the
sweep kind ``morphology`` (examples/sweep_morphology_alpha_beta.toml): alpha = -1.5,
beta = 1 (retracting), alpha = 0, beta = 0 (harmonic: one cusped finger), alpha = 0,
beta = 1 (tip-splitting). The tip-splitting point is run again with another random seed, a
finer mesh (h_edge = 0.075, h_bulk = 0.3), a tighter tolerance (rtol = 1e-5) and without
the noise seed, to show which of its numbers depend on the numerics.

Run: python validation/morphology_examples.py
(writes docs/img/morphology_examples.png and validation/results/morphology_examples.json;
the time series go to out/morphology_examples/*.nc; about 2 CPU minutes)
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from monolayer.analysis.morphology import classify, harmonic_ratio_history, result_timeseries
from monolayer.freeboundary import Simulation
from monolayer.plotting.morphology import plot_morphology_runs
from monolayer.sweep.kinds import _morphology_config, get_kind

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "out" / "morphology_examples"
FIXED = {"Lambda": 2.0, "k": 0.5, "amplitude": 0.05, "noise": 2e-3, "noise_modes": 12}
RUNS = {
    "retracting": {"alpha": -1.5, "beta": 1.0},
    "harmonic": {"alpha": 0.0, "beta": 0.0, "L_max": 20.0},
    "tip-splitting": {"alpha": 0.0, "beta": 1.0},
    "tip-splitting, seed 1": {"alpha": 0.0, "beta": 1.0, "seed": 1},
    "tip-splitting, h_edge 0.075": {"alpha": 0.0, "beta": 1.0, "h_edge": 0.075, "h_bulk": 0.3},
    "tip-splitting, rtol 1e-5": {"alpha": 0.0, "beta": 1.0, "rtol": 1e-5},
    "no noise": {"alpha": 0.0, "beta": 1.0, "noise": 0.0},
}
PICTURE = ("retracting", "harmonic", "tip-splitting")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    kind = get_kind("morphology")
    records, datasets = {}, {}
    for name, change in RUNS.items():
        point = kind.complete({**FIXED, **change})
        kind.validate_point(point)
        sim = Simulation.from_config(_morphology_config(point))
        if point["L_max"]:
            sim.add_stop_condition(
                "L_max", lambda s, L=point["L_max"]: s.last_record()["L_mean"] > L
            )
        cpu = time.process_time()
        result = sim.run(point["t_end"])
        cpu = time.process_time() - cpu
        ds = result_timeseries(result)
        ds.to_netcdf(OUT / f"{name.replace(' ', '_').replace(',', '')}.nc")
        m = classify(ds)
        R = harmonic_ratio_history(ds)
        records[name] = {
            "point": {k: point[k] for k in ("Lambda", "beta", "alpha", "seed", "noise")},
            "mesh": [ds.attrs["h_edge"], ds.attrs["h_bulk"]],
            "rtol": point["rtol"],
            "class": m.name,
            "reason": m.reason,
            "t": m.t,
            "fingers": m.fingers,
            "harmonic_ratio": m.harmonic_ratio,
            "R_max": float(R.max()),
            "amplitude_growth": m.amplitude_growth,
            "front_change": m.front_change,
            "cpu_s": round(cpu, 1),
            "status": int(result.status),
            "message": result.message,
        }
        print(f"{name}: {m!r} ({cpu:.1f} s CPU)")
        datasets[name] = ds
    (ROOT / "validation" / "results").mkdir(exist_ok=True)
    out = ROOT / "validation" / "results" / "morphology_examples.json"
    out.write_text(json.dumps(records, indent=2) + "\n")
    picture = {
        f"Λ = 2, α = {RUNS[name]['alpha']:g}, β = {RUNS[name]['beta']:g}": datasets[name]
        for name in PICTURE
    }
    plot_morphology_runs(picture, ROOT / "docs" / "img" / "morphology_examples.png")


if __name__ == "__main__":
    main()
