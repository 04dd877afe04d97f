"""Cross-check of the linear theory: direct 2D solve vs 1D Chebyshev vs closed form.

Three independent routes to the growth rate omega(k; L0) of the edge mode:

1. ``monolayer.growth_rate`` - the closed form (lead's derivation, exponentials);
2. ``monolayer.linear.chebyshev.growth_rate_chebyshev`` - the same linearised ODEs solved by
   piecewise Chebyshev collocation (p0, P, Q, u0 included);
3. ``monolayer.linear.direct2d.growth_rate_2d`` - the full 2D problem (no linearisation) on
   the domain y < L0 + eps cos kx, Fourier x Chebyshev collocation, omega = c1/eps,
   Richardson-extrapolated in eps.

Route 3 checks the derivation of the linear system itself (signs, normals, curvature,
the transfer of the edge conditions to y = L0); 2 checks the closed-form algebra.

Run:  python validation/linear_crosscheck.py [--full]   (about 20 s; --full about 1 min)
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

import monolayer
from monolayer.linear.chebyshev import growth_rate_chebyshev, solve_perturbation
from monolayer.linear.direct2d import growth_rate_2d, solve_direct2d

# Parameters: (k, L0, Lambda, beta, alpha, Ca) and the Chebyshev degree of the 2D solve
CASES = {
    "parameter-free k=0.5": ((0.5, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "parameter-free k=1.5": ((1.5, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "parameter-free k=3": ((3.0, 1.0, 0.0, 0.0, 0.0, 0.0), 16),
    "friction": ((1.5, 1.0, 1.0, 0.5, 0.0, 0.0), 16),
    "contractility": ((1.5, 1.0, 1.0, 1.0, -0.9, 0.0), 16),
    "surface tension": ((2.0, 1.0, 0.0, 0.0, 0.0, 0.05), 16),
    "all terms": ((2.0, 1.0, 1.0, 1.0, -0.9, 0.05), 16),
    "strong contractility": ((4.0, 0.7, 2.0, 0.2, -2.0, 0.01), 24),
    "edge polarity": ((1.0, 2.0, 3.0, 1.3, -4.0, 0.02), 32),
    "paper Fig. 1b k=3": ((3.0, 1.0, 8.0, 1.5, -1.4, 0.0), 24),
    "paper Fig. 1b k=10": ((10.0, 1.0, 8.0, 1.5, -1.4, 0.01), 24),
}


def rel(a: float, b: float, scale: float) -> float:
    return (a - b) / scale


def section(title: str) -> None:
    print(f"\n# {title}")


def main(full: bool) -> None:
    # Analysis: per-case agreement
    section("omega: 2D (eps=1e-3, Richardson) vs 1D Chebyshev vs closed form")
    print("differences relative to max(|omega|, |alpha|/2)")
    print(f"{'case':22s} {'omega':>14s} {'2D-1D':>9s} {'2D-cf':>9s} {'1D-cf':>9s} {'t2D':>6s}")
    for name, (p, ny) in CASES.items():
        t = time.perf_counter()
        r = growth_rate_2d(*p, eps=1e-3, nx=8, ny=ny)
        t2 = time.perf_counter() - t
        w1 = growth_rate_chebyshev(*p)
        wc = float(monolayer.growth_rate(*p))
        s = max(abs(w1), abs(p[4]) / 2)
        print(
            f"{name:22s} {w1:14.10f} {rel(r.omega, w1, s):9.1e} {rel(r.omega, wc, s):9.1e} "
            f"{rel(w1, wc, s):9.1e} {t2:5.2f}s"
        )

    section("2D: c1/eps - omega = O(eps^2)  (case 'all terms', ny=16)")
    p = CASES["all terms"][0]
    w1 = growth_rate_chebyshev(*p)
    eps = np.array([0.04, 0.02, 0.01, 0.005])
    err = np.array([abs(solve_direct2d(*p, eps=e, nx=8, ny=16).omega - w1) for e in eps])
    for e, d in zip(eps, err, strict=True):
        print(f"eps={e:<6g} |err|/omega={d / abs(w1):.3e}")
    print(f"fitted order {np.polyfit(np.log(eps), np.log(err), 1)[0]:.3f}")

    section("2D: convergence in eta (eps=0.05) and x (eps=0.2); case k=3, L0=1, Lambda=2")
    p = (3.0, 1.0, 2.0, 1.0, -2.0, 0.01)
    ref = solve_direct2d(*p, eps=0.05, nx=8, ny=40).omega
    for n in (6, 8, 10, 12, 14, 16):
        e = abs(solve_direct2d(*p, eps=0.05, nx=8, ny=n).omega - ref) / abs(ref)
        print(f"ny={n:3d} rel err {e:.2e}")
    ref = solve_direct2d(*p, eps=0.2, nx=24, ny=32).omega
    for n in (4, 6, 8, 10, 12):
        e = abs(solve_direct2d(*p, eps=0.2, nx=n, ny=32).omega - ref) / abs(ref)
        print(f"nx={n:3d} rel err {e:.2e}")

    section("1D Chebyshev: error vs degree per panel")
    for p, ns in (
        ((1.5, 1.0, 1.0, 1.0, -0.9, 0.05), range(4, 17, 2)),
        ((30.0, 4.0, 2.0, 0.3, -3.0, 0.01), range(8, 29, 4)),
    ):
        ref = solve_perturbation(*p, n=48).omega
        row = []
        for n in ns:
            sol = solve_perturbation(*p, n=n)
            row.append(f"n={n}:{abs(sol.omega - ref) / abs(ref):.1e}")
        print(p, f"({sol.panels} panels)", " ".join(row))

    section("1D Chebyshev vs closed form over the parameter box (incl. resonances)")
    ks = [1e-3, 0.05, 0.7, 1.48, 5.0, 30.0, 100.0] if full else [1e-3, 0.7, 5.0, 100.0]
    L0s = [0.1, 1.0, 4.0, 20.0] if full else [0.1, 1.0, 20.0]
    worst: dict[str, float] = {}
    times = []
    for k, L0, Lam, a, Ca in itertools.product(
        ks, L0s, [0.0, 0.5, 2.0, 8.0], [0.0, -1.0, -10.0], [0.0, 0.05]
    ):
        for b in sorted({b for b in (0, 0.3, 3.2, Lam**2, 2 * Lam**2, 8 * Lam**2) if b <= 10}):
            t = time.perf_counter()
            w = growth_rate_chebyshev(k, L0, Lam, b, a, Ca)
            times.append(time.perf_counter() - t)
            wc = float(monolayer.growth_rate(k, L0, Lam, b, a, Ca))
            kind = (
                "beta=0"
                if b == 0
                else "resonant"
                if b in (Lam**2, 2 * Lam**2, 8 * Lam**2)
                else "generic"
            )
            key = f"Lambda{'=' if Lam == 0 else '>'}0, {kind}"
            d = abs(w - wc) / max(abs(wc), abs(a) / 2, 1e-3)
            worst[key] = max(worst.get(key, 0.0), d)
    print("max |d omega| / max(|omega|, |alpha|/2, 1e-3):")
    for key, v in sorted(worst.items()):
        print(f"  {key:28s} {v:.1e}")
    t = 1e3 * np.array(times)
    print(
        f"growth_rate_chebyshev per point ({t.size} points): median {np.median(t):.1f} ms, "
        f"95% {np.percentile(t, 95):.1f} ms, max {t.max():.1f} ms"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="denser parameter box")
    main(ap.parse_args().full)
