"""Analytic 3-DOF leg kinematics (coxa, femur, tibia) in the leg frame.

Leg frame: origin on the coxa axis, x radially out along the mount yaw, z up, y = z × x.
Joint angles (see ``docs/conventions.md``):

- coxa ``q0``: rotation about the leg's z axis; 0 points the leg along x, positive is
  counter-clockwise seen from above.
- femur ``q1``: 0 is a horizontal femur; positive lifts the knee.
- tibia ``q2``: 0 is the tibia at a right angle to the femur, pointing down when the femur is
  horizontal; positive opens the knee (the foot swings outwards).

The IK returns the knee-up solution, the only one the PhantomX's limits allow.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from robot_core.config import LegGeometry
from robot_core.errors import UnreachableTarget

FloatArray = npt.NDArray[np.float64]

_EPS = 1e-9


def leg_fk(geometry: LegGeometry, q_rad: FloatArray) -> FloatArray:
    """Foot position ``p_leg_foot`` (m) for joint angles ``q_rad`` = (coxa, femur, tibia)."""
    q0, q1, q2 = float(q_rad[0]), float(q_rad[1]), float(q_rad[2])
    tibia_dir = q1 - math.pi / 2.0 + q2
    r = geometry.coxa_m + geometry.femur_m * math.cos(q1) + geometry.tibia_m * math.cos(tibia_dir)
    z = geometry.femur_m * math.sin(q1) + geometry.tibia_m * math.sin(tibia_dir)
    return np.array([r * math.cos(q0), r * math.sin(q0), z])


def leg_segment_points(geometry: LegGeometry, q_rad: FloatArray) -> FloatArray:
    """Leg-frame positions of coxa joint, femur joint, knee and foot, shape (4, 3) — for drawing."""
    q0, q1, q2 = float(q_rad[0]), float(q_rad[1]), float(q_rad[2])
    c, s = math.cos(q0), math.sin(q0)
    tibia_dir = q1 - math.pi / 2.0 + q2
    radial = [
        (0.0, 0.0),
        (geometry.coxa_m, 0.0),
        (geometry.coxa_m + geometry.femur_m * math.cos(q1), geometry.femur_m * math.sin(q1)),
    ]
    r_knee, z_knee = radial[2]
    radial.append(
        (
            r_knee + geometry.tibia_m * math.cos(tibia_dir),
            z_knee + geometry.tibia_m * math.sin(tibia_dir),
        )
    )
    return np.array([[r * c, r * s, z] for r, z in radial])


def leg_ik(geometry: LegGeometry, p_leg_foot: FloatArray, check_limits: bool = True) -> FloatArray:
    """Joint angles (coxa, femur, tibia) that put the foot at ``p_leg_foot``.

    Raises :class:`UnreachableTarget` when the point is out of reach of the segments or, with
    ``check_limits``, when the solution violates a joint limit.
    """
    x, y, z = float(p_leg_foot[0]), float(p_leg_foot[1]), float(p_leg_foot[2])
    return np.array(_solve_leg(geometry, x, y, z, check_limits))


def legs_ik(geometry: LegGeometry, p_leg_feet: FloatArray, check_limits: bool = True) -> FloatArray:
    """:func:`leg_ik` of every row of ``p_leg_feet`` (N, 3): (N, 3) joint angles.

    One conversion in and one out around the scalar solver: the control tick runs it for all
    six legs every 25 ms. Raises :class:`UnreachableTarget` with ``leg`` set to the first row
    that cannot be solved.
    """
    rows = np.asarray(p_leg_feet, dtype=np.float64).reshape(-1, 3).tolist()
    q = []
    for leg, (x, y, z) in enumerate(rows):
        try:
            q.append(_solve_leg(geometry, x, y, z, check_limits))
        except UnreachableTarget as exc:
            raise UnreachableTarget(str(exc), leg=leg) from exc
    return np.array(q, dtype=np.float64).reshape(-1, 3)


def _solve_leg(
    geometry: LegGeometry, x: float, y: float, z: float, check_limits: bool
) -> tuple[float, float, float]:
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise UnreachableTarget(f"foot target {(x, y, z)} is not finite")
    r_xy = math.hypot(x, y)
    if r_xy < _EPS:
        raise UnreachableTarget("foot target lies on the coxa axis (coxa angle undefined)")
    q0 = math.atan2(y, x)
    r = r_xy - geometry.coxa_m
    d2 = r * r + z * z
    d = math.sqrt(d2)
    f, t = geometry.femur_m, geometry.tibia_m
    if d > f + t + _EPS or d < abs(t - f) - _EPS or d < _EPS:
        raise UnreachableTarget(
            f"foot target ({x:.4f}, {y:.4f}, {z:.4f}) m is {d:.4f} m from the femur joint; "
            f"reach is [{abs(t - f):.4f}, {f + t:.4f}] m"
        )
    # Interior knee angle (between femur and tibia) by the law of cosines.
    cos_knee = min(1.0, max(-1.0, (f * f + t * t - d2) / (2.0 * f * t)))
    knee = math.acos(cos_knee)
    cos_alpha = min(1.0, max(-1.0, (f * f + d2 - t * t) / (2.0 * f * d)))
    alpha = math.acos(cos_alpha)
    q = (q0, math.atan2(z, r) + alpha, knee - math.pi / 2.0)
    if check_limits:
        for name, value, (lo, hi) in zip(
            ("coxa", "femur", "tibia"), q, geometry.limits_rad, strict=True
        ):
            if not lo - 1e-9 <= value <= hi + 1e-9:
                raise UnreachableTarget(
                    f"foot target ({x:.4f}, {y:.4f}, {z:.4f}) m needs {name} "
                    f"{math.degrees(value):.1f}°, outside [{math.degrees(lo):.1f}°, "
                    f"{math.degrees(hi):.1f}°]"
                )
    return q


def legs_fk(geometry: LegGeometry, q_rad: FloatArray) -> FloatArray:
    """:func:`leg_fk` of every row of ``q_rad`` (N, 3) at once: (N, 3) foot positions (the
    control tick runs it for all six legs). NumPy's vector sin/cos may round the last bit
    differently from :mod:`math`'s on some CPUs."""
    q = np.asarray(q_rad, dtype=np.float64).reshape(-1, 3)
    q0, q1, q2 = q[:, 0], q[:, 1], q[:, 2]
    tibia_dir = q1 - math.pi / 2.0 + q2
    r = geometry.coxa_m + geometry.femur_m * np.cos(q1) + geometry.tibia_m * np.cos(tibia_dir)
    z = geometry.femur_m * np.sin(q1) + geometry.tibia_m * np.sin(tibia_dir)
    return np.stack([r * np.cos(q0), r * np.sin(q0), z], axis=1)


def within_limits(geometry: LegGeometry, q_rad: FloatArray) -> bool:
    """True when all three angles lie inside the joint limits."""
    return all(lo <= v <= hi for v, (lo, hi) in zip(q_rad, geometry.limits_rad, strict=True))
