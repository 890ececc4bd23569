"""The planning scenarios' yardstick: a true lower bound on the length of any collision-free walk.

The robot's body centre can come no nearer to a box than the body's own clearance (the body
plate's half-width; the legs only add to it). So every walk the robot can make keeps its centre
outside each box grown by that clearance — a rounded rectangle (the Minkowski sum). This module
replaces each grown box by a convex polygon *inscribed* in it (the rectangle's edges pushed out
by the clearance, each corner arc replaced by chords between points on the arc), which is a
subset of the true forbidden region, and finds the shortest path around those polygons on
their visibility graph (Dijkstra; the shortest path among polygons bends only at their
vertices). Smaller obstacles can only shorten a path, so the length is ≤ the shortest walk the
body could really make: ``walked / reference ≥ 1`` by construction. Nothing here uses the
robot's map, its planner or its margin.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from hexapod.sim.scenes import Box

FloatArray = npt.NDArray[np.float64]

ARC_POINTS = 3
"""Points on each corner's quarter arc (its two ends and the points between)."""
_EPS = 1e-9


def grown_box_polygon(box: Box, clearance_m: float) -> FloatArray:
    """The footprint of ``box`` grown by ``clearance_m``, as a convex polygon (K, 2), counter-
    clockwise, inscribed in the exact rounded rectangle (so never larger than it)."""
    if clearance_m < 0:
        raise ValueError(f"clearance_m must be ≥ 0, not {clearance_m}")
    hx, hy = box.size_m[0] / 2, box.size_m[1] / 2
    c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
    corners = (
        (hx, hy, 0.0),
        (-hx, hy, 0.5 * math.pi),
        (-hx, -hy, math.pi),
        (hx, -hy, 1.5 * math.pi),
    )
    points: list[tuple[float, float]] = []
    for cx, cy, start in corners:
        for a in np.linspace(start, start + 0.5 * math.pi, ARC_POINTS):
            u = cx + clearance_m * math.cos(a)
            v = cy + clearance_m * math.sin(a)
            points.append((box.center_m[0] + c * u - s * v, box.center_m[1] + s * u + c * v))
    poly = np.array(points)
    # Drop repeated vertices (clearance 0 gives each corner three times).
    keep = np.ones(len(poly), dtype=bool)
    for i in range(len(poly)):
        if np.linalg.norm(poly[i] - poly[i - 1]) < _EPS:
            keep[i] = False
    return poly[keep]


def _edge_normals(poly: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Outward unit normals and the start point of each edge of a counter-clockwise polygon."""
    edges = np.roll(poly, -1, axis=0) - poly
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, poly


def segment_enters(p: FloatArray, q: FloatArray, poly: FloatArray) -> bool:
    """Whether the segment ``p``–``q`` passes through the interior of convex ``poly`` (touching
    its boundary, or running along an edge, does not count): Cyrus–Beck clipping."""
    normals, starts = _edge_normals(poly)
    d = q - p
    t0, t1 = 0.0, 1.0
    for n, v in zip(normals, starts, strict=True):
        # Inside this edge's half-plane: n·(p + t d − v) < 0.
        num = float(n @ (p - v))
        den = float(n @ d)
        if abs(den) < _EPS:
            if num >= -_EPS:
                return False  # parallel to the edge and not strictly inside it
            continue
        t = -num / den
        if den < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t1 - t0 <= _EPS:
            return False
    return t1 - t0 > _EPS


def inside(point: FloatArray, poly: FloatArray) -> bool:
    """Whether ``point`` lies strictly inside convex ``poly``."""
    normals, starts = _edge_normals(poly)
    return bool(np.all(np.einsum("ij,ij->i", normals, point[None, :] - starts) < -_EPS))


def shortest_path(
    obstacles: Sequence[FloatArray],
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
) -> tuple[float, FloatArray]:
    """Length (m) and vertices of the shortest path from start to goal that enters no
    obstacle's interior; ``(inf, empty)`` when there is none (e.g. the goal is walled off or
    inside an obstacle)."""
    start = np.asarray(start_xy, dtype=float)
    goal = np.asarray(goal_xy, dtype=float)
    if any(inside(goal, poly) for poly in obstacles):
        return math.inf, np.zeros((0, 2))
    nodes = [start, goal]
    for poly in obstacles:
        for v in poly:
            if not any(inside(v, other) for other in obstacles):
                nodes.append(v)
    pts = np.array(nodes)
    n = len(pts)

    def visible(i: int, j: int) -> bool:
        return not any(segment_enters(pts[i], pts[j], poly) for poly in obstacles)

    dist = np.full(n, math.inf)
    prev = np.full(n, -1)
    dist[0] = 0.0
    done = np.zeros(n, dtype=bool)
    heap = [(0.0, 0)]
    while heap:
        d, i = heapq.heappop(heap)
        if done[i]:
            continue
        done[i] = True
        if i == 1:
            break
        for j in range(n):
            if done[j] or j == i:
                continue
            nd = d + float(np.linalg.norm(pts[j] - pts[i]))
            if nd < dist[j] - 1e-12 and visible(i, j):
                dist[j] = nd
                prev[j] = i
                heapq.heappush(heap, (nd, j))
    if not math.isfinite(dist[1]):
        return math.inf, np.zeros((0, 2))
    path = [1]
    while path[-1] != 0:
        path.append(int(prev[path[-1]]))
    return float(dist[1]), pts[path[::-1]]


def lower_bound_length_m(
    boxes: Iterable[Box],
    clearance_m: float,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
) -> float:
    """Shortest collision-free length (m) for a body centre that keeps ``clearance_m`` from
    every box: a true lower bound on any walk the robot could make between the two points."""
    polys = [grown_box_polygon(b, clearance_m) for b in boxes]
    return shortest_path(polys, start_xy, goal_xy)[0]
