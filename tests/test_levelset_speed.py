"""The level-set engine's savings change nothing: the band about the edge (velocity
extension, transport, redistancing) and the systems kept between field solves
(``FieldReuse``) give the results of the whole-mesh, build-everything computation."""

from __future__ import annotations

import numpy as np
import pytest

ngs = pytest.importorskip("ngsolve")
from monolayer import Parameters  # noqa: E402
from monolayer.levelset import CutGeometry, cosine_front, flat_front, strip  # noqa: E402
from monolayer.levelset.evolution import BAND_MARGIN, LevelSetEvolution  # noqa: E402
from monolayer.levelset.fields import CutFieldSolver, FieldReuse  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def _one_thread() -> None:
    ngs.SetNumThreads(1)


def coefficients(gf) -> np.ndarray:
    return gf.vec.FV().NumPy().copy()


def test_kept_systems_are_refactorised_on_the_new_geometry() -> None:
    """Two edges a hair apart (the same active, cut and ghost-penalty sets): the second
    solve reuses the first's systems and matches a fresh solve to rounding, although its
    fields differ from the first geometry's by far more than that."""
    P = Parameters(8.0, 1.5, -1.4, Ca=0.05)
    bg = strip(3.2, 1.6, 0.1)
    reuse = FieldReuse()
    g1 = CutGeometry(bg, cosine_front(1.0, 0.05, 3.2))
    g2 = CutGeometry(bg, cosine_front(1.0, 0.0501, 3.2))
    first = CutFieldSolver(g1, P, reuse=reuse).solve()
    u1 = coefficients(first.u)
    second = CutFieldSolver(g2, P, reuse=reuse).solve()
    assert (reuse.built, reuse.reused) == (1, 1)
    fresh = CutFieldSolver(g2, P).solve()
    for a, b in ((second.u, fresh.u), (second.px, fresh.px), (second.py, fresh.py)):
        scale = np.abs(coefficients(b)).max()
        assert np.abs(coefficients(a) - coefficients(b)).max() <= 1e-12 * scale
    change = np.abs(coefficients(second.u) - u1).max()
    assert change > 1e-6 * np.abs(u1).max()  # (a stale factorisation would be seen)
    assert np.array_equal(coefficients(first.u), u1)  # results given out stay as they were
    # a different active set builds anew
    CutFieldSolver(CutGeometry(bg, cosine_front(1.2, 0.05, 3.2)), P, reuse=reuse).solve()
    assert (reuse.built, reuse.reused) == (2, 1)


@pytest.mark.parametrize("dt", [0.3, 1.5])
def test_the_band_changes_nothing_but_rounding(dt: float) -> None:
    """A flat front to t = 1.5 with a band of 4.5 mesh sizes and on the whole mesh: the
    same edge to rounding. With dt = 1.5 the edge could travel farther than the band
    allows (dt u0 > (4.5 - BAND_MARGIN) h), and those steps are taken on the whole mesh."""
    bg = strip(10.0, 1.5, 0.1)
    P = Parameters(0.0, 0.0, 0.0)  # u0 = L0^2/6, L0 = 1/(1 - t/6)
    runs = [LevelSetEvolution(P, bg, flat_front(1.0), band=b) for b in (4.5, None)]
    assert runs[0].reach == 4.5 * bg.h and runs[1].reach is None
    banded, full = (r.run(t_end=1.5, dt=dt) for r in runs)
    leaves = dt * 1.0**2 / 6 > (4.5 - BAND_MARGIN) * bg.h
    assert (runs[0].unbanded == len(banded.t) - 1) if leaves else (runs[0].unbanded == 0)
    assert banded.status == full.status == 0
    assert np.abs(banded.area - full.area).max() < 1e-12
    assert np.abs(banded.amplitude - full.amplitude).max() < 1e-12
    # inside the band phi is the same; outside it is the band's half-width
    a, b = (r.nodal.nodal_values(r.phi) for r in runs)
    inside = np.abs(b) < 0.5 * runs[0].reach
    assert np.abs(a[inside] - b[inside]).max() < 1e-12
    assert np.allclose(np.abs(a[~(np.abs(a) < runs[0].reach)]), runs[0].reach)
