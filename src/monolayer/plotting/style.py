"""One plotting style for the package: Agg backend, perceptually uniform colour maps."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

#: Colour map for speeds |u| and for |p| (perceptually uniform, print friendly).
CMAP_SPEED = "viridis"
CMAP_POLARITY = "magma"
CMAP_DIVERGING = "RdBu_r"

RC = {
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
}


def figure(nrows: int = 1, ncols: int = 1, **kwargs):
    """``plt.subplots`` under the package style."""
    with plt.rc_context(RC):
        return plt.subplots(nrows, ncols, constrained_layout=True, **kwargs)


def save(fig, path) -> None:
    """Save and close (PNG/PDF by extension)."""
    with plt.rc_context(RC):
        fig.savefig(path)
    plt.close(fig)
