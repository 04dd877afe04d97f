"""Adaptive embedded Runge-Kutta pairs: observed orders and step-size control."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.freeboundary.stepping import STEPPERS, get_stepper


def _rhs(y, tau=0.0):
    # y1' = -y2, y2' = y1 (rotation) and y3' = y3^2 (blows up at t = 1/y3(0))
    return np.array([-y[1], y[0], y[2] ** 2])


def _exact(t, y0):
    c, s = np.cos(t), np.sin(t)
    return np.array([c * y0[0] - s * y0[1], s * y0[0] + c * y0[1], y0[2] / (1 - t * y0[2])])


def _fixed_step_error(method, n):
    y0 = np.array([1.0, 0.0, 0.5])
    T = 1.0
    dt = T / n
    y, f = y0.copy(), _rhs(y0)
    for _ in range(n):
        out = method.step(_rhs, y, f, dt, rtol=1e6, atol=1e6, scale=1.0)
        assert out.accepted
        y = out.y
        f = out.f_new if out.f_new is not None else _rhs(y)
    return np.abs(y - _exact(T, y0)).max()


#: Multistep methods: a Runge-Kutta start and larger error constants put the asymptotic
#: range at more steps (abm4: local slopes 2.5, 3.4, 3.7, 3.9, 3.9 from n = 8 to 256).
MULTISTEP = {"abm4", "sbdf2", "sbdf3"}


@pytest.mark.parametrize("name", sorted(STEPPERS))
def test_observed_order(name):
    ns = np.array([8, 16, 32, 64]) * (4 if name in MULTISTEP else 1)
    # a fresh integrator per run: a multistep method keeps its history
    errs = np.array([_fixed_step_error(get_stepper(name), n) for n in ns])
    method = get_stepper(name)
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert abs(slope - method.order) < 0.25, (name, slope, errs)


@pytest.mark.parametrize("name", sorted(STEPPERS))
def test_error_estimate_has_embedded_order(name):
    # the local error estimate of one step scales like dt^(error_order + 1)
    method = get_stepper(name)
    y0 = np.array([1.0, 0.0, 0.5])
    dts = np.array([0.1, 0.05, 0.025])
    est = [method.step(_rhs, y0, _rhs(y0), dt, 1.0, 1.0, 0.0).error for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(est), 1)[0]
    assert abs(slope - (method.error_order + 1)) < 0.3, (name, slope)


def _adaptive(name, rtol):
    """Global error at t = 1 and accepted steps of an adaptive integration."""
    method = get_stepper(name)
    y0 = np.array([1.0, 0.0, 0.5])
    t, y, f, dt, n = 0.0, y0.copy(), _rhs(y0), 1e-3, 0
    while t < 1.0 - 1e-14:
        dt = min(dt, 1.0 - t)
        out = method.step(_rhs, y, f, dt, rtol, rtol, 1.0)
        if out.accepted:
            t, y, n = t + dt, out.y, n + 1
            f = out.f_new if out.f_new is not None else _rhs(y)
        dt = out.dt_next
    return np.abs(y - _exact(1.0, y0)).max(), n


def test_multistep_global_error_follows_its_per_step_control():
    """abm4 controls the error of the propagated solution itself (no local extrapolation):
    the global error decreases with the tolerance and stays below (steps x tol) times the
    growth of perturbations of this problem (y3' = y3^2 amplifies them 4-fold by t = 1)."""
    errors = []
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        err, n = _adaptive("abm4", rtol)
        assert err < 4.0 * n * rtol, (rtol, err, n)
        errors.append(err)
    assert all(a > b for a, b in zip(errors, errors[1:], strict=False)), errors


@pytest.mark.parametrize("name", sorted(set(STEPPERS) - MULTISTEP))
def test_adaptive_global_error_follows_tolerance(name):
    """Per-step error control: global error ~ tol^(p/(q+1)) (p propagated, q embedded order)."""
    method = get_stepper(name)
    y0 = np.array([1.0, 0.0, 0.5])
    tols = np.array([1e-4, 1e-5, 1e-6, 1e-7])
    errors = []
    for rtol in tols:
        t, y, f, dt = 0.0, y0.copy(), _rhs(y0), 1e-3
        while t < 1.0 - 1e-14:
            dt = min(dt, 1.0 - t)
            out = method.step(_rhs, y, f, dt, rtol, rtol, 1.0)
            if out.accepted:
                t += dt
                y = out.y
                f = out.f_new if out.f_new is not None else _rhs(y)
            dt = out.dt_next
        errors.append(np.abs(y - _exact(1.0, y0)).max())
    exponent = np.polyfit(np.log(tols), np.log(errors), 1)[0]
    expected = method.order / (method.error_order + 1)
    assert abs(exponent - expected) < 0.25, (name, exponent, errors)


def test_failed_stage_is_rejected_with_smaller_step():
    method = get_stepper("rk45")

    def bad(y, *args):
        raise FloatingPointError("tangled")

    y0 = np.zeros(2)
    out = method.step(bad, y0, np.ones(2), 0.4, 1e-6, 1e-6, 1.0)
    assert not out.accepted and out.dt_next == pytest.approx(0.2)
    np.testing.assert_array_equal(out.y, y0)


def test_unknown_stepper():
    with pytest.raises(ValueError, match="rk45"):
        get_stepper("bdf9")


def test_max_error_norm_is_not_diluted_by_the_edge_length():
    """One defective coefficient among N: the max norm sees it whole, the RMS norm divides
    it by sqrt(N) (the reason the solver uses the max norm on edge positions)."""
    from monolayer.freeboundary.stepping import scaled_error

    err = np.zeros(400)
    err[123] = 3e-3
    assert scaled_error(err, 1e-3, "max") == pytest.approx(3.0)
    assert scaled_error(err, 1e-3, "rms") == pytest.approx(3.0 / 20.0)
    assert scaled_error(np.zeros(0), 1e-3) == 0.0
    with pytest.raises(ValueError, match="unknown error norm"):
        scaled_error(err, 1e-3, "l1")
