"""Benchmark of the growth-rate solvers (issue: linear stability, section Speed).

Measures, in one run:
  (a) closed form `monolayer.growth_rate` on 10^6 random (k, L0) points over the paper's
      parameter ranges (vectorised, compiled);
  (b) the Chebyshev collocation `growth_rate_chebyshev`, per point, on a subset;
  (c) a per-point `scipy.integrate.solve_bvp` baseline of the same ODE system, on a subset;
  (d) a 200 x 200 (Lambda, beta) map of k_S,m and omega_S,m.
Writes benchmarks/results/growth_rate.json and prints a summary.

Run: .venv/bin/python benchmarks/bench_growth_rate.py   (about 1-2 minutes)
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_bvp

import monolayer
from monolayer import base_flow, edge_speed, growth_rate
from monolayer.linear.chebyshev import growth_rate_chebyshev
from monolayer.linear.stability import most_unstable_map

RESULTS = Path(__file__).parent / "results" / "growth_rate.json"


def sample(n: int, rng: np.random.Generator):
    k = 10 ** rng.uniform(-3, 2, n)
    L0 = 10 ** rng.uniform(-1, np.log10(20), n)
    Lambda = rng.uniform(1, 8, n)
    beta = rng.uniform(0.04, 3.2, n)
    alpha = rng.uniform(-10, -0.25, n)
    return k, L0, Lambda, beta, alpha


def omega_solve_bvp(k, L0, Lambda, beta, alpha):
    """Baseline: the perturbation ODEs as a first-order system for scipy's solve_bvp."""
    K = np.hypot(k, Lambda)
    lam_coth = Lambda / np.tanh(Lambda * L0)
    u0L = float(edge_speed(L0, Lambda, beta, alpha))

    def fields(y):
        p0, _ = base_flow(np.clip(y, 0, L0), L0, Lambda, beta, alpha)
        dp0 = Lambda * np.cosh(Lambda * y) / np.sinh(Lambda * L0)
        P = k * np.cosh(K * y) / np.cosh(K * L0)
        dP = k * K * np.sinh(K * y) / np.cosh(K * L0)
        Q = -lam_coth * np.sinh(K * y) / np.sinh(K * L0)
        dQ = -lam_coth * K * np.cosh(K * y) / np.sinh(K * L0)
        return p0, dp0, P, dP, Q, dQ

    def rhs(y, z):
        A, dA, B, dB = z
        p0, dp0, P, dP, Q, dQ = fields(y)
        fx = alpha * (dp0 * P + p0 * dP) - P
        fy = alpha * k * p0 * P + 2 * alpha * (dp0 * Q + p0 * dQ) - Q
        ddA = fx + (2 * k * k + beta) * A + k * dB
        ddB = (fy + (k * k + beta) * B - k * dA) / 2
        return np.vstack([dA, ddA, dB, ddB])

    def bc(za, zb):
        return np.array(
            [
                za[1],
                za[2],
                zb[1] - k * zb[2] - alpha * k,
                2 * zb[3] - (1 - beta * u0L - 2 * alpha * lam_coth),
            ]
        )

    y = np.linspace(0, L0, 200)
    sol = solve_bvp(rhs, bc, y, np.zeros((4, y.size)), tol=1e-8, max_nodes=100000)
    return 0.5 * alpha + sol.sol(L0)[2]


def main() -> None:
    rng = np.random.default_rng(0)
    out: dict = {
        "monolayer_version": monolayer.__version__,
        "machine": platform.platform(),
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
    }

    # (a) closed form, 10^6 points (first call compiles: timed separately)
    n = 10**6
    k, L0, Lambda, beta, alpha = sample(n, rng)
    t0 = time.perf_counter()
    growth_rate(k[:10], L0[:10], Lambda[:10], beta[:10], alpha[:10])
    out["a_first_call_s"] = time.perf_counter() - t0
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        w = growth_rate(k, L0, Lambda, beta, alpha)
        times.append(time.perf_counter() - t0)
    ta = min(times)
    out["a_points"] = n
    out["a_seconds"] = ta
    out["a_points_per_s"] = n / ta

    # (b) Chebyshev per point, and (c) solve_bvp per point, on subsets
    m = 200
    t0 = time.perf_counter()
    wb = np.array(
        [growth_rate_chebyshev(k[i], L0[i], Lambda[i], beta[i], alpha[i]) for i in range(m)]
    )
    tb = time.perf_counter() - t0
    out["b_points"] = m
    out["b_points_per_s"] = m / tb
    out["b_max_rel_diff_vs_a"] = float(np.max(np.abs(wb - w[:m]) / np.maximum(np.abs(w[:m]), 1e-3)))
    # solve_bvp struggles with the thinnest layers: restrict the baseline to kL0, Lambda L0 < 60
    ok = np.where((k * L0 < 60) & (Lambda * L0 < 60))[0][:20]
    t0 = time.perf_counter()
    wc = np.array([omega_solve_bvp(k[i], L0[i], Lambda[i], beta[i], alpha[i]) for i in ok])
    tc = time.perf_counter() - t0
    out["c_points"] = int(ok.size)
    out["c_points_per_s"] = ok.size / tc
    out["c_max_rel_diff_vs_a"] = float(np.max(np.abs(wc - w[ok]) / np.maximum(np.abs(w[ok]), 1e-3)))
    out["ratio_a_over_b"] = out["a_points_per_s"] / out["b_points_per_s"]
    out["ratio_a_over_c"] = out["a_points_per_s"] / out["c_points_per_s"]

    # (d) 200 x 200 map of k_S,m, omega_S,m
    t0 = time.perf_counter()
    ds = most_unstable_map(np.linspace(0, 8, 200), np.linspace(0, 3.2, 200), alpha=-1.0)
    out["d_map_200x200_s"] = time.perf_counter() - t0
    out["d_map_finite"] = bool(np.isfinite(ds.k_max.values).all())

    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2))
    for key, value in out.items():
        print(f"{key:>24}: {value:.4g}" if isinstance(value, float) else f"{key:>24}: {value}")


if __name__ == "__main__":
    main()
