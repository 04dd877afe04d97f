r"""Axisymmetric discs and rings: closed-form polarity and edge speeds.

A disc :math:`0 \le r \le R` or a ring :math:`R_{in} \le r \le R_{out}` with
:math:`\mathbf p = p(r)\,\mathbf e_r`, :math:`\mathbf u = u(r)\,\mathbf e_r` (derivation in
``docs/radial.md``). The polarity solves the order-one modified Bessel equation

.. math::

    p'' + \frac{p'}{r} - \frac{p}{r^2} = \Lambda^2 p, \qquad
    p(R) = 1 \ \text{(outer edge)}, \quad p(R_{in}) = -1 \ \text{(a hole's edge)},

so :math:`p = I_1(\Lambda r)/I_1(\Lambda R)` for a disc and
:math:`p = a I_1(\Lambda r) + b K_1(\Lambda r)` for a ring. With
:math:`\sigma_{rr} = 2u' - \alpha p^2`, :math:`\sigma_{\theta\theta} = 2u/r` the radial force
balance :math:`\sigma_{rr}' + (\sigma_{rr} - \sigma_{\theta\theta})/r - \beta u + p = 0` is

.. math::

    u'' + \frac{u'}{r} - \frac{u}{r^2} - q^2 u
      = \frac{\alpha}{2}\Big[(p^2)' + \frac{p^2}{r}\Big] - \frac{p}{2},
    \qquad q^2 = \beta/2,

with :math:`u(0) = 0` (disc), :math:`2u'(R_{out}) = \alpha - \mathrm{Ca}/R_{out}` and
:math:`2u'(R_{in}) = \alpha + \mathrm{Ca}/R_{in}` (edge stress
:math:`\boldsymbol\sigma\cdot\mathbf n = -\mathrm{Ca}\,\kappa\,\mathbf n` with
:math:`\kappa = \nabla_s\cdot\mathbf n = 1/R_{out}` and :math:`-1/R_{in}`).

Edge speeds without solving for :math:`u(r)`: for any solution :math:`w` of the homogeneous
equation (:math:`I_1(qr)`, :math:`K_1(qr)`; :math:`r`, :math:`1/r` at :math:`\beta = 0`)
Green's identity :math:`\int r\,w\,(\mathcal L - q^2) u\,dr = [r (w u' - u w')]` gives

.. math::

    R_{out} w'(R_{out})\,u(R_{out}) - R_{in} w'(R_{in})\,u(R_{in})
      = \tfrac12 J_1[w] + \tfrac{\alpha}{2} J_2[w]
        - \tfrac{\mathrm{Ca}}{2}\big(w(R_{out}) + w(R_{in})\big),

    J_1[w] = \int r\,w\,p\,dr
      = \frac{[r (w p' - p w')]_{R_{in}}^{R_{out}}}{\Lambda^2 - q^2}, \qquad
    J_2[w] = \int r\,w'\,p^2\,dr,

(:math:`R_{in} = 0` for a disc, where one :math:`w = I_1(qr)` suffices). :math:`J_1` is the
Lommel integral (closed form away from :math:`\Lambda^2 = q^2`, where it is a removable
0/0); :math:`J_2`, the active-stress term, is a triple product of Bessel functions without
an elementary antiderivative for :math:`\beta > 0` and is integrated by composite
Gauss-Legendre quadrature on panels graded geometrically into the polarity boundary layers.
All Bessel functions are exponentially scaled (``ive``, ``kve``) and normalised by their
edge values, so nothing overflows for large :math:`\Lambda R`, :math:`qR`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ive, kve

__all__ = [
    "disc_polarity",
    "ring_polarity",
    "edge_speed",
    "edge_speed_parts",
    "ring_speeds",
    "ring_speed_parts",
    "R_MIN",
    "R_MAX",
]

#: Smallest and largest radii accepted (relative scales below/above are not meaningful).
R_MIN = 1e-8
R_MAX = 1e8
# Below this value of k * (outer radius) the Bessel bases are replaced by their k = 0
# limits r and 1/r (relative corrections O((kR)^2 log kR) < 1e-15).
_SMALL_ARG = 1e-8
# Composite Gauss-Legendre rule: nodes per panel and geometric growth of the panels.
_GL_NODES = 20
_GL_RATIO = 1.6
_GL_T, _GL_W = np.polynomial.legendre.leggauss(_GL_NODES)
# Lommel's closed form is used where |Lambda^2 - q^2| exceeds this fraction of its scale.
_RESONANCE = 0.25


# --- Bessel bases normalised at a reference radius -------------------------------------
def _i_basis(k: float, r: NDArray, ref: float, outer: float) -> tuple[NDArray, NDArray]:
    """:math:`I_1(kr)/I_1(k\\,\\mathrm{ref})` and its r-derivative (``r > 0``)."""
    r = np.asarray(r, dtype=float)
    if k * outer < _SMALL_ARG:
        return r / ref, np.full_like(r, 1.0 / ref)
    x = k * r
    X = k * ref
    scale = np.exp(x - X) / ive(1, X)
    i1 = ive(1, x)
    return i1 * scale, k * (ive(0, x) - i1 / x) * scale


def _k_basis(k: float, r: NDArray, ref: float, outer: float) -> tuple[NDArray, NDArray]:
    """:math:`K_1(kr)/K_1(k\\,\\mathrm{ref})` and its r-derivative (``r > 0``)."""
    r = np.asarray(r, dtype=float)
    if k * outer < _SMALL_ARG:
        return ref / r, -ref / r**2
    x = k * r
    X = k * ref
    scale = np.exp(X - x) / kve(1, X)
    k1 = kve(1, x)
    return k1 * scale, -k * (kve(0, x) + k1 / x) * scale


class _Ring:
    """Polarity :math:`p = a\\varphi_1 + b\\varphi_2` of a ring (or a disc, ``R_in = 0``)."""

    def __init__(self, R_in: float, R_out: float, Lambda: float) -> None:
        self.R_in, self.R_out, self.Lambda = R_in, R_out, Lambda
        if R_in == 0.0:
            self.a, self.b = 1.0, 0.0
        else:
            phi1_in = _i_basis(Lambda, np.array(R_in), R_out, R_out)[0]
            phi2_out = _k_basis(Lambda, np.array(R_out), R_in, R_out)[0]
            det = 1.0 - phi1_in * phi2_out
            self.a = float((1.0 + phi2_out) / det)
            self.b = float(-(1.0 + phi1_in) / det)

    def __call__(self, r: ArrayLike) -> tuple[NDArray, NDArray]:
        """:math:`(p, p')` at ``r``."""
        r = np.asarray(r, dtype=float)
        f1, d1 = _i_basis(self.Lambda, r, self.R_out, self.R_out)
        if self.b == 0.0:
            return self.a * f1, self.a * d1
        f2, d2 = _k_basis(self.Lambda, r, self.R_in, self.R_out)
        return self.a * f1 + self.b * f2, self.a * d1 + self.b * d2


# --- quadrature ----------------------------------------------------------------------------
def _graded_panels(length: float, width: float) -> NDArray:
    """Panel ends on ``[0, length]`` from 0: first ``width``, then growing by ``_GL_RATIO``."""
    if width >= length:
        return np.array([0.0, length])
    n = int(np.ceil(np.log1p(length * (_GL_RATIO - 1.0) / width) / np.log(_GL_RATIO)))
    ends = width * np.expm1(np.arange(n + 1) * np.log(_GL_RATIO)) / (_GL_RATIO - 1.0)
    ends = ends[ends < length]
    return np.append(ends, length)


def _nodes(R_in: float, R_out: float, rate: float) -> tuple[NDArray, NDArray]:
    """Composite Gauss-Legendre nodes and weights on ``[R_in, R_out]``.

    Panels start at ``0.5 / rate`` next to the outer edge and next to the inner edge (there
    also at most ``R_in / 2``, the scale of :math:`K_1`), growing geometrically inwards.
    """
    width = R_out - R_in
    layer = 0.5 / rate if rate > 0 else np.inf
    if R_in == 0.0:
        s = _graded_panels(width, min(layer, width))
        breaks = R_out - s[::-1]
    else:
        half = 0.5 * width
        s_out = _graded_panels(half, min(layer, half))
        s_in = _graded_panels(half, min(layer, 0.5 * R_in, half))
        breaks = np.concatenate([R_in + s_in[:-1], R_out - s_out[::-1]])
    lo, hi = breaks[:-1, None], breaks[1:, None]
    r = 0.5 * (lo + hi) + 0.5 * (hi - lo) * _GL_T[None, :]
    w = 0.5 * (hi - lo) * _GL_W[None, :]
    return r.ravel(), w.ravel()


# --- single configurations ---------------------------------------------------------------------
def _parts(R_in: float, R_out: float, Lambda: float, beta: float) -> NDArray:
    """Edge-speed parts ``[[E0, E1, EC] inner, [E0, E1, EC] outer]`` of one configuration.

    :math:`\\dot R = E_0 + \\alpha E_1 + \\mathrm{Ca}\\,E_C` at each edge (the inner row is
    zero for a disc).
    """
    q = np.sqrt(0.5 * beta)
    pol = _Ring(R_in, R_out, Lambda)
    r, wq = _nodes(R_in, R_out, 2.0 * Lambda + q)
    p, dp = pol(r)
    p_in, dp_in = pol(np.array(R_in)) if R_in > 0 else (np.array(-1.0), np.array(0.0))
    _, dp_out = pol(np.array(R_out))
    scale = Lambda**2 + q**2 + 1.0 / (R_out - R_in) ** 2
    lommel = abs(Lambda**2 - q**2) > _RESONANCE * scale
    bases = [_i_basis] if R_in == 0.0 else [_i_basis, _k_basis]
    refs = [R_out, R_in]
    rows, rhs = [], []
    for basis, ref in zip(bases, refs, strict=False):
        w, dw = basis(q, r, ref, R_out)
        w_out, dw_out = (float(v) for v in basis(q, np.array(R_out), ref, R_out))
        if R_in > 0:
            w_in, dw_in = (float(v) for v in basis(q, np.array(R_in), ref, R_out))
        else:
            w_in, dw_in = 0.0, 0.0
        if lommel:
            bracket_out = R_out * (w_out * float(dp_out) - dw_out)
            bracket_in = R_in * (w_in * float(dp_in) + dw_in) if R_in > 0 else 0.0
            J1 = (bracket_out - bracket_in) / (Lambda**2 - q**2)
        else:
            J1 = float(np.sum(wq * r * w * p))
        J2 = float(np.sum(wq * r * dw * p * p))
        rows.append([-R_in * dw_in, R_out * dw_out])
        rhs.append([0.5 * J1, 0.5 * J2, -0.5 * (w_out + w_in)])
    if R_in == 0.0:
        outer = np.array(rhs[0]) / rows[0][1]
        return np.vstack([np.zeros(3), outer])
    return np.linalg.solve(np.array(rows), np.array(rhs))


# --- validation ------------------------------------------------------------------------------
def _check_parameters(Lambda: float, beta: float, alpha: float, Ca: float) -> None:
    for name, v in (("Lambda", Lambda), ("beta", beta), ("alpha", alpha), ("Ca", Ca)):
        if not np.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    for name, v in (("Lambda", Lambda), ("beta", beta), ("Ca", Ca)):
        if v < 0:
            raise ValueError(f"{name} must be >= 0, got {v!r}")


def _scalar(name: str, value: ArrayLike) -> float:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got an array of shape {arr.shape}")
    return float(arr)


def _check_radii(name: str, R: NDArray) -> None:
    if not np.all(np.isfinite(R)):
        raise ValueError(f"{name} must be finite")
    if np.any(R <= 0):
        raise ValueError(f"{name} must be > 0, got {R.ravel()[np.argmax(R.ravel() <= 0)]!r}")
    if np.any(R < R_MIN) or np.any(R > R_MAX):
        raise ValueError(f"{name} must lie in [{R_MIN:g}, {R_MAX:g}]")


def _check_ring(R_in: NDArray, R_out: NDArray) -> None:
    _check_radii("R_in", R_in)
    _check_radii("R_out", R_out)
    if np.any(R_in >= R_out):
        raise ValueError("need R_in < R_out (a ring of positive width)")
    if np.any((R_out - R_in) < 1e-10 * R_out):
        raise ValueError("the ring is too thin: need R_out - R_in >= 1e-10 R_out")


def _parameters(Lambda, beta, alpha, Ca) -> tuple[float, float, float, float]:  # noqa: ANN001
    vals = tuple(
        _scalar(n, v)
        for n, v in zip(("Lambda", "beta", "alpha", "Ca"), (Lambda, beta, alpha, Ca), strict=True)
    )
    _check_parameters(*vals)
    return vals  # type: ignore[return-value]


# --- public API ------------------------------------------------------------------------------
def disc_polarity(r: ArrayLike, R: float, Lambda: float) -> NDArray:
    """Disc polarity :math:`p(r) = I_1(\\Lambda r)/I_1(\\Lambda R)` (:math:`r/R` at
    :math:`\\Lambda = 0`), for :math:`0 \\le r \\le R`."""
    r = np.asarray(r, dtype=float)
    R = _scalar("R", R)
    _check_radii("R", np.asarray(R))
    _check_parameters(_scalar("Lambda", Lambda), 0.0, 0.0, 0.0)
    if np.any((r < 0) | (r > R * (1 + 1e-12))):
        raise ValueError("disc_polarity: r must lie in [0, R]")
    safe = np.where(r > 0, r, R)
    p = _Ring(0.0, R, float(Lambda))(safe)[0]
    return np.where(r > 0, p, 0.0)


def ring_polarity(r: ArrayLike, R_in: float, R_out: float, Lambda: float) -> NDArray:
    """Ring polarity :math:`p = a I_1(\\Lambda r) + b K_1(\\Lambda r)`,
    :math:`p(R_{in}) = -1`, :math:`p(R_{out}) = 1` (:math:`a r + b/r` at :math:`\\Lambda = 0`)."""
    r = np.asarray(r, dtype=float)
    R_in, R_out = _scalar("R_in", R_in), _scalar("R_out", R_out)
    _check_ring(np.asarray(R_in), np.asarray(R_out))
    _check_parameters(_scalar("Lambda", Lambda), 0.0, 0.0, 0.0)
    if np.any((r < R_in * (1 - 1e-12)) | (r > R_out * (1 + 1e-12))):
        raise ValueError("ring_polarity: r must lie in [R_in, R_out]")
    return _Ring(R_in, R_out, float(Lambda))(r)[0]


def edge_speed_parts(R: ArrayLike, Lambda: float, beta: float) -> tuple[NDArray, ...]:
    """Parts of the disc's edge speed, :math:`\\dot R = E_0 + \\alpha E_1 + \\mathrm{Ca}\\,E_C`.

    .. math::

        E_0 = \\frac{J_1}{2R\\,w'(R)} = \\frac{p'(R)/w'(R) - 1}{2(\\Lambda^2 - q^2)},\\quad
        E_1 = \\frac{J_2}{2R\\,w'(R)}, \\quad E_C = -\\frac{1}{2R\\,w'(R)},

    with :math:`w = I_1(qr)/I_1(qR)`, :math:`p = I_1(\\Lambda r)/I_1(\\Lambda R)`
    (see the module docstring). Returns ``(E0, E1, EC)`` shaped like ``R``.
    """
    R = np.asarray(R, dtype=float)
    _check_radii("R", R)
    Lambda, beta, _, _ = _parameters(Lambda, beta, 0.0, 0.0)
    flat = R.ravel()
    out = np.empty((3, flat.size))
    for i, Ri in enumerate(flat):
        out[:, i] = _parts(0.0, float(Ri), Lambda, beta)[1]
    return tuple(o.reshape(R.shape) for o in out)


def edge_speed(R: ArrayLike, Lambda: float, beta: float, alpha: float, Ca: float = 0.0) -> NDArray:
    """Edge speed :math:`dR/dt = u(R)` of a disc of radius ``R`` (vectorised over ``R``).

    .. math::

        \\dot R = \\frac{J_1 + \\alpha J_2 - \\mathrm{Ca}\\,w(R)}{2 R\\, w'(R)}, \\qquad
        J_1 = \\int_0^R r w p\\,dr,\\quad J_2 = \\int_0^R r w' p^2\\,dr,

    :math:`w = I_1(qr)` (:math:`r` at :math:`\\beta = 0`), :math:`q = \\sqrt{\\beta/2}`,
    :math:`p = I_1(\\Lambda r)/I_1(\\Lambda R)`. At :math:`\\Lambda = \\beta = 0` this is
    exactly :math:`(R^2 + \\alpha R)/8 - \\mathrm{Ca}/2`; for :math:`R \\to \\infty` it tends
    to the flat front's :func:`monolayer.edge_speed` at :math:`L_0 = R` with an
    :math:`O(1/R)` correction.

    Parameters
    ----------
    R : array_like
        Disc radii, in ``[R_MIN, R_MAX]``.
    Lambda, beta, alpha, Ca : float
        Dimensionless parameters (:math:`\\Lambda, \\beta, \\mathrm{Ca} \\ge 0`).
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    E0, E1, EC = edge_speed_parts(R, Lambda, beta)
    return E0 + alpha * E1 + Ca * EC


def ring_speed_parts(
    R_in: ArrayLike, R_out: ArrayLike, Lambda: float, beta: float
) -> tuple[NDArray, NDArray]:
    """Parts ``(E0, E1, EC)`` of the inner and outer edge speeds of rings.

    Returns two arrays of shape ``(3,) + shape``: ``inner`` and ``outer``, with
    :math:`\\dot R = E_0 + \\alpha E_1 + \\mathrm{Ca}\\,E_C` at each edge.
    """
    R_in, R_out = np.broadcast_arrays(np.asarray(R_in, dtype=float), np.asarray(R_out, float))
    _check_ring(R_in, R_out)
    Lambda, beta, _, _ = _parameters(Lambda, beta, 0.0, 0.0)
    a, b = R_in.ravel(), R_out.ravel()
    out = np.empty((2, 3, a.size))
    for i in range(a.size):
        out[:, :, i] = _parts(float(a[i]), float(b[i]), Lambda, beta)
    shape = (3,) + R_in.shape
    return out[0].reshape(shape), out[1].reshape(shape)


def ring_speeds(
    R_in: ArrayLike,
    R_out: ArrayLike,
    Lambda: float,
    beta: float,
    alpha: float,
    Ca: float = 0.0,
) -> tuple[NDArray, NDArray]:
    """Edge speeds :math:`(dR_{in}/dt, dR_{out}/dt) = (u(R_{in}), u(R_{out}))` of a ring.

    The two edge values solve the :math:`2\\times2` system of Green's identities with
    :math:`w = I_1(qr), K_1(qr)` (module docstring); the hole's edge has
    :math:`p = -1` and :math:`2u' = \\alpha + \\mathrm{Ca}/R_{in}`. Broadcasts over
    ``R_in`` and ``R_out`` (``0 < R_in < R_out``). For :math:`R_{in} \\to 0` the outer speed
    tends to the disc's :func:`edge_speed`; for a thin ring far from the centre the edges move
    apart symmetrically like a strip of half-width :math:`(R_{out} - R_{in})/2`.
    """
    Lambda, beta, alpha, Ca = _parameters(Lambda, beta, alpha, Ca)
    inner, outer = ring_speed_parts(R_in, R_out, Lambda, beta)
    return (
        inner[0] + alpha * inner[1] + Ca * inner[2],
        outer[0] + alpha * outer[1] + Ca * outer[2],
    )
