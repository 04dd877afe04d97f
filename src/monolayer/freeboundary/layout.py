"""Which boundary of a mesh carries which condition (free edge or mirror line).

Free edges carry :math:`p = n` and the traction condition :math:`\\sigma n = -\\mathrm{Ca}\\,
\\kappa n`; mirror lines carry the symmetry :math:`p\\cdot\\nu = 0`, :math:`u\\cdot\\nu = 0`
(zero normal component, zero shear: natural) with :math:`\\nu` the line's normal. Mirror lines
along the axes fix one Cartesian component exactly (``mirror_x``: :math:`\\nu = e_x`;
``mirror_y``: :math:`\\nu = e_y`); an oblique mirror line (the wedge :math:`\\theta = \\pi/m`,
``m >= 3``) imposes :math:`v\\cdot\\nu = 0` by a penalty
:math:`(\\gamma/h)\\int (a\\cdot\\nu)(b\\cdot\\nu)\\,ds` with :data:`PENALTY` :math:`\\gamma`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BoundaryLayout", "STRIP_LAYOUT", "PENALTY"]

#: Penalty factor of oblique mirror lines. Measured on an axisymmetric disc (R = 3, P2,
#: h_edge = 0.05): the edge speed on the wedge pi/3 and pi/5 agrees with the quarter disc
#: (exact component constraints) and with monolayer.radial.edge_speed to 1.5e-6, the
#: discretisation error; the penalty error is ~1/PENALTY.
PENALTY = 1e8


@dataclass(frozen=True)
class BoundaryLayout:
    """Boundary names of a mesh by condition."""

    free: tuple[str, ...] = ("edge",)
    mirror_x: tuple[str, ...] = ("left", "right")
    mirror_y: tuple[str, ...] = ("bottom",)
    oblique: tuple[tuple[str, tuple[float, float]], ...] = ()
    #: Edges are ordered by polar angle (discs, rings) rather than from x = 0 (the strip).
    polar: bool = False

    @staticmethod
    def join(*names: str) -> str:
        return "|".join(n for n in names if n)

    @property
    def free_names(self) -> str:
        return self.join(*self.free)

    def dirichlet_x(self, *extra: str) -> str:
        return self.join(*self.mirror_x, *extra)

    def dirichlet_y(self, *extra: str) -> str:
        return self.join(*self.mirror_y, *extra)

    def penalty_form(self, a, b):  # noqa: ANN001, ANN201 - NGSolve trial/test functions
        """:math:`\\sum (\\gamma/h)\\int (a\\cdot\\nu)(b\\cdot\\nu)\\,ds` over the oblique
        mirrors, or ``None``."""
        import ngsolve as ngs

        form = None
        for name, normal in self.oblique:
            nu = ngs.CoefficientFunction(tuple(float(c) for c in normal))
            term = PENALTY / ngs.specialcf.mesh_size * (a * nu) * (b * nu) * ngs.ds(name)
            form = term if form is None else form + term
        return form


#: The strip of the paper: mirrors x = 0, pi/k ("left", "right") and y = 0 ("bottom").
STRIP_LAYOUT = BoundaryLayout()
