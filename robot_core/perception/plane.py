"""Planes, the floor-fit result types, and the vectorized geometry both floor fits share.

A plane is ``n · p + d = 0`` (Eq. 2.3) with ``n`` a unit normal; ``n · p + d`` is the signed
distance of ``p`` from it (the height, for a floor whose ``n`` points up). Both fits work in
whatever frame the points are given in; the mapping pipeline uses the *level* frame (world
axes, origin on the floor under the robot), where the floor is about ``z = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Plane:
    """``normal · p + offset_m = 0``; ``normal`` is unit length."""

    normal: FloatArray
    offset_m: float

    @staticmethod
    def horizontal(height_m: float = 0.0) -> Plane:
        """The plane ``z = height_m`` with its normal up."""
        return Plane(np.array([0.0, 0.0, 1.0]), -height_m)

    def signed_distance(self, points: FloatArray) -> FloatArray:
        """Signed distance (m) of points (N, 3) from the plane, positive on the normal side."""
        return np.asarray(points @ self.normal + self.offset_m)

    def angle_to(self, other: Plane) -> float:
        """Angle (rad) between the two normals, ignoring their signs."""
        c = abs(float(np.dot(self.normal, other.normal)))
        return math.acos(min(1.0, c))

    def height_at_origin(self) -> float:
        """Where the plane crosses the line through the origin along its normal (m)."""
        return -self.offset_m

    def transformed(self, R: FloatArray, t: FloatArray) -> Plane:
        """The same plane in frame a, given ``p_a = R p_b + t`` and this plane in frame b."""
        n = R @ self.normal
        return Plane(n, self.offset_m - float(n @ t))


@dataclass(frozen=True, eq=False)
class PlaneFit:
    """A floor was found."""

    plane: Plane
    inliers: int
    points_used: int
    method: Literal["ransac", "ransop"]


@dataclass(frozen=True)
class NoFloor:
    """No floor in this frame; ``reason`` says why (too few points, no plane, rejected)."""

    reason: str
    points_used: int = 0


FloorResult = PlaneFit | NoFloor


def triple_planes(
    p0: FloatArray, p1: FloatArray, p2: FloatArray, up: FloatArray | None = None
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """Planes through K point triples (each (K, 3)): unit normals (K, 3), offsets (K,), valid (K,).

    A triple is invalid when its points are (nearly) collinear. With ``up`` given, normals are
    flipped to have a non-negative component along it.
    """
    n = np.cross(p1 - p0, p2 - p0)
    norm = np.linalg.norm(n, axis=1)
    scale = np.maximum(np.linalg.norm(p1 - p0, axis=1) * np.linalg.norm(p2 - p0, axis=1), 1e-300)
    valid = norm > 1e-6 * scale
    n = n / np.where(norm > 0, norm, 1.0)[:, None]
    if up is not None:
        n = n * np.where(n @ up < 0.0, -1.0, 1.0)[:, None]
    d = -np.einsum("ij,ij->i", n, p0)
    return n, d, valid


def fit_plane_lsq(points: FloatArray, up: FloatArray | None = None) -> Plane:
    """Total least-squares plane through points (N ≥ 3, 3): the normal of least variance."""
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    n = vt[-1]
    if up is not None and float(n @ up) < 0.0:
        n = -n
    return Plane(n, -float(n @ centroid))


def fit_sample(points: npt.ArrayLike, max_points: int, rng: np.random.Generator) -> FloatArray:
    """At most ``max_points`` random rows of a (N, 3) array (drawn with replacement when there
    are more, which is cheaper and as good for a fit), keeping only rows whose coordinates are
    all finite, as float64."""
    arr = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if arr.shape[0] > max_points:
        arr = arr[rng.integers(0, arr.shape[0], size=max_points)]
    return arr[np.isfinite(arr).all(axis=1)]


def random_triples(n_points: int, k: int, rng: np.random.Generator) -> npt.NDArray[np.intp]:
    """K triples (K, 3) of distinct indices into ``n_points`` points, uniformly at random."""
    a = rng.integers(0, n_points, size=k)
    b = rng.integers(0, n_points - 1, size=k)
    b = b + (b >= a)
    c = rng.integers(0, n_points - 2, size=k)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    c = c + (c >= lo)
    c = c + (c >= hi)
    return np.stack([a, b, c], axis=1)


def refine_plane(
    points: FloatArray,
    plane: Plane,
    threshold_m: float,
    up: FloatArray | None = None,
    max_refits: int = 20,
) -> tuple[Plane, npt.NDArray[np.bool_]]:
    """Least-squares refit of ``plane`` on its close points; the plane and its inliers.

    First on the points within ``threshold_m / 2``, then, again and again, on those within
    2.5 robust σ (1.4826 · median |residual|, at least 2 mm) of the last fit, so the foot of a
    wall or a box does not tilt the floor — until the refit set stops changing (at most
    ``max_refits`` fits: a hypothesis a few degrees off needs several to reach the floor; two
    left it 2–3° off). Inliers are the points within ``threshold_m``. Keeps the previous plane
    if a refit keeps fewer than half of its inliers (it slid off the model).
    """
    best = plane
    best_inliers = np.abs(plane.signed_distance(points)) < threshold_m
    band = 0.5 * threshold_m
    current = plane
    previous: npt.NDArray[np.bool_] | None = None
    for _ in range(max_refits):
        residual = np.abs(current.signed_distance(points))
        close = residual < band
        if close.sum() < 3 or (previous is not None and np.array_equal(close, previous)):
            break
        previous = close
        current = fit_plane_lsq(points[close], up)
        residual = np.abs(current.signed_distance(points))
        inliers = residual < threshold_m
        if 2 * inliers.sum() < best_inliers.sum():
            break
        best, best_inliers = current, inliers
        band = max(2.5 * 1.4826 * float(np.median(residual[close])), 0.002)
    return best, best_inliers
