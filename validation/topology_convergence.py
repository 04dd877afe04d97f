"""Runs through a change of topology: independence of the merge distance and of the mesh.

The case: Lambda = 1, beta = 0.1, alpha = 0, Ca = 0, k = 1, L10 = 0.3. Its trough meets
its mirror image at x = 0 at t ~ 4.2; from then on the two crests' fronts collide at the
mirror and the trough is sealed, step after step ([contact] mode = "merge"). What follows
must not depend on the merge distance delta (in local edge spacings) nor on h_edge: the
mean front L_mean, the tissue area, L1 and the height of the seam (the edge's end on x = 0)
at t = 6 are compared over delta = 4, 2, 1 and h_edge = 0.1, 0.05, 0.025.

Run: python validation/topology_convergence.py
(writes validation/results/topology_convergence.json)
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.topology import MergeOnContact

T_END = 6.0
#: (h_edge, delta in local edge spacings). Below delta ~ 1 the walls come closer than the
#: resampling spacing of a remesh before they merge, and the remesh fails (measured:
#: delta = 0.5 at h_edge = 0.1 stopped at t = 4.86).
CASES = [(0.1, 4.0), (0.1, 2.0), (0.1, 1.0), (0.05, 2.0), (0.05, 1.0), (0.025, 1.0)]


def run(h_edge: float, delta: float) -> dict[str, float]:
    sim = Simulation(
        Parameters(Lambda=1.0, beta=0.1, alpha=0.0),
        1.0,
        0.3,
        mesh=MeshSpec(h_edge=h_edge, h_bulk=2 * h_edge),
        rtol=1e-4,
    )
    merge = MergeOnContact(merge_distance=delta)
    sim.add_stop_condition("contact", merge)
    t0 = time.perf_counter()
    res = sim.run(T_END, output_times=np.linspace(0.0, T_END, 13))
    ts = res.timeseries
    edge = res.edge.edge if hasattr(res.edge, "edge") else res.edge
    return {
        "h_edge": h_edge,
        "delta": delta,
        "status": int(res.status),
        "message": res.message,
        "first_event_t": sim.state.events[0]["t"] if sim.state.events else float("nan"),
        "events": len(sim.state.events),
        "L_mean": float(ts.L_mean[-1]),
        "area": float(ts.area[-1]),
        "L1": float(ts.L1[-1]),
        "seam_y": float(edge.points[0, 1]),
        "crest_y": float(edge.points[-1, 1]),
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    rows = []
    for h, delta in CASES:
        row = run(h, delta)
        print(json.dumps(row), flush=True)
        rows.append(row)
    out = Path(__file__).parent / "results" / "topology_convergence.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps({"t_end": T_END, "runs": rows}, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
