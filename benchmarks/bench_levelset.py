"""Benchmark of the level-set engine: wall time per step on the paper's Fig. 0 case.

``Lambda, beta, alpha = 8, 1.5, -1.4``, one wavelength ``k = 3.2``, edge
``L = 1 + 1e-3 cos kx`` on the background ``[0, pi/3.2] x [0, 1.6]`` (``strip(3.2, 1.6, h)``),
fixed steps of ``dt = 0.2`` (Heun: two field evaluations and one redistancing per step),
one thread, at ``h = 0.04`` and ``0.02``. The time of every part of a step (geometry, field
solves, velocity extension, transport, redistancing, event detection) is taken by wrapping
the engine's functions. The edge position and amplitude at the end are written too, so that
two versions of the code can be compared for their results as well as their speed.

Results go to ``benchmarks/results/levelset.json`` under a label (the first argument,
``current`` by default), next to the labels already there.

Run: ``.venv/bin/python benchmarks/bench_levelset.py [label]`` (about a minute).
"""

from __future__ import annotations

import functools
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

import ngsolve as ngs

from monolayer import Parameters
from monolayer.levelset import cosine_front, strip
from monolayer.levelset import evolution as evo

# Parameters
PARAMS = Parameters(Lambda=8.0, beta=1.5, alpha=-1.4)
K, A0, HEIGHT, DT = 3.2, 1e-3, 1.6, 0.2
CASES = {0.04: 6, 0.02: 3}  # h: steps timed (after one warm-up step)
OUT = Path(__file__).parent / "results" / "levelset.json"


def _wrap(module: object, name: str, bucket: str, timings: dict[str, float]) -> None:
    """Time every call of ``module.name`` into ``timings[bucket]``."""
    original = getattr(module, name)

    @functools.wraps(original)
    def timed(*args, **kwargs):  # type: ignore[no-untyped-def]
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            timings[bucket] += time.perf_counter() - t0

    setattr(module, name, timed)


def bench(h: float, steps: int) -> dict:
    timings: dict[str, float] = defaultdict(float)
    bg = strip(K, HEIGHT, h)
    run = evo.LevelSetEvolution(PARAMS, bg, cosine_front(1.0, A0, K))
    run.step(DT)  # warm-up (first solves, caches)
    for name, bucket in [
        ("CutGeometry", "geometry"),
        ("extend_velocity", "extension"),
        ("semi_lagrangian_step", "transport"),
        ("redistance", "redistancing"),
    ]:
        _wrap(evo, name, bucket, timings)
    solve = evo.CutFieldSolver.solve
    _wrap(evo.CutFieldSolver, "solve", "fields", timings)
    t0 = time.perf_counter()
    for _ in range(steps):
        run.step(DT)
    wall = (time.perf_counter() - t0) / steps
    evo.CutFieldSolver.solve = solve
    g = run.state[0]
    # event detection at a record (polygons of the state, compared with themselves)
    t1 = time.perf_counter()
    shape = evo.tissue_shape(g)
    evo.find_events(shape, shape, run.t, run.t)
    detect = time.perf_counter() - t1
    return {
        "h": h,
        "triangles": bg.mesh.ne,
        "active": g.n_active,
        "steps": steps,
        "time_per_step_s": round(wall, 4),
        "per_step_s": {k: round(v / steps, 4) for k, v in sorted(timings.items())},
        "event_detection_per_record_s": round(detect, 4),
        "t": run.t,
        "mean_position": g.area() / bg.width,
        "amplitude": g.edge_mode(1),
    }


def main() -> None:
    label = sys.argv[1] if len(sys.argv) > 1 else "current"
    ngs.SetNumThreads(1)
    rows = []
    for h, steps in CASES.items():
        # (each case on fresh module functions: reload the wrapped names)
        import importlib

        importlib.reload(evo)
        rows.append(bench(h, steps))
        print(json.dumps(rows[-1]))
    results = json.loads(OUT.read_text()) if OUT.exists() else {}
    results["case"] = (
        f"Fig. 0: Lambda, beta, alpha = 8, 1.5, -1.4; k = {K}, L = 1 + {A0:g} cos kx; "
        f"strip(k, {HEIGHT}, h); fixed dt = {DT}; one thread; 2-core machine shared with "
        "another job"
    )
    results[label] = rows
    OUT.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
