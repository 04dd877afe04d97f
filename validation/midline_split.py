"""A sheet that splits at its midline: independence of the mesh of what follows the split.

The case: Lambda = 1, beta = 1, alpha = -3 (below alpha_c = -0.964: the sheet dewets),
Ca = 0, k = 1, initial edge y = 1 + 0.45 cos 2x (crests on the mirrors, the trough at
x = pi/2). The trough thins towards the midline y = 0 (its height falls from 0.036 at t = 6
to 0.021 at t = 7, without reaching 0 in finite time), the sheet splits there into two
pieces, each bounded by a side mirror, the midline and its free edge, which go on
retracting ([contact] mode = "merge"). Compared over h_edge = 0.1, 0.05, 0.025, with the
split at the merge distance (rupture_height = 0: one local edge spacing, which shrinks with
the mesh) and at a fixed rupture height 0.05: the time of the split, and at t = 8.5 the
tissue area, the area of each piece and the positions where the pieces meet the midline.

Run: python validation/midline_split.py   (writes validation/results/midline_split.json)
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.topology import MergeOnContact, StripBoundary

T_END = 8.5
H_EDGES = (0.1, 0.05, 0.025)
RUPTURE_HEIGHTS = (0.0, 0.05)


def run(h_edge: float, rupture_height: float) -> dict[str, object]:
    sim = Simulation(
        Parameters(Lambda=1.0, beta=1.0, alpha=-3.0),
        1.0,
        0.0,
        modes={2: 0.45},
        mesh=MeshSpec(h_edge=h_edge, h_bulk=2 * h_edge),
        rtol=1e-4,
    )
    merge = MergeOnContact(max_turn=None, rupture_height=rupture_height)
    sim.add_stop_condition("contact", merge)
    t0 = time.perf_counter()
    res = sim.run(T_END, output_times=np.linspace(0.0, T_END, 18))
    splits = [e for e in sim.state.events if e["kind"] == "sheet split at the midline"]
    curve = res.edge
    sheets = curve.sheets if isinstance(curve, StripBoundary) else (curve,)
    return {
        "h_edge": h_edge,
        "rupture_height": rupture_height,
        "status": int(res.status),
        "message": res.message,
        "t": float(res.t),
        "first_split_t": splits[0]["t"] if splits else float("nan"),
        "first_split_x": splits[0]["x"] if splits else float("nan"),
        "events": len(sim.state.events),
        "area": float(res.timeseries.area[-1]),
        "piece_areas": [float(a) for a in curve.piece_areas()]
        if isinstance(curve, StripBoundary)
        else [float(res.timeseries.area[-1])],
        "midline_ends": [
            float(p)
            for s in sheets
            for p, e in zip(s.points[[0, -1], 0], s.ends, strict=True)
            if e == "bottom"
        ],
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    rows = []
    for h, rupture in ((h, r) for r in RUPTURE_HEIGHTS for h in H_EDGES):
        row = run(h, rupture)
        rows.append(row)
        print(json.dumps(row))
    out = Path(__file__).parent / "results" / "midline_split.json"
    out.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
