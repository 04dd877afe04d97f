# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # A disc and its critical radius
#
# A circular island of radius $R$ spreads when its edge moves outwards, $\dot R > 0$, and
# retracts when it moves inwards. With contractility the sign depends on the size: small
# discs retract, large ones spread, and the critical radius $R_c$ where $\dot R = 0$
# separates them (the paper's Sec. 6; derivation and checks in
# [Discs and rings](../radial.md)). `monolayer.radial` gives the axisymmetric state in
# closed form (Bessel functions); the free-boundary solver runs the same disc.

# %%
import matplotlib.pyplot as plt
import numpy as np

from monolayer import Disc, Parameters, Simulation, radial
from monolayer.freeboundary import MeshSpec

Lambda, beta, alpha = 1.0, 0.5, -2.0

# %% [markdown]
# ## The edge speed and the critical radius
#
# `radial.edge_speed(R, Lambda, beta, alpha)` is $\dot R$ of a disc of radius $R$;
# `radial.critical_radius` finds its sign change (with `.status` and `.message` when
# there is none).

# %%
crit = radial.critical_radius(Lambda, beta, alpha)
print(crit)
R = np.geomspace(0.2, 20, 300)
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.semilogx(R, radial.edge_speed(R, Lambda, beta, alpha))
ax.axhline(0, color="k", lw=0.6)
ax.axvline(crit.R, color="C3", ls="--", label=f"$R_c$ = {crit.R:.4f}")
ax.set(xlabel="$R$", ylabel=r"$\dot R$", title=f"Λ = {Lambda}, β = {beta}, α = {alpha}")
ax.legend()
plt.show()

# %% [markdown]
# ## Trajectories on both sides of $R_c$
#
# `radial.radius(t, R0, ...)` integrates $\dot R = $ `edge_speed`$(R)$; its `.status`
# says whether the disc spread, retracted or reached the end.

# %%
t = np.linspace(0, 10, 201)
fig, ax = plt.subplots(figsize=(6, 3.5))
for R0 in (0.8 * crit.R, 0.98 * crit.R, 1.02 * crit.R, 1.2 * crit.R):
    traj = radial.radius(t, R0, Lambda, beta, alpha)
    ax.plot(traj.t, traj.R, label=f"$R_0$ = {R0:.3f}: {traj.status}")
ax.axhline(crit.R, color="k", lw=0.6, ls="--")
ax.set(xlabel="$t$", ylabel="$R(t)$", yscale="log")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# Over the $(\Lambda, \beta)$ plane at this contractility (`critical_radius_map`, an
# `xarray.Dataset`; NaN where no disc is at rest):

# %%
rc = radial.critical_radius_map(np.linspace(0.5, 4, 8), np.linspace(0, 2, 8), alpha)
print(rc)
rc.R_c.plot(x="beta", y="Lambda", figsize=(5.5, 4))
plt.show()

# %% [markdown]
# ## Edge modes
#
# A perturbed edge $R + R_1\cos m\theta$ grows at the rate $\omega_m(R)$
# (`radial.growth_rate`; $m = 1$ is a translation, $\omega_1 = 0$);
# `radial.most_unstable_mode` maximises over $m \ge 2$.

# %%
m = np.arange(1, 16)
fig, ax = plt.subplots(figsize=(6, 3.5))
for Rj in (crit.R, 4.0, 8.0):
    ax.plot(m, radial.growth_rate(m, Rj, Lambda, beta, alpha), "o-", label=f"R = {Rj:.3g}")
    best = radial.most_unstable_mode(Rj, Lambda, beta, alpha)
    print(f"R = {Rj:.4g}: most unstable m = {best.m}, omega = {best.omega:.4f}")
ax.axhline(0, color="k", lw=0.6)
ax.set(xlabel="$m$", ylabel=r"$\omega_m(R)$")
ax.legend()
plt.show()

# %% [markdown]
# ## The same disc with the free-boundary solver
#
# `Simulation` with `geometry=Disc(R0, m)` runs the wedge $0 \le \theta \le \pi/m$ of a
# disc with $m$-fold mirror symmetry; with `amplitude=0` it stays circular and its mean
# radius should follow `radial.radius`. A coarse mesh and a short time keep this to a few
# seconds.

# %%
R0 = 1.2 * crit.R
sim = Simulation(
    Parameters(Lambda, beta, alpha),
    geometry=Disc(R0=R0, m=4),
    amplitude=0.0,
    mesh=MeshSpec(h_edge=0.1, h_bulk=0.2),
)
res = sim.run(1.0, output_times=np.linspace(0, 1.0, 5))
print(res)
ts = res.timeseries
exact = radial.radius(ts.t.values, R0, Lambda, beta, alpha)
for ti, Rf, Re in zip(ts.t.values, ts.R_mean.values, exact.R, strict=True):
    print(f"t = {ti:.2f}: R_mean (FEM) = {Rf:.6f}, radial.radius = {Re:.6f}")
