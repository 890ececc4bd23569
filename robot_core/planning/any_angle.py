"""Any-angle shortening of a grid path (Theta*-style line of sight, as a post-process).

The thesis (5.1) notes that the 8-connected road map makes the robot walk 45° staircases; the
optimal path is mostly at another angle. :func:`shorten_path` keeps a subset of the grid path's
cells so that each kept pair is joined by a straight segment between cell centres that has line
of sight on the planning map.

Line of sight is conservative: a segment is clear only if every cell whose *closed* square it
touches is traversable — including cells touched only at a corner. So the shortened path never
enters, crosses or grazes a lethal (obstacle or margin) cell, which matches the corner-cutting
rule of :mod:`robot_core.planning.grid`. The test is exact: it uses integer arithmetic on
doubled coordinates, no floating point.

Coordinates: a cell ``(row, col)`` is the square ``[row, row+1] × [col, col+1]`` and its centre is
``(row + 0.5, col + 0.5)``, in cell units.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence

import numpy as np
import numpy.typing as npt

from robot_core.planning.grid import Cell


def touched_cells(a: Cell, b: Cell) -> Iterator[Cell]:
    """Every cell whose closed square meets the segment between the centres of ``a`` and ``b``."""
    (r0, c0), (r1, c1) = (a, b) if a[1] <= b[1] else (b, a)
    if c0 == c1:
        lo, hi = (r0, r1) if r0 <= r1 else (r1, r0)
        for r in range(lo, hi + 1):
            yield (r, c0)
        return
    # Doubled coordinates: centre (2r+1, 2c+1); the segment is Y(X) = Y0 + (X - X0)·dY/dX.
    x0, y0 = 2 * c0 + 1, 2 * r0 + 1
    dx, dy = 2 * (c1 - c0), 2 * (r1 - r0)
    for c in range(c0, c1 + 1):
        xa = max(2 * c, x0)
        xb = min(2 * c + 2, x0 + dx)
        # Y·dx at both ends of this column band (exact integers).
        na = y0 * dx + (xa - x0) * dy
        nb = y0 * dx + (xb - x0) * dy
        n_lo, n_hi = (na, nb) if na <= nb else (nb, na)
        # Row r meets [Ylo, Yhi] iff 2r ≤ Yhi and 2r + 2 ≥ Ylo.
        r_lo = -((-n_lo) // (2 * dx)) - 1
        r_hi = n_hi // (2 * dx)
        for r in range(r_lo, r_hi + 1):
            yield (r, c)


def line_of_sight(traversable: npt.NDArray[np.bool_], a: Cell, b: Cell) -> bool:
    """Whether the centre-to-centre segment ``a``–``b`` touches only traversable, on-map cells."""
    return _los(traversable.tolist(), a, b)


def _los(rows: list[list[bool]], a: Cell, b: Cell) -> bool:
    h, w = len(rows), len(rows[0])
    for r, c in touched_cells(a, b):
        if not (0 <= r < h and 0 <= c < w) or not rows[r][c]:
            return False
    return True


def shorten_path(cells: Sequence[Cell], traversable: npt.NDArray[np.bool_]) -> list[Cell]:
    """Drop grid-path cells that a straight, clear segment can skip (greedy string pulling).

    From each kept cell the path is extended to the farthest later cell that is still in line of
    sight, scanning forward until the first blocked one. A step between consecutive grid cells is
    always kept even if the conservative line of sight refuses it, so the result is never worse
    than the input path. First and last cells are always kept. ``traversable`` is the boolean
    traversability mask of the planning map (``GridGraph.mask``).
    """
    n = len(cells)
    if n <= 2:
        return list(cells)
    rows = traversable.tolist()
    out = [cells[0]]
    i = 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and _los(rows, cells[i], cells[j + 1]):
            j += 1
        out.append(cells[j])
        i = j
    return out


def polyline_length(cells: Sequence[Cell]) -> float:
    """Euclidean length of a cell polyline through cell centres, in cells."""
    total = 0.0
    for (r0, c0), (r1, c1) in itertools.pairwise(cells):
        total += float(np.hypot(r1 - r0, c1 - c0))
    return total
