"""Plots of linear-theory results (they read datasets; no physics is recomputed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from monolayer.plotting.style import CMAP_SPEED, figure, save


def _title(ds) -> str:
    keys = [k for k in ("Lambda", "beta", "alpha", "Ca") if k in ds.attrs]
    symbols = {"Lambda": "Λ", "beta": "β", "alpha": "α"}
    return ", ".join(f"{symbols.get(k, k)} = {ds.attrs[k]:g}" for k in keys)


def plot_dispersion(ds, path: str | Path, log: bool = True) -> None:
    """omega(k) for each L0 of a ``dispersion`` dataset (paper Fig. 1c inset, Fig. 3a)."""
    fig, ax = figure(figsize=(5, 3.6))
    for j, L0 in enumerate(np.atleast_1d(ds.L0.values)):
        ax.plot(ds.k, ds.omega.isel(L0=j), label=f"$L_0 = {L0:g}$")
    ax.axhline(0, color="k", lw=0.6)
    if log:
        ax.set_xscale("log")
    ax.set_xlabel("$k$")
    ax.set_ylabel(r"$\omega(k, L_0)$")
    ax.set_title(_title(ds))
    ax.legend()
    save(fig, path)


def plot_amplitude(ds, path: str | Path) -> None:
    """L1(t)/L1(0) (log scale) and omega_inst(t) for each k (paper Figs. 1c, 2b-e)."""
    fig, (a1, a2) = figure(1, 2, figsize=(9, 3.6))
    for j, k in enumerate(ds.k.values):
        a1.plot(ds.t, ds.amplitude.isel(k=j), label=f"$k = {k:g}$")
        a2.plot(ds.t, ds.omega_inst.isel(k=j))
    a1.set_yscale("log")
    a1.set_xlabel("$t$")
    a1.set_ylabel(r"$L_1(t)/L_{1,0}$")
    a1.legend(fontsize=8)
    a2.set_xlabel("$t$")
    a2.set_ylabel(r"$\omega_{\rm inst} = d\ln L_1/dt$")
    fig.suptitle(_title(ds))
    save(fig, path)


def plot_map(ds, path: str | Path) -> None:
    """k_S,m and omega_S,m over (Lambda, beta) (paper Fig. 8)."""
    fig, axes = figure(1, 2, figsize=(9, 3.6))
    for ax, name, label in zip(
        axes, ("omega_max", "k_max"), (r"$\omega_{S,m}$", r"$k_{S,m}$"), strict=True
    ):
        mesh = ax.pcolormesh(ds.beta, ds.Lambda, ds[name], shading="auto", cmap=CMAP_SPEED)
        fig.colorbar(mesh, ax=ax, label=label)
        ax.set_xlabel(r"$\beta$")
        ax.set_ylabel(r"$\Lambda$")
    fig.suptitle(_title(ds))
    save(fig, path)


def plot_base_flow(y, profiles: dict, path: str | Path, ylabel: str = "$u_y^0(y)$") -> None:
    """Velocity profiles u0(y) labelled by the dict keys (paper Figs. 1b, 5a,b)."""
    fig, ax = figure(figsize=(5, 3.6))
    for label, (yy, u) in profiles.items():
        ax.plot(yy, u, label=label)
    ax.set_xlabel("$y$")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    save(fig, path)
