"""Mirror images of the half cell :math:`0 \\le x \\le W` (:math:`W = \\pi/k`) for display.

A run covers half a wavelength with mirror symmetry about :math:`x = 0` and :math:`x = W`.
Reflecting across both lines repeatedly tiles the line with copies; copy ``j`` covers
:math:`[jW, (j+1)W]` and is

.. math::

    x \\mapsto jW + x \\quad (j \\text{ even}), \\qquad
    x \\mapsto (j+1)W - x \\quad (j \\text{ odd}),

so copy 0 is the computed cell, copy -1 its reflection across :math:`x = 0` and copy 1 its
reflection across :math:`x = W`. Every plot of the package (snapshots, edge curves, the
figure panels) draws these copies with :func:`mirror_images` and
:func:`mirrored_polyline`.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["mirror_image", "mirror_images", "mirrored_polyline"]


def mirror_image(x: ArrayLike, width: float, j: int) -> NDArray[np.float64]:
    """Coordinates ``x`` of the half cell ``[0, width]`` in copy ``j`` (see the module)."""
    x = np.asarray(x, dtype=float)
    return j * width + x if j % 2 == 0 else (j + 1) * width - x


def mirror_images(x: ArrayLike, width: float, copies: Iterable[int]) -> list[NDArray[np.float64]]:
    """:func:`mirror_image` of ``x`` for each copy index in ``copies``, in that order."""
    return [mirror_image(x, width, j) for j in copies]


def mirrored_polyline(
    points: ArrayLike, width: float, copies: Iterable[int]
) -> NDArray[np.float64]:
    """One polyline through the images of a curve in consecutive copies, left to right.

    Parameters
    ----------
    points : (P, 2) array
        Curve from the mirror :math:`x = 0` to the mirror :math:`x = W` (e.g. the edge),
        optionally followed by the edges of holes, islands and pieces of the sheet after
        rows of NaN (each drawn apart; so is an edge ending on the midline y = 0).
    width : float
        Half-cell width :math:`W`.
    copies : iterable of int
        Consecutive increasing copy indices (e.g. ``range(-3, 3)``).

    Returns
    -------
    (P * len(copies), 2) array
        The images, odd copies reversed, so consecutive images join on the mirror lines.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    copies = list(copies)
    gaps = np.flatnonzero(np.isnan(pts[:, 0]))
    tol = 1e-9 * max(1.0, width)
    on_midline = bool(len(pts)) and (abs(pts[0, 1]) < tol or abs(pts[-1, 1]) < tol)
    if gaps.size or on_midline:
        # the edge, then the edges of the holes, islands and further pieces of the sheet
        # after rows of NaN (a run through topology changes): the images of an edge from
        # x = 0 to x = W joined, those of every other curve apart (a piece of the sheet
        # ends on the midline y = 0, its images meet only at the mirror it ends on)
        pieces = [p[1:] if i else p for i, p in enumerate(np.split(pts, gaps))]
        first = pieces[0]
        spans = abs(first[0, 1]) >= tol and abs(first[-1, 1]) >= tol
        out = [mirrored_polyline(first, width, copies)] if spans else []
        for hole in pieces if not spans else pieces[1:]:
            ends_on = [
                abs(hole[0, 0] - x) < tol and abs(hole[-1, 0] - x) < tol for x in (0.0, width)
            ]
            ends_on.append(abs(hole[0, 1]) < tol or abs(hole[-1, 1]) < tol)
            if not any(ends_on):  # a closed hole: draw its closing segment too
                hole = np.vstack([hole, hole[:1]])
            for j in copies:
                image = np.column_stack([mirror_image(hole[:, 0], width, j), hole[:, 1]])
                out += [np.full((1, 2), np.nan), image] if out else [image]
        return np.concatenate(out)
    parts = []
    for j in copies:
        part = np.column_stack([mirror_image(pts[:, 0], width, j), pts[:, 1]])
        parts.append(part if j % 2 == 0 else part[::-1])
    return np.concatenate(parts) if parts else np.zeros((0, 2))
