"""The area budget of the Fig. 4(e) and Fig. 0 runs through their changes of topology.

Every run records ``area_flux`` (the time integral of the edge flux of u.n), ``area_numerical``
(the area changed by remeshing and changes of topology) and ``area_residual`` (what neither
explains: the time-integration error). This script runs, as a user would,

* ``Simulation.from_config("examples/fig4e.toml", amplitude=1e-2)`` to t = 31.613 (its trough
  pinches off against its mirror image from t = 19.9), and
* ``Simulation.from_config("examples/fig0.toml")`` to its t = 216 (18 h; fingers, holes), and
  the same to t = 120 alone (``fig0_t120``),

and writes, per run, the largest ``|area_residual| / area`` and ``|area_numerical| / area``
over the outputs, the area changed by each operation, and the mean front ``L_mean`` against
the flat front ``L0(t)`` of the same parameters (:func:`monolayer.front_position`), with the
part of the gap that the numerics made, ``-(area_numerical + area_residual) / W``, separated
from the physics. Results: ``validation/results/area_budget.json`` and the time series
``validation/results/area_budget_<run>.nc``; picture: ``docs/img/area_budget.png``.

Run: ``python validation/area_budget.py [fig4e] [fig0] [fig0_t120] [--plot]`` (fig4e about 6
to 20 minutes on one core, fig0_t120 about 3; fig0 to 18 h more than two hours with the current
solver; ``--plot`` redraws the picture from the saved time series).
"""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import xarray as xr

import monolayer as ml
from monolayer.freeboundary import Simulation

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "validation" / "results"
OUT = RESULTS / "area_budget.json"
PICTURE = ROOT / "docs" / "img" / "area_budget.png"
RUNS = {
    "fig4e": ("examples/fig4e.toml", {"amplitude": 1e-2}, None),
    "fig0": ("examples/fig0.toml", {}, None),
    "fig0_t120": ("examples/fig0.toml", {}, 120.0),
}


def front_gap(ts: xr.Dataset, width: float, params: ml.Parameters) -> dict[str, np.ndarray]:
    """The mean front against the flat front, and the part of the gap made by the numerics.

    With :math:`W` the half-cell's width, :math:`W \\bar L = A + A_{holes} - A_{islands}` and
    :math:`A = A_0 + A_{flux} + A_{num} + A_{res}`, the gap :math:`L_0 - \\bar L` splits into
    the physics, :math:`L_0 - (A_0 + A_{flux} + A_{holes} - A_{islands})/W`, and the numerics,
    :math:`-(A_{num} + A_{res})/W`.
    """
    t = ts.t.values
    L0 = ml.front_position(t, params.Lambda, params.beta, params.alpha).L0
    numerics = -(ts.area_numerical.values + ts.area_residual.values) / width
    gap = L0 - ts.L_mean.values
    return {"t": t, "L0": L0, "L_mean": ts.L_mean.values, "gap": gap, "numerics": numerics}


def run(name: str) -> dict:
    """Run ``name`` of :data:`RUNS`; its budget, and its time series saved beside."""
    config, overrides, t_end = RUNS[name]
    sim = Simulation.from_config(ROOT / config, **overrides)
    t_end = float(sim.config.t_end if t_end is None else t_end)
    outputs = sim.config.output_times()
    outputs = np.union1d(outputs[outputs <= t_end], [t_end])
    wall0 = time.perf_counter()
    res = sim.run(t_end, output_times=outputs)
    wall = time.perf_counter() - wall0
    ts = res.timeseries
    ts.to_netcdf(RESULTS / f"area_budget_{name}.nc", engine="h5netcdf")
    area = ts.area.values
    gap = front_gap(ts, sim.width, sim.params)
    events = [dict(e) for e in sim.state.events]
    by_event = sorted(events, key=lambda e: -abs(float(e.get("area_change", 0.0))))
    return {
        "config": config,
        "overrides": overrides,
        "t_end": t_end,
        "status": int(res.status),
        "message": res.message,
        "t_reached": float(res.t),
        "wall_time_s": round(wall, 1),
        "steps": int(res.stats["steps"]),
        "remeshes": int(res.stats["remeshes"]),
        "events": len(events),
        "events_by_kind": dict(Counter(str(e["kind"]) for e in events)),
        "area_0": float(area[0]),
        "area_end": float(area[-1]),
        "residual_max_rel_outputs": float(np.nanmax(np.abs(ts.area_residual.values / area))),
        "numerical_max_rel_outputs": float(np.nanmax(np.abs(ts.area_numerical.values / area))),
        "residual_max_rel_steps": float(res.stats["area_residual_max"]),
        "numerical_max_rel_steps": float(res.stats["area_numerical_max"]),
        "area_numerical_end": float(ts.area_numerical.values[-1]),
        "area_by_operation": res.stats["area_by_operation"],
        "largest_event_changes": [
            {k: e[k] for k in ("t", "kind", "x", "y", "area_change", "events_in_step")}
            for e in by_event[:5]
        ],
        "front": {
            "t": [float(v) for v in gap["t"][:: max(1, len(gap["t"]) // 12)]] + [t_end],
            "L0": float(gap["L0"][-1]),
            "L_mean": float(gap["L_mean"][-1]),
            "gap": float(gap["gap"][-1]),
            "gap_numerics": float(gap["numerics"][-1]),
        },
    }


def plot() -> None:
    """Budget and front gap of every saved run, one column per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    saved = [n for n in RUNS if (RESULTS / f"area_budget_{n}.nc").exists()]
    if not saved:
        return
    fig, axes = plt.subplots(2, len(saved), figsize=(5.5 * len(saved), 6.5), squeeze=False)
    for col, name in enumerate(saved):
        ts = xr.open_dataset(RESULTS / f"area_budget_{name}.nc", engine="h5netcdf")
        sim_params = ml.Parameters(
            ts.attrs["param_Lambda"],
            ts.attrs["param_beta"],
            ts.attrs["param_alpha"],
            ts.attrs.get("param_Ca", 0.0),
        )
        width = np.pi / float(ts.attrs["k"])
        t, area = ts.t.values, ts.area.values
        ax = axes[0, col]
        ax.semilogy(t, np.abs(ts.area_numerical.values) / area, label="|area_numerical| / area")
        ax.semilogy(t, np.abs(ts.area_residual.values) / area, label="|area_residual| / area")
        ax.axhline(1e-3, color="0.6", ls=":", lw=1, label="area_warning (default)")
        ax.set_title(f"{name}: {RUNS[name][0]}", fontsize=9)
        ax.set_xlabel("t")
        ax.legend(fontsize=8)
        gap = front_gap(ts, width, sim_params)
        ax = axes[1, col]
        ax.plot(t, -gap["gap"], label=r"$\bar L - L_0$: mean front less the flat front")
        ax.plot(t, -gap["numerics"], ":", lw=2, label=r"of it numerics, $(A_{num} + A_{res})/W$")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_yscale("symlog", linthresh=1e-5)
        ax.set_xlabel("t")
        ax.set_ylabel("front position difference")
        ax.legend(fontsize=8)
    fig.tight_layout()
    PICTURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(PICTURE, dpi=110)


def markdown(results: dict) -> str:
    """The table of the saved runs and the mean front against the flat front (the numbers
    of ``docs/freeboundary.md``, *The area budget*)."""
    lines = [
        "| run | t reached | steps | remeshes | changes of topology | max residual | "
        "max numerical | numerical: remeshes | numerical: topology |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    fronts = [
        "| run | t | flat front L0 | mean front | L0 - mean | of it numerics |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in results.items():
        ops = dict(r["area_by_operation"])
        remesh = ops.pop("remesh", 0.0)
        lines.append(
            f"| {name} ({r['config']}{', ' + str(r['overrides']) if r['overrides'] else ''}) "
            f"| {r['t_reached']:.5g} | {r['steps']} | {r['remeshes']} | {r['events']} | "
            f"{r['residual_max_rel_outputs']:.2g} | {r['numerical_max_rel_outputs']:.2g} | "
            f"{remesh / r['area_end']:+.1e} | {sum(ops.values()) / r['area_end']:+.1e} |"
        )
        f = r["front"]
        fronts.append(
            f"| {name} | {r['t_reached']:.5g} | {f['L0']:.4f} | {f['L_mean']:.4f} | "
            f"{f['gap']:+.4f} | {f['gap_numerics']:+.1e} |"
        )
    return "\n".join(
        [
            *lines,
            "",
            "(residual and numerical: largest magnitude over the outputs relative to the area;",
            "the split by operation: net change at the end relative to the area)",
            "",
            *fronts,
        ]
    )


def main(argv: list[str]) -> None:
    names = [a for a in argv if a in RUNS] or ([] if "--plot" in argv else list(RUNS))
    for name in names:
        result = run(name)
        # (read again just before writing: runs of other names may be going on beside)
        results = json.loads(OUT.read_text()) if OUT.exists() else {}
        results[name] = result
        OUT.write_text(json.dumps(results, indent=2) + "\n")
        print(name, json.dumps(result, indent=2))
    plot()
    if OUT.exists():
        table = markdown(json.loads(OUT.read_text()))
        (RESULTS / "area_budget.md").write_text(table + "\n")
        print(table)


if __name__ == "__main__":
    main(sys.argv[1:])
