"""Fig. 7: snapshots in the :math:`(\\Lambda, \\beta)` plane at :math:`k = 0.1`.

Top row :math:`\\Lambda = 8`, :math:`\\alpha = -1`; bottom row :math:`\\Lambda = 1`,
:math:`\\alpha = -0.9` (both above :math:`\\alpha_c`, so the tissue spreads); columns
:math:`\\beta = 0, 0.1, 1`. Colour: :math:`|u|`. The paper's times are printed in its
panel labels, which the text does not give; ours are stated in each title.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import draw_snapshot, panel_label

TITLE = "Snapshots in the (Lambda, beta) plane, k = 0.1"
K = 0.1
ROWS = ((8.0, -1.0, 40.0), (1.0, -0.9, 20.0))  # Lambda, alpha, t_end (full mode)
BETAS = (0.0, 0.1, 1.0)


def compute(ctx: Context) -> dict:
    runs = {}
    for lam, alpha, t_end in ROWS:
        for b in BETAS:
            runs[(lam, b)] = {
                "alpha": alpha,
                "alpha_c": float(ml.critical_alpha(lam, b)),
                "run": ctx.run(
                    ctx.spec(lam, b, alpha, K, t_end=t_end, t_end_quick=4.0, snapshots=True)
                ),
            }
    return {"runs": runs}


def plot(d: dict) -> Figure:
    # one panel a row: a wavelength (63 wide) at true aspect is a strip
    n = len(ROWS) * len(BETAS)
    fig, axes = plt.subplots(n, 1, figsize=(13, 10.5), layout="constrained")
    letters = iter("abcdef")
    for r, (lam, _alpha, _t) in enumerate(ROWS):
        for c, b in enumerate(BETAS):
            ax = axes[r * len(BETAS) + c]
            item = d["runs"][(lam, b)]
            rec = item["run"]
            draw_snapshot(ax, rec, fields=("u",), n_wavelengths=1, fig=fig)
            shown = f"{rec.t_last:.4g}" if rec.usable else "-"
            ax.set_title(
                rf"$\Lambda = {lam:g}$, $\beta = {b:g}$, $\alpha = {item['alpha']:g}$"
                rf" ($\alpha_c = {item['alpha_c']:.3f}$), $t = {shown}$",
                fontsize=8,
            )
            ax.set_xlabel("$x$")
            ax.set_ylabel("$y$")
            panel_label(ax, next(letters))
    return fig
