"""Level-set engine, fields: cut-FEM polarity and velocity against the closed forms.

Physics: the polarity and force balance of the model solved on {phi < 0} cut out of a fixed
background mesh (``monolayer.levelset``, P2 fields, isoparametric P2 geometry, Nitsche for
p = n, ghost penalty). Three references:

* flat front y = L0 = 1.03 (cut through the mesh): p0 and u0(L0) of ``monolayer.baseflow``;
* quarter disc R = 1 with edge tension: ``monolayer.radial.edge_speed``;
* cosine edge y = 1 + a cos kx: the cos kx mode of dL/dt over a, extrapolated from a = 0.01
  and 0.02, against ``monolayer.growth_rate`` (omega(k, L0 = 1)).

Errors over nested meshes h = 0.2 / 2^r and the observed orders (slope of log err against
log h between successive meshes) are printed as Markdown tables (quoted in
``docs/levelset.md``).

Run: ``.venv/bin/python validation/levelset_fields.py`` (about 10 s).
"""

from __future__ import annotations

import math
import time

import ngsolve as ngs

import monolayer as ml
from monolayer import Parameters, radial
from monolayer.levelset import cosine_front, disc, flat_front, quadrant, solve_fields, strip

# Parameters
L0 = 1.03
H0 = 0.2
LEVELS = 4
FLAT = [Parameters(1.0, 1.0, -0.5), Parameters(8.0, 1.5, -1.4)]
DISC = Parameters(2.0, 1.0, -0.5, 0.1)
MODES = [(1.0, Parameters(0, 0, 0)), (2.0, Parameters(1.0, 1.0, -0.5, 0.05))]


def orders(h: list[float], err: list[float]) -> list[str]:
    out = ["-"]
    for i in range(1, len(h)):
        out.append(f"{math.log(abs(err[i - 1] / err[i])) / math.log(h[i - 1] / h[i]):.2f}")
    return out


def flat_table(p: Parameters) -> None:
    exact = float(ml.edge_speed(L0, p.Lambda, p.beta, p.alpha))
    py = ngs.sinh(p.Lambda * ngs.y) / math.sinh(p.Lambda * L0)
    rows = []
    for r in range(LEVELS):
        bg = strip(10.0, 1.5, H0, refinements=r)
        t0 = time.perf_counter()
        f = solve_fields(p, bg, flat_front(L0))
        wall = time.perf_counter() - t0
        d = f.p - f.geometry.normal
        rows.append(
            (
                bg.h,
                f.ndof["u"],
                f.l2_error(f.p, ngs.CF((0.0, py))),
                math.sqrt(f.edge_mean(ngs.InnerProduct(d, d))),
                f.mean_normal_velocity() - exact,
                wall,
            )
        )
    h = [r[0] for r in rows]
    o = [orders(h, [r[i] for r in rows]) for i in (2, 3, 4)]
    print(f"\nFlat front L0 = {L0}, {p}: u0(L0) = {exact:.10f}\n")
    print(
        "| h | dofs u | L2 err p | order | rms p - n on edge | order | edge speed err | order "
        "| solve [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        print(
            f"| {r[0]:g} | {r[1]} | {r[2]:.2e} | {o[0][i]} | {r[3]:.2e} | {o[1][i]} | "
            f"{r[4]:.2e} | {o[2][i]} | {r[5]:.3f} |"
        )


def disc_table(p: Parameters) -> None:
    exact = float(radial.edge_speed(1.0, p.Lambda, p.beta, p.alpha, p.Ca))
    rows = []
    for r in range(LEVELS):
        bg = quadrant(1.3, H0, refinements=r)
        f = solve_fields(p, bg, disc(1.0))
        g = f.geometry
        rows.append(
            (
                bg.h,
                g.area() - math.pi / 4,
                g.edge_length() - math.pi / 2,
                f.mean_normal_velocity() - exact,
            )
        )
    h = [r[0] for r in rows]
    o = [orders(h, [r[i] for r in rows]) for i in (1, 2, 3)]
    print(f"\nQuarter disc R = 1, {p}: dR/dt = {exact:.10f}\n")
    print("| h | area err | order | length err | order | edge speed err | order |")
    print("|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        print(
            f"| {r[0]:g} | {r[1]:.2e} | {o[0][i]} | {r[2]:.2e} | {o[1][i]} | {r[3]:.2e} | "
            f"{o[2][i]} |"
        )


def mode_table(k: float, p: Parameters) -> None:
    omega = float(ml.growth_rate(k, 1.0, p.Lambda, p.beta, p.alpha, p.Ca))
    a = 0.01
    print(f"\nCosine edge 1 + a cos({k:g} x), {p}: omega = {omega:.10f}\n")
    print("| h | c1/a (a = 0.01) - omega | extrapolated - omega | c0 - u0(1) |")
    print("|---|---|---|---|")
    for r in range(LEVELS - 1):
        bg = strip(k, 1.5, H0, refinements=r)
        f1 = solve_fields(p, bg, cosine_front(1.0, a, k))
        f2 = solve_fields(p, bg, cosine_front(1.0, 2 * a, k))
        r1, r2 = f1.edge_speed_mode(1) / a, f2.edge_speed_mode(1) / (2 * a)
        c0 = f1.edge_speed_mode(0) - float(ml.edge_speed(1.0, p.Lambda, p.beta, p.alpha))
        print(f"| {bg.h:g} | {r1 - omega:.2e} | {(4 * r1 - r2) / 3 - omega:.2e} | {c0:.2e} |")


def main() -> None:
    ngs.SetNumThreads(1)
    for p in FLAT:
        flat_table(p)
    disc_table(DISC)
    for k, p in MODES:
        mode_table(k, p)
    print()


if __name__ == "__main__":
    main()
