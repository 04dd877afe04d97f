"""Level-set engine, time stepping: runs against the base flow and the linear theory.

Physics: the edge {phi = 0} moves with the tissue's normal velocity (eq. kinematic); phi is
transported semi-Lagrangianly by the extended velocity, with Heun's method in time
(``monolayer.levelset.evolution``). Three studies, printed as Markdown tables (quoted in
``docs/levelset.md``):

* flat front from L0 = 1 (Lambda = beta = 1, alpha = -0.5) to t = 2 against
  ``monolayer.front_position``: error against dt for the two velocity extensions and two
  meshes (the observed order in dt);
* a cosine edge 1 + 0.01 cos kx to t = 2 against ``monolayer.perturbation_amplitude``
  (the amplitude ratio L1(t)/L1(0)), for two (k, parameters) and two steps;
* a quarter disc from R = 1 to t = 2 against ``monolayer.radial.radius`` and against Heun's
  method applied to the radial ODE dR/dt = u(R) with the same steps (the time-stepping
  error alone);
* the paper's Fig. 0 parameters (Lambda = 8, beta = 1.5, alpha = -1.4) with one wavelength
  k = 3.2 from L1 = 1e-3, adaptive steps to t = 10, against the linear theory;
* the cost of one field solve (geometry, polarity, velocity, extension) on a background of
  the size of the paper's Fig. 0 case (Lambda = 8, k = 3.2, h = 0.02).

Run: ``.venv/bin/python validation/levelset_evolution.py`` (about 2 minutes).
"""

from __future__ import annotations

import math
import time

import ngsolve as ngs
import numpy as np

import monolayer as ml
from monolayer import Parameters
from monolayer.levelset import CutGeometry, cosine_front, flat_front, strip
from monolayer.levelset.evolution import LevelSetEvolution
from monolayer.levelset.extension import extend_velocity
from monolayer.levelset.fields import CutFieldSolver

# Parameters
FLAT = (1.0, 1.0, -0.5)
T_END = 2.0
STEPS = (0.4, 0.2, 0.1)
MODES = [(1.0, (0.0, 0.0, 0.0)), (2.0, (1.0, 1.0, -0.5))]


def flat_table() -> None:
    print(
        f"\nFlat front from L0 = 1, Lambda, beta, alpha = {FLAT}, t = {T_END:g}: "
        f"L0(t) = {float(ml.front_position([0, T_END], *FLAT).L0[-1]):.8f}\n"
    )
    print("| extension | h | dt | L0 err at t = 2 | order in dt | wall [s] |")
    print("|---|---|---|---|---|---|")
    for extension in ("closest-point", "harmonic"):
        for h in (0.1, 0.05):
            errs = []
            for dt in STEPS:
                run = LevelSetEvolution(
                    Parameters(*FLAT), strip(10.0, 1.6, h), flat_front(1.0), extension=extension
                )
                res = run.run(T_END, dt)
                exact = ml.front_position(res.t, *FLAT).L0
                errs.append(res.mean_position[-1] - exact[-1])
                order = "-" if len(errs) == 1 else f"{math.log2(errs[-2] / errs[-1]):.2f}"
                print(
                    f"| {extension} | {h:g} | {dt:g} | {errs[-1]:.2e} | {order} | "
                    f"{res.wall_time:.2f} |",
                    flush=True,
                )


def mode_table() -> None:
    print("\nCosine edge 1 + 0.01 cos kx, t = 2 (closest-point extension, h = 0.1)\n")
    print(
        "| k | Lambda, beta, alpha | dt | L1(2)/L1(0) | linear theory | relative err "
        "| max L0 err | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for k, P in MODES:
        for dt in (0.2, 0.1):
            run = LevelSetEvolution(Parameters(*P), strip(k, 1.8, 0.1), cosine_front(1.0, 0.01, k))
            res = run.run(T_END, dt)
            lin = ml.perturbation_amplitude(k, res.t, *P).amplitude[:, 0]
            ratio = res.amplitude / res.amplitude[0]
            L0 = ml.front_position(res.t, *P).L0
            print(
                f"| {k:g} | {P} | {dt:g} | {ratio[-1]:.6f} | {lin[-1]:.6f} | "
                f"{ratio[-1] / lin[-1] - 1:.2e} | {np.abs(res.mean_position - L0).max():.1e} "
                f"| {res.wall_time:.1f} |",
                flush=True,
            )


def heun(f, y0: float, t_end: float, n: int) -> float:  # noqa: ANN001
    y, dt = y0, t_end / n
    for _ in range(n):
        ys = y + dt * f(y)
        y = y + 0.5 * dt * (f(y) + f(ys))
    return y


def disc_table() -> None:
    from monolayer import radial
    from monolayer.levelset import disc, quadrant

    print("\nQuarter disc from R = 1 to t = 2: R = sqrt(4 area / pi)\n")
    print(
        "| Lambda, beta, alpha, Ca | h | dt | R - R_exact | R - R_Heun | R_Heun - R_exact "
        "| wall [s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for P in ((0.0, 0.0, 0.0, 0.0), (1.0, 0.5, -0.5, 0.1)):
        exact = float(radial.radius([0.0, T_END], 1.0, *P).R[-1])
        for h, dt in ((0.1, 0.4), (0.1, 0.2), (0.1, 0.1), (0.05, 0.2)):
            res = LevelSetEvolution(Parameters(*P), quadrant(1.6, h), disc(1.0)).run(T_END, dt)
            R = math.sqrt(4 * res.area[-1] / math.pi)
            stepped = heun(
                lambda r, P=P: float(radial.edge_speed(r, *P)), 1.0, T_END, round(T_END / dt)
            )
            print(
                f"| {P} | {h:g} | {dt:g} | {R - exact:.2e} | {R - stepped:.2e} | "
                f"{stepped - exact:.2e} | {res.wall_time:.1f} |",
                flush=True,
            )


def fig0_table() -> None:
    k, P = 3.2, (8.0, 1.5, -1.4)
    print(f"\nFig. 0 parameters {P}, k = {k:g}, edge 1 + 1e-3 cos kx, adaptive to t = 10\n")
    print(
        "| h | tol | steps | rejected | solves | L1(10)/L1(0) | linear theory | relative err "
        "| max L0 err | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for h, tol in ((0.04, 1e-5),):
        run = LevelSetEvolution(Parameters(*P), strip(k, 1.6, h), cosine_front(1.0, 1e-3, k))
        res = run.run(10.0, 0.2, tol=tol)
        lin = ml.perturbation_amplitude(k, res.t, *P).amplitude[:, 0]
        L0 = ml.front_position(res.t, *P).L0
        ratio = res.amplitude / res.amplitude[0]
        print(
            f"| {h:g} | {tol:g} | {len(res.t) - 1} | {res.rejected} | {res.solves} | "
            f"{ratio[-1]:.5f} | {lin[-1]:.5f} | {ratio[-1] / lin[-1] - 1:.1e} | "
            f"{np.abs(res.mean_position - L0).max():.1e} | {res.wall_time:.0f} |",
            flush=True,
        )


def cost_table() -> None:
    k, P = 3.2, Parameters(8.0, 1.5, -1.4)
    print(f"\nOne field solve, k = {k:g}, {P}, edge 1 + 1e-3 cos kx, background height 1.6\n")
    print("| h | triangles | active | dofs u | geometry [s] | fields [s] | extension [s] |")
    print("|---|---|---|---|---|---|---|")
    for h in (0.04, 0.02):
        bg = strip(k, 1.6, h)
        from monolayer.levelset.transport import NodalP2

        nodal = NodalP2(bg)
        phi = nodal.interpolate(cosine_front(1.0, 1e-3, k))
        t0 = time.perf_counter()
        g = CutGeometry(bg, phi)
        t1 = time.perf_counter()
        f = CutFieldSolver(g, P).solve()
        t2 = time.perf_counter()
        extend_velocity(f, nodal, phi)
        t3 = time.perf_counter()
        print(
            f"| {h:g} | {bg.mesh.ne} | {g.n_active} | {f.ndof['u']} | {t1 - t0:.3f} | "
            f"{t2 - t1:.3f} | {t3 - t2:.3f} |",
            flush=True,
        )


def main() -> None:
    ngs.SetNumThreads(1)
    flat_table()
    mode_table()
    disc_table()
    fig0_table()
    cost_table()
    print()


if __name__ == "__main__":
    main()
