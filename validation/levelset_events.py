"""Runs of the level-set engine through changes of topology, with the events they record.

Four runs on quadrant backgrounds (mirrors x = 0 and y = 0), each printed with its status,
piece counts and events (``docs/levelset.md``, *Topology events* and *What remains*):

1. a quarter disc of radius 0.7 with a hole of radius 0.12 at (0.35, 0.3), under edge
   tension (``Lambda, beta, alpha, Ca = 1, 1, -0.5, 0.2``): the hole heals;
2. half discs of radius 0.32 at (0.5, 0) and (0, 0.5) (``1, 0.5, 0``) with the predictor
   redistanced: they merge and enclose a hole at the corner;
3. the same without redistancing the predictor: the polarity solve fails in the gap and the
   run stops;
4. a quarter ring about the origin (radii 0.15 and 0.6, ``1, 1, 0, 0.5``): its hole shrinks
   below an element about the corner and does not close (its area is printed).

Run: ``.venv/bin/python validation/levelset_events.py`` (about 10 s).
"""

from __future__ import annotations

import time

import ngsolve as ngs

from monolayer import Parameters
from monolayer.levelset import quadrant
from monolayer.levelset.events import tissue_shape
from monolayer.levelset.evolution import LevelSetEvolution

# Parameters
H = 0.05


def report(name: str, run: LevelSetEvolution, t_end: float, dt: float) -> None:
    start = time.perf_counter()
    res = run.run(t_end=t_end, dt=dt)
    print(f"\n{name}: {res!r} ({time.perf_counter() - start:.1f} s)")
    print("  tissue pieces", res.tissue_pieces.tolist(), " edge pieces", res.edge_pieces.tolist())
    for event in res.events:
        print("  ", event)


def main() -> None:
    ngs.SetNumThreads(1)
    x, y = ngs.x, ngs.y
    r = ngs.sqrt(x**2 + y**2)

    # 1. a hole that heals
    rh = ngs.sqrt((x - 0.35) ** 2 + (y - 0.3) ** 2)
    phi = ngs.IfPos(r - 0.7 - (0.12 - rh), r - 0.7, 0.12 - rh)
    report(
        "hole off the mirrors, Ca = 0.2",
        LevelSetEvolution(Parameters(1.0, 1.0, -0.5, Ca=0.2), quadrant(1.0, H), phi),
        1.0,
        0.1,
    )

    # 2-3. two islands growing into each other
    d1 = ngs.sqrt((x - 0.5) ** 2 + y**2)
    d2 = ngs.sqrt(x**2 + (y - 0.5) ** 2)
    discs = ngs.IfPos(d1 - d2, d2, d1) - 0.32
    for predictor in (True, False):
        report(
            f"two half discs, redistance_predictor={predictor}",
            LevelSetEvolution(
                Parameters(1.0, 0.5, 0.0), quadrant(1.2, H), discs, redistance_predictor=predictor
            ),
            3.0,
            0.2,
        )

    # 4. a hole about the mirror corner
    ring = ngs.IfPos(r - 0.35, r - 0.6, 0.15 - r)
    run = LevelSetEvolution(Parameters(1.0, 1.0, 0.0, Ca=0.5), quadrant(1.0, 0.1), ring)
    report("quarter ring about the origin, Ca = 0.5", run, 1.5, 0.1)
    shape = tissue_shape(run.state[0])
    print(f"  at t = {run.t:g}: {shape!r}, hole areas {[round(h.area, 8) for h in shape.holes]}")


if __name__ == "__main__":
    main()
