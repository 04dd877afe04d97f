"""Parameters: validation, conversion of physical units, file round trips."""

import math
import warnings

import pytest

from monolayer import ParameterRangeWarning, Parameters, PhysicalParameters

# The paper's Fig. 0 caption, with T = 0.1 kPa (the caption prints T = 1 kPa, a misprint).
FIG0 = dict(ell=100.0, mu=1e4, h=5.0, T=0.1, Lc=12.5, zeta=-2.8, xi=1.5)


def test_fig0_caption_converts_to_the_papers_groups():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        p = PhysicalParameters(**FIG0).to_dimensionless()
    assert p.Lambda == pytest.approx(8.0, rel=1e-14)
    assert p.beta == pytest.approx(1.5, rel=1e-14)
    assert p.alpha == pytest.approx(-1.4, rel=1e-14)  # as the caption and the text state


def test_misprinted_traction_arithmetic():
    """The caption's T = 1 kPa as printed: alpha = -0.14, time unit 0.5 min (arithmetic)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        q = PhysicalParameters(**{**FIG0, "T": 1.0})
    assert q.to_dimensionless().alpha == pytest.approx(-0.14, rel=1e-14)
    # mu h / (ell T) = 1e4 * 5 / (100 * 1) Pa min / kPa = 500 * 1e-3 min = 0.5 min
    assert q.time_scale == pytest.approx(0.5 / 60.0, rel=1e-14)


def test_scales_are_consistent():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        p = PhysicalParameters(**FIG0)
    # mu h / (ell T) = 1e4 * 5 / (100 * 0.1) Pa min / kPa = 5000 * 1e-3 min = 5 min
    assert p.time_scale == pytest.approx(5.0 / 60.0, rel=1e-14)
    assert 18.0 / p.time_scale == pytest.approx(216.0, rel=1e-14)
    assert p.velocity_scale == pytest.approx(p.length_scale / p.time_scale, rel=1e-14)
    assert p.velocity_scale == pytest.approx(1200.0, rel=1e-14)  # um/h
    assert p.length_scale == 100.0


def test_capillary_number_units_cancel():
    p = PhysicalParameters(ell=200, mu=1e5, h=5, T=0.2, Lc=50, zeta=-10, xi=1, gamma=5)
    assert p.to_dimensionless().Ca == pytest.approx(5 * 5 / (200**2 * 0.2), rel=1e-14)


@pytest.mark.parametrize("field", ["ell", "mu", "h", "T", "Lc"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_physical_values_rejected(field, value):
    kwargs = dict(ell=200, mu=1e5, h=5, T=0.2, Lc=50, zeta=-10, xi=1)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        PhysicalParameters(**kwargs)


@pytest.mark.parametrize("field", ["xi", "gamma"])
def test_negative_friction_or_tension_rejected(field):
    kwargs = dict(ell=200, mu=1e5, h=5, T=0.2, Lc=50, zeta=-10, xi=1, gamma=1)
    kwargs[field] = -0.1
    with pytest.raises(ValueError, match=field):
        PhysicalParameters(**kwargs)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "1.0", None, True, [1.0]])
def test_non_finite_and_wrong_types_rejected(bad):
    with pytest.raises(ValueError, match="Lambda"):
        Parameters(Lambda=bad, beta=0.1, alpha=0.0)
    with pytest.raises(ValueError, match="mu"):
        PhysicalParameters(ell=200, mu=bad, h=5, T=0.2, Lc=50, zeta=-10, xi=1)


@pytest.mark.parametrize("field", ["Lambda", "beta", "Ca"])
def test_negative_dimensionless_rejected(field):
    kwargs = dict(Lambda=1.0, beta=0.1, alpha=-1.0, Ca=0.0)
    kwargs[field] = -1e-3
    with pytest.raises(ValueError, match=field):
        Parameters(**kwargs)


def test_out_of_table1_range_warns_but_works():
    with pytest.warns(ParameterRangeWarning, match="xi"):
        p = PhysicalParameters(ell=200, mu=1e5, h=5, T=0.2, Lc=50, zeta=-10, xi=40.0)
    assert p.to_dimensionless().beta == pytest.approx(40 * 200**2 / 1e5)


def test_extensile_alpha_allowed_with_warning():
    with pytest.warns(ParameterRangeWarning, match="extensile"):
        p = Parameters(1.0, 0.1, 0.5)
    assert p.alpha == 0.5


def test_frozen():
    p = Parameters(1.0, 0.1, -1.0)
    with pytest.raises(AttributeError):
        p.beta = 2.0  # type: ignore[misc]


def test_toml_round_trip(tmp_path):
    p = Parameters(Lambda=8.0, beta=1.5, alpha=-1.4, Ca=1e-3)
    path = tmp_path / "p.toml"
    p.to_toml(path)
    assert Parameters.from_toml(path) == p
    assert Parameters.from_dict(p.to_dict()) == p

    phys = PhysicalParameters(ell=200, mu=1e5, h=5, T=0.2, Lc=50, zeta=-10, xi=1, gamma=2)
    ppath = tmp_path / "phys.toml"
    phys.to_toml(ppath)
    assert PhysicalParameters.from_toml(ppath) == phys
    # A physical file read as dimensionless parameters is converted.
    assert Parameters.from_toml(ppath) == phys.to_dimensionless()


def test_unknown_key_in_toml_is_named(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[parameters]\nLambda = 1.0\nbeta = 0.1\nalpha = 0.0\nlambda = 3\n")
    with pytest.raises(ValueError, match="'lambda'"):
        Parameters.from_toml(path)
