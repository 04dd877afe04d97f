r"""Fourier--Chebyshev collocation on a boundary-fitted strip :math:`0 < y < h(x)`.

The domain :math:`0 < x < \pi/k`, :math:`0 < y < h(x)` with :math:`h` even and
:math:`2\pi/k`-periodic is mapped to the rectangle :math:`(x, \eta) \in [0, \pi/k] \times
[0, 1]` by :math:`y = \eta\, h(x)`. Fields are mirror-symmetric about :math:`x = 0` and
:math:`x = \pi/k`: an *even* field is a cosine series
:math:`\sum_{j=0}^{N} a_j(\eta) \cos jkx`, an *odd* field a sine series
:math:`\sum_{j=1}^{N-1} b_j(\eta) \sin jkx`. Collocation points are

.. math::

    x_m = \frac{m \pi}{k N}, \quad m = 0, \dots, N, \qquad
    \eta_i = \tfrac12 - \tfrac12 \cos\frac{\pi i}{n}, \quad i = 0, \dots, n,

(odd fields vanish at :math:`m = 0, N`, so their unknowns are the interior :math:`m`).
By the chain rule for :math:`f(x, y) = F(x, \eta = y/h(x))`

.. math::

    \partial_y f = \frac{1}{h} \partial_\eta F, \qquad
    \partial_x f = \partial_x F - \eta \frac{h'}{h} \partial_\eta F,

and second derivatives are products of these first-derivative matrices. A derivative in
:math:`x` flips the parity, one in :math:`y` keeps it. Every operator acts on values on
the full tensor grid, flattened with :math:`x` slow (index ``m * (n + 1) + i``); odd
fields carry zeros at :math:`m = 0, N`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from monolayer.numerics.chebyshev import chebyshev_points, differentiation_matrix

__all__ = ["Parity", "MappedStrip", "cosine_derivative", "sine_derivative"]

FloatArray = NDArray[np.float64]
Parity = Literal["even", "odd"]


def cosine_derivative(N: int, k: float) -> FloatArray:
    r"""``(N+1, N+1)`` matrix: values of an even field at :math:`x_m` to values of
    :math:`\partial_x` of its cosine interpolant (a sine series; zero at the ends).

    The interpolant is :math:`\sum_{j=0}^N a_j \cos jkx` with the DCT-I coefficients
    :math:`a_j = \frac{2}{N} \sum_m{}'' f_m \cos(jm\pi/N)` (halved for :math:`j = 0, N`;
    :math:`''` halves the end terms). The Nyquist term differentiates to
    :math:`\sin(Nkx_m) = 0`.
    """
    m = np.arange(N + 1)
    j = np.arange(N + 1)
    wm = np.ones(N + 1)
    wm[[0, -1]] = 0.5
    C = (2.0 / N) * np.cos(np.outer(j, m) * np.pi / N) * wm[None, :]
    C[[0, -1]] *= 0.5
    S = np.sin(np.outer(m, j) * np.pi / N)
    return S @ ((-(j * k))[:, None] * C)


def sine_derivative(N: int, k: float) -> FloatArray:
    r"""``(N+1, N+1)`` matrix: values of an odd field at :math:`x_m` (zero at
    :math:`m = 0, N`) to values of :math:`\partial_x` of its sine interpolant
    :math:`\sum_{j=1}^{N-1} b_j \sin jkx`, :math:`b_j = \frac2N\sum_{m=1}^{N-1} g_m
    \sin(jm\pi/N)` (a cosine series, evaluated at all :math:`x_m`)."""
    m = np.arange(N + 1)
    j = np.arange(1, N)
    Sfwd = (2.0 / N) * np.sin(np.outer(j, m) * np.pi / N)
    Sfwd[:, [0, -1]] = 0.0
    Cb = np.cos(np.outer(m, j) * np.pi / N)
    return Cb @ ((j * k)[:, None] * Sfwd)


@dataclass(frozen=True)
class MappedStrip:
    r"""Collocation grid and derivative matrices on :math:`0 < y < h(x)`, mirror symmetric.

    Parameters
    ----------
    k : float
        Wavenumber: the strip is :math:`0 \le x \le \pi/k`.
    h : callable
        ``h(x, order)`` returns :math:`h`, :math:`h'` or :math:`h''` (``order`` 0, 1, 2) at
        ``x``; :math:`h` must be even about :math:`x = 0` and :math:`x = \pi/k`.
    nx : int
        Fourier resolution :math:`N` (``N + 1`` points in :math:`x`).
    ny : int
        Chebyshev degree :math:`n` in :math:`\eta`.
    """

    k: float
    h: Callable[[FloatArray, int], FloatArray] = field(repr=False)
    nx: int
    ny: int
    x: FloatArray = field(init=False, repr=False)
    eta: FloatArray = field(init=False, repr=False)
    H: FloatArray = field(init=False, repr=False)
    Hp: FloatArray = field(init=False, repr=False)
    Hpp: FloatArray = field(init=False, repr=False)
    _Deta: FloatArray = field(init=False, repr=False)
    _Dx: dict[str, FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.nx < 2 or self.ny < 2:
            raise ValueError("need nx >= 2 and ny >= 2")
        set_ = object.__setattr__
        x = np.arange(self.nx + 1) * np.pi / (self.k * self.nx)
        eta = chebyshev_points(self.ny, 0.0, 1.0)
        set_(self, "x", x)
        set_(self, "eta", eta)
        set_(self, "H", np.asarray(self.h(x.astype(np.float64), 0), dtype=np.float64))
        set_(self, "Hp", np.asarray(self.h(x.astype(np.float64), 1), dtype=np.float64))
        set_(self, "Hpp", np.asarray(self.h(x.astype(np.float64), 2), dtype=np.float64))
        Ix = np.eye(self.nx + 1)
        Ie = np.eye(self.ny + 1)
        set_(self, "_Deta", np.kron(Ix, differentiation_matrix(self.ny, 0.0, 1.0)))
        set_(
            self,
            "_Dx",
            {
                "even": np.kron(cosine_derivative(self.nx, self.k), Ie),
                "odd": np.kron(sine_derivative(self.nx, self.k), Ie),
            },
        )

    # ---- grid -------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """``(nx + 1, ny + 1)``."""
        return (self.nx + 1, self.ny + 1)

    @property
    def size(self) -> int:
        """Number of grid points."""
        return (self.nx + 1) * (self.ny + 1)

    def grid(self, name: str) -> FloatArray:
        """Flattened grid field: ``"x"``, ``"eta"``, ``"y"``, ``"h"``, ``"hp"``, ``"hpp"``."""
        X, E = np.meshgrid(self.x, self.eta, indexing="ij")
        table = {
            "x": X,
            "eta": E,
            "y": E * self.H[:, None],
            "h": np.broadcast_to(self.H[:, None], self.shape),
            "hp": np.broadcast_to(self.Hp[:, None], self.shape),
            "hpp": np.broadcast_to(self.Hpp[:, None], self.shape),
        }
        return np.ascontiguousarray(table[name]).ravel()

    def index(self, parity: Parity, rows: Literal["all", "interior", "bottom", "top"]) -> NDArray:
        """Flat indices of the points carrying unknowns / equations of a field of ``parity``.

        ``rows`` selects the :math:`\\eta` rows: all, interior (``0 < i < n``), bottom
        (``i = 0``) or top (``i = n``). Odd fields exclude :math:`m = 0, N`.
        """
        m = np.arange(self.nx + 1) if parity == "even" else np.arange(1, self.nx)
        i = {
            "all": np.arange(self.ny + 1),
            "interior": np.arange(1, self.ny),
            "bottom": np.array([0]),
            "top": np.array([self.ny]),
        }[rows]
        return (m[:, None] * (self.ny + 1) + i[None, :]).ravel()

    # ---- operators --------------------------------------------------------------------
    def d_eta(self) -> FloatArray:
        r""":math:`\partial_\eta` at fixed :math:`x` (parity preserving)."""
        return self._Deta

    def d_y(self) -> FloatArray:
        r""":math:`\partial_y = h^{-1} \partial_\eta` (parity preserving)."""
        return self._Deta / self.grid("h")[:, None]

    def d_x(self, parity: Parity) -> FloatArray:
        r""":math:`\partial_x|_y = \partial_x|_\eta - \eta (h'/h) \partial_\eta` acting on a
        field of ``parity`` (the result has the opposite parity)."""
        shift = (self.grid("eta") * self.grid("hp") / self.grid("h"))[:, None]
        return self._Dx[parity] - shift * self._Deta

    def laplacian(self, parity: Parity) -> FloatArray:
        r""":math:`\partial_{xx} + \partial_{yy}` acting on a field of ``parity``."""
        other: Parity = "odd" if parity == "even" else "even"
        Dy = self.d_y()
        return self.d_x(other) @ self.d_x(parity) + Dy @ Dy

    def cosine_coefficients(self, top_values: FloatArray) -> FloatArray:
        r"""DCT-I coefficients :math:`a_j` of an even function given at the :math:`x_m`,
        :math:`f(x) = \sum_j a_j \cos jkx` (exact for trigonometric polynomials of degree
        :math:`< N`)."""
        N = self.nx
        m = np.arange(N + 1)
        wm = np.ones(N + 1)
        wm[[0, -1]] = 0.5
        a = (2.0 / N) * np.cos(np.outer(m, m) * np.pi / N) @ (wm * top_values)
        a[[0, -1]] *= 0.5
        return a
