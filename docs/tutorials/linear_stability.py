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
# # Linear stability in five minutes
#
# The flat front of a spreading monolayer, $y = L_0(t)$, and the growth of a small edge
# perturbation $L_1\cos kx$ on it (the paper's Secs. 3-5; derivations in
# [The model](../model.md) and [Linear stability](../linear.md)). Everything here is a
# closed form or a one-dimensional root find: the notebook runs in a few seconds.
#
# Three questions: how fast does a mode of wavenumber $k$ grow (the dispersion relation
# $\omega(k, L_0)$)? Below which contractility $\alpha_c$ does the sheet retract instead of
# spreading? And where, in the $(\Lambda, \beta)$ plane, does a given contractility wet?

# %%
import matplotlib.pyplot as plt
import numpy as np

import monolayer as ml

# %% [markdown]
# ## Parameters
#
# Four dimensionless groups: $\Lambda = \ell/L_c$ (polarity), $\beta = \xi\ell^2/\mu$
# (friction), $\alpha = \zeta h/(\ell T)$ (contractility, $< 0$ contractile) and
# $\mathrm{Ca}$ (edge tension). `Parameters` validates them and is immutable;
# `PhysicalParameters` converts the paper's Table 1 units (here the values of the paper's
# Fig. 0 caption, two of which lie outside Table 1's ranges: a `ParameterRangeWarning`
# says so, and the conversion goes on).

# %%
p = ml.Parameters(Lambda=1.0, beta=1.0, alpha=-0.9)
phys = ml.PhysicalParameters(ell=100, mu=1e4, h=5, T=0.1, Lc=12.5, zeta=-2.8, xi=1.5)
print(p)
print(phys.to_dimensionless(), f"time unit {phys.time_scale:.4g} h")

# %% [markdown]
# ## The dispersion relation
#
# `growth_rate(k, L0, Lambda, beta, alpha, Ca)` is the frozen-front growth rate
# $\omega(k, L_0)$ of the mode $\cos kx$ (NumPy broadcasting over every argument).
# `LinearStability(params).most_unstable()` finds the most amplified wavenumber
# $k_{S,m}$ and its rate at $L_0 = 1$.

# %%
k = np.geomspace(1e-2, 20, 300)
fig, ax = plt.subplots(figsize=(6, 4))
for Lambda, beta, alpha in [(0, 0, 0), (1, 0, 0), (1, 0.1, 0), (1, 1, -0.9)]:
    (line,) = ax.semilogx(
        k, ml.growth_rate(k, 1.0, Lambda, beta, alpha), label=f"Λ={Lambda}, β={beta}, α={alpha}"
    )
    best = ml.LinearStability(ml.Parameters(Lambda, beta, alpha)).most_unstable()
    ax.plot(best.k, best.omega, "o", color=line.get_color())
    print(f"Λ={Lambda}, β={beta}, α={alpha}: k_S,m = {best.k:.4f}, ω_S,m = {best.omega:.4f}")
ax.axhline(0, color="k", lw=0.6)
ax.set(xlabel="$k$", ylabel=r"$\omega(k, L_0 = 1)$", ylim=(-1, 1))
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# The closed form is checked against an independent Chebyshev collocation of the same
# linear problem (`growth_rate_chebyshev`, one wavenumber at a time):

# %%
k_check = k[::30]
w_exact = ml.growth_rate(k_check, 1.0, 1.0, 0.1, 0.0)
w_cheb = np.array([ml.growth_rate_chebyshev(kj, 1.0, 1.0, 0.1, 0.0) for kj in k_check])
print(f"largest difference over {k_check.size} wavenumbers: {np.max(np.abs(w_cheb - w_exact)):.2e}")

# %% [markdown]
# Since $L_0$ grows in time, a mode's amplitude follows $\dot L_1 = \omega(k, L_0(t)) L_1$
# along the base-flow trajectory: `perturbation_amplitude` integrates it.

# %%
t = np.linspace(0, 10, 201)
amp = ml.perturbation_amplitude([0.1, 0.5, 2.0], t, 1.0, 0.1, 0.0)
fig, ax = plt.subplots(figsize=(6, 3.5))
for j, kj in enumerate([0.1, 0.5, 2.0]):
    ax.semilogy(t, amp.amplitude[:, j], label=f"k = {kj}")
ax.set(xlabel="$t$", ylabel="$L_1(t)/L_1(0)$", title="Λ = 1, β = 0.1, α = 0")
ax.legend()
plt.show()

# %% [markdown]
# ## The critical contractility $\alpha_c$
#
# A contractile sheet ($\alpha < 0$) spreads when $\alpha > \alpha_c(\Lambda, \beta)$ and
# retracts below it: `critical_alpha` is the $\alpha$ at which the flat front is at rest
# at $L_0 = 1$, `wetting_state` says which side a point is on, and `front_position`
# integrates $\dot L_0 = u_0(L_0)$.

# %%
alpha_c = float(ml.critical_alpha(1.0, 1.0))
print(f"alpha_c(Lambda=1, beta=1) = {alpha_c:.5f}")
for alpha in (-0.9, -1.0):
    print(alpha, ml.wetting_state(ml.Parameters(1.0, 1.0, alpha)))

t = np.linspace(0, 20, 201)
fig, ax = plt.subplots(figsize=(6, 3.5))
for alpha in (-0.9, alpha_c, -1.0):
    front = ml.front_position(t, 1.0, 1.0, alpha)
    ax.plot(front.t, front.L0, label=f"α = {alpha:.4f} ({front.status})")
ax.set(xlabel="$t$", ylabel="$L_0(t)$", title="Λ = β = 1")
ax.legend()
plt.show()

# %% [markdown]
# ## A wetting map
#
# `critical_alpha` broadcasts: over a $(\Lambda, \beta)$ grid it is the paper's Fig. 6(a).
# A contractility $\alpha$ wets where $\alpha > \alpha_c$; the white line is where
# $\alpha = -1$ is critical.

# %%
Lambda = np.linspace(0.05, 8, 120)
beta = np.linspace(0, 3.2, 100)
AC = ml.critical_alpha(Lambda[:, None], beta[None, :])
fig, ax = plt.subplots(figsize=(6, 4))
mesh = ax.pcolormesh(beta, Lambda, AC, shading="auto", cmap="viridis")
ax.contour(beta, Lambda, AC, levels=[-1.0], colors="w")
fig.colorbar(mesh, label=r"$\alpha_c$")
ax.set(
    xlabel=r"$\beta$",
    ylabel=r"$\Lambda$",
    title=r"$\alpha = -1$ wets to the left of the white line",
)
plt.show()

# %% [markdown]
# The most amplified mode over the same plane (`most_unstable_map`, an `xarray.Dataset`
# with the parameters in its attributes; a coarse grid here):

# %%
kmap = ml.most_unstable_map(np.linspace(0.5, 8, 12), np.linspace(0, 3.2, 12), alpha=-1.0)
print(kmap)
kmap.k_max.plot(x="beta", y="Lambda", figsize=(6, 4))
plt.show()
