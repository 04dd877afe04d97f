"""The paper-run configurations ``examples/fig*.toml`` load and carry the paper's values."""

from __future__ import annotations

from pathlib import Path

import pytest

import monolayer
from monolayer.freeboundary.config import load_config

pytestmark = pytest.mark.filterwarnings("ignore::monolayer.ParameterRangeWarning")

EX = Path(__file__).parents[1] / "examples"

# name: (Lambda, beta, alpha, k, t_end or None when our choice)
PAPER = {
    "fig4e": (1.0, 0.1, 0.0, 0.25, 31.613),
    "fig4f": (8.0, 0.1, 0.0, 0.5, 116.960),
    "fig5e": (1.0, 1.0, -0.9, 0.1, None),
    "fig5f": (1.0, 1.0, float(monolayer.critical_alpha(1.0, 1.0)), 0.1, None),
    "fig5g": (1.0, 1.0, -1.0, 0.1, None),
    **{
        f"fig7_L{lam}_b{b.replace('.', 'p')}": (float(lam), float(b), alpha, 0.1, None)
        for lam, alpha in ((8, -1.0), (1, -0.9))
        for b in ("0", "0.5", "1.5")
    },
}


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_config_values(name):
    cfg = load_config(EX / f"{name}.toml")
    lam, beta, alpha, k, t_end = PAPER[name]
    p = cfg.params
    assert (p.Lambda, p.beta, p.Ca) == (lam, beta, 0.0)
    assert p.alpha == pytest.approx(alpha, rel=1e-12, abs=0)
    assert cfg.initial["k"] == k
    if t_end is not None:
        assert cfg.t_end == t_end


def test_fig0_physical_parameters():
    cfg = load_config(EX / "fig0.toml")
    p = cfg.params
    assert p.Lambda == pytest.approx(8.0)
    assert p.beta == pytest.approx(1.5)
    assert p.alpha == pytest.approx(-0.14)  # the caption's -1.4 is an erratum
    assert cfg.t_end == pytest.approx(2160.0)  # 18 h / (mu h / (ell T) = 0.5 min)
    assert cfg.initial["k"] == 0.1
