"""The paper-run configurations ``examples/fig*.toml`` load and carry the paper's values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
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
        for b in ("0", "0.1", "1")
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


#: Every configuration of a paper run (``examples/fig*.toml``; ``fig0_physical.toml`` is a
#: parameter file for ``monolayer base-flow --physical``, not a run).
PAPER_RUNS = sorted(p.stem for p in EX.glob("fig*.toml") if p.stem != "fig0_physical")


@pytest.mark.parametrize("name", PAPER_RUNS)
def test_paper_config_writes_paraview_fields(name):
    """``monolayer simulate examples/NAME.toml --out DIR`` writes DIR/<vtk>.pvd."""
    assert {*PAPER, "fig0"} <= set(PAPER_RUNS)
    out = load_config(EX / f"{name}.toml").output
    assert out.vtk, f"{name}.toml: [output] vtk is empty, no ParaView fields"


@pytest.mark.parametrize("name", ["fig0", "fig0_physical"])
def test_fig0_physical_parameters(name):
    """The caption's values with T = 0.1 kPa: the paper's Lambda = 8, beta = 1.5, alpha = -1.4."""
    if name == "fig0":
        cfg = load_config(EX / "fig0.toml")
        phys, p = cfg.physical, cfg.params
        assert cfg.t_end == pytest.approx(216.0, rel=1e-12)  # 18 h / (mu h/(ell T) = 5 min)
    else:
        phys = monolayer.PhysicalParameters.from_toml(EX / "fig0_physical.toml")
        p = phys.to_dimensionless()
    assert phys.T == 0.1
    assert p.Lambda == pytest.approx(8.0, rel=1e-12)
    assert p.beta == pytest.approx(1.5, rel=1e-12)
    assert p.alpha == pytest.approx(-1.4, rel=1e-12)
    assert phys.time_scale * 60 == pytest.approx(5.0, rel=1e-12)  # minutes


def test_fig0_spreads_at_the_papers_edge_speed():
    """alpha = -1.4 is above alpha_c(8, 1.5), and the flat front's edge runs at the paper's
    25 +- 5 um/h at L0 = 2..4 (computed from the package, in physical units)."""
    cfg = load_config(EX / "fig0.toml")
    p, phys = cfg.params, cfg.physical
    a_c = float(monolayer.critical_alpha(p.Lambda, p.beta))
    assert a_c == pytest.approx(-1.4314, abs=1e-4)
    assert p.alpha > a_c
    assert monolayer.wetting_state(p) == "spreading"
    for L0 in np.linspace(2.0, 4.0, 9):
        speed = float(monolayer.edge_speed(L0, p.Lambda, p.beta, p.alpha)) * phys.velocity_scale
        assert 20.0 < speed < 30.0, (L0, speed)


def test_fig0_domain_spans_several_fastest_wavelengths():
    """The half-cell pi/k holds several wavelengths of k_S,m, seeded by random modes that
    cover the unstable band."""
    cfg = load_config(EX / "fig0.toml")
    ini = cfg.initial
    k_max = monolayer.LinearStability(cfg.params).most_unstable().k
    assert k_max == pytest.approx(3.25, abs=0.01)
    assert (np.pi / ini.k) / (2 * np.pi / k_max) > 3
    assert ini.random_modes * ini.k > k_max and ini.random_amplitude == pytest.approx(1e-3)
    assert ini.amplitude == 0.0 and ini.seed == 1
