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

    The scan is vectorised: from each kept cell, the line of sight to a batch of later cells is
    evaluated at once (:func:`_los_batch`), batches doubling in size, and the first blocked one
    ends the run — the same cells as testing them one by one (:func:`_shorten_scalar`).
    """
    n = len(cells)
    if n <= 2:
        return list(cells)
    pts = np.asarray(cells, dtype=np.int64).reshape(n, 2)
    h, w = traversable.shape
    r_min, c_min = (int(v) for v in pts.min(axis=0))
    r_max, c_max = (int(v) for v in pts.max(axis=0))
    if r_min < 0 or c_min < 0 or r_max >= h or c_max >= w:
        return _shorten_scalar(cells, traversable)  # off-map cells: rare, keep it simple
    # Every cell a centre-to-centre segment touches lies in the path's bounding box, so only
    # that box is needed: blocked[r, c] prefix sums down each column of it.
    box = np.logical_not(traversable[r_min : r_max + 1, c_min : c_max + 1])
    below = np.zeros((box.shape[0] + 1, box.shape[1]), dtype=np.int32)
    np.cumsum(box, axis=0, out=below[1:])
    local = pts - np.array([r_min, c_min], dtype=np.int64)
    out = [cells[0]]
    i = 0
    while i < n - 1:
        j = _first_blocked(local, below, i) - 1
        out.append(cells[j])
        i = j
    return out


_FIRST_BATCH = 32


def _first_blocked(pts: npt.NDArray[np.int64], below: npt.NDArray[np.int32], i: int) -> int:
    """Smallest ``k >= i + 2`` without line of sight from ``pts[i]``, or ``len(pts)``."""
    n = len(pts)
    lo = i + 2
    size = _FIRST_BATCH
    while lo < n:
        hi = min(n, lo + size)
        clear = _los_batch(pts[i], pts[lo:hi], below)
        if not clear.all():
            return lo + int(np.argmin(clear))
        lo = hi
        size *= 2
    return n


def _los_batch(
    a: npt.NDArray[np.int64], b: npt.NDArray[np.int64], below: npt.NDArray[np.int32]
) -> npt.NDArray[np.bool_]:
    """Line of sight from cell ``a`` to each cell of ``b`` (the exact test of touched_cells).

    Doubled coordinates, anchor centre ``(xa, ya) = (2·ca + 1, 2·ra + 1)``. For a non-vertical
    segment with ``dx = xb - xa``, ``Y·|dx| = A + X·B`` exactly, with ``B = dy·sign(dx)`` and
    ``A = ya·|dx| - xa·B``. In column band ``c`` the segment spans ``X ∈ [Xlo, Xhi]`` — ``[2c,
    2c + 2]`` clipped to the end points' centres — and meets rows ``r_lo..r_hi`` as in
    :func:`touched_cells`; the band is clear iff ``below[r_hi + 1, c] == below[r_lo, c]``
    (``below`` holds per-column counts of blocked cells above each row). A vertical segment is
    one band.
    """
    ar, ac = int(a[0]), int(a[1])
    br, bc = b[:, 0], b[:, 1]
    width = below.shape[1]
    flat = below.ravel()
    clear = np.empty(len(b), dtype=np.bool_)
    vertical = bc == ac
    if vertical.any():
        rv = br[vertical]
        lo = np.minimum(rv, ar)
        hi = np.maximum(rv, ar)
        clear[vertical] = flat[(hi + 1) * width + ac] == flat[lo * width + ac]
        if vertical.all():
            return clear
        slant = ~vertical
        br, bc = br[slant], bc[slant]
    else:
        slant = None
    xa, ya = 2 * ac + 1, 2 * ar + 1
    dx = 2 * (bc - ac)
    adx = np.abs(dx)
    big_b = 2 * (br - ar) * np.sign(dx)
    big_a = ya * adx - xa * big_b
    cmin = np.minimum(bc, ac)
    ncols = np.abs(bc - ac) + 1
    starts = np.zeros(len(bc), dtype=np.int64)
    np.cumsum(ncols[:-1], out=starts[1:])
    total = int(starts[-1] + ncols[-1])
    seg = np.repeat(np.arange(len(bc)), ncols)
    col = np.arange(total) + (cmin - starts)[seg]
    x_lo = 2 * col
    x_hi = x_lo + 2
    x_lo[starts] += 1  # first band starts at the left end point's centre
    x_hi[starts + ncols - 1] -= 1  # last band ends at the right one's
    sb, sa = big_b[seg], big_a[seg]
    na = sa + x_lo * sb
    nb = sa + x_hi * sb
    den = (2 * adx)[seg]
    r_lo = -(-np.minimum(na, nb) // den) - 1
    r_hi = np.maximum(na, nb) // den
    blocked = flat[(r_hi + 1) * width + col] - flat[r_lo * width + col]
    clear_slant = np.add.reduceat(blocked, starts) == 0
    if slant is None:
        return clear_slant
    clear[slant] = clear_slant
    return clear


def _shorten_scalar(cells: Sequence[Cell], traversable: npt.NDArray[np.bool_]) -> list[Cell]:
    """Reference for :func:`shorten_path`: one line-of-sight test per candidate cell."""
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
