"""Robot-core's own attitude estimate from a rate gyro and an accelerometer (no magnetometer).

A nonlinear complementary filter on SO(3) (Mahony, Hamel & Pflimlin, IEEE TAC 2008, "explicit
complementary filter"): the gyro is integrated for the fast motion; the accelerometer's
direction, which at low frequency is gravity, pulls roll and pitch back with gain ``kp`` and
an integral term ``ki`` learns the gyro bias about the two horizontal axes. Yaw has no
absolute reference, so it is the integral of the bias-corrected gyro.

Two guards keep the accelerometer honest on a walking robot:

- its correction is weighted by how close ``|a|`` is to g (full weight within
  ``accel_trust_band_m_s2``, none beyond twice that), so foot impacts and body accelerations
  do not tilt the estimate;
- the yaw-axis bias, which the accelerometer cannot see, is learnt only while the robot is
  known to be still (the caller says so: gait idle, no command) and the gyro agrees
  (``|ω − b̂| < still_rate_rad_s``) — the "zero-rate update" of an MPU-6050 driver calibrating
  at rest — and, walking, from the legs: when the caller passes the yaw rate the stance feet
  imply (leg odometry, only while the gait is not turning, where the feet do not slip), the
  difference to the gyro's z rate is learnt as bias with the slower
  ``odometry_bias_time_constant_s``.

Calibration at rest (``calibration_s`` > 0): an accelerometer's zero-g offset (tens of mg
on an MPU-6050, i.e. 1–2° of tilt) is indistinguishable from tilt, so it is measured the way
a real robot's is — standing on level ground. :class:`AttitudeFilter` assumes the body is
level when it is reset (the robot starts on level ground, as every thesis experiment did) and
takes the mean horizontal specific force of the still samples in the first
``calibration_s`` as the offset, and their mean rate as the gyro bias (samples whose rate
exceeds ``max_bias_rad_s + still_rate_rad_s`` are motion, not bias, and are skipped).
A robot reset on a slope would carry the slope as an offset: set ``calibration_s = 0`` there.

Frames: body x forward, y left, z up; the quaternion is ``q_world_body`` as (x, y, z, w), the
order of :mod:`robot_core.rotations`. Pure: no time source, no I/O; the caller passes ``dt_s``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from robot_core.errors import ConfigError
from robot_core.rotations import quaternion_to_rpy

GRAVITY_M_S2 = 9.81

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class AttitudeConfig:
    """Gains and guards of :class:`AttitudeFilter` (the defaults are tuned for the 40 Hz tick
    and an MPU-6050-class part; see docs/sim.md "Sensors")."""

    kp_per_s: float = 1.0
    """Proportional gain of the gravity correction (1/s): roll/pitch follow the accelerometer
    with a time constant ≈ 1/kp (1 s) and the gyro above that."""
    ki_per_s2: float = 0.25
    """Integral gain (1/s²) learning the gyro bias about the horizontal axes; kp² = 4 ki
    makes the tilt loop critically damped (a double pole at kp/2: 2 s)."""
    accel_trust_band_m_s2: float = 0.5
    """``||a| − g|`` below which the accelerometer is fully trusted; none beyond twice it."""
    still_rate_rad_s: float = 0.02
    """Largest bias-corrected rate (rad/s) at which a still robot learns its gyro bias."""
    still_time_constant_s: float = 1.0
    """Time constant (s) of the at-rest bias learning (all three axes)."""
    max_bias_rad_s: float = 0.05
    """The bias estimate is clamped to ±this (rad/s, ≈ 3 °/s; MPU-6050 ZRO is ±20 °/s
    uncalibrated, a few tenths of °/s after factory trim)."""
    odometry_bias_time_constant_s: float = 5.0
    """Time constant (s) of the yaw-bias learning against the legs' yaw rate."""
    odometry_rate_gate_rad_s: float = 0.2
    """Samples whose gyro and leg yaw rates differ by more (rad/s) are not used (impacts)."""
    calibration_s: float = 0.5
    """Window (s) after a reset in which still samples calibrate the accelerometer's
    horizontal offset on the (assumed) level start and the gyro bias; 0 = no calibration."""

    def __post_init__(self) -> None:
        for name in (
            "kp_per_s",
            "ki_per_s2",
            "still_rate_rad_s",
            "max_bias_rad_s",
            "calibration_s",
            "odometry_rate_gate_rad_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"attitude.{name} must be finite and >= 0, not {value}")
        for name in (
            "accel_trust_band_m_s2",
            "still_time_constant_s",
            "odometry_bias_time_constant_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"attitude.{name} must be finite and > 0, not {value}")


@dataclass(frozen=True)
class AttitudeEstimate:
    """The filter's state after an update."""

    quaternion_xyzw: Quat
    """Estimated ``q_world_body`` (x, y, z, w); yaw relative to the heading at the first
    sample."""
    gyro_bias_rad_s: Vec3
    """Estimated gyro bias (body frame, rad/s)."""
    rate_rad_s: Vec3
    """Bias-corrected body rate (rad/s, body frame) of the last sample."""

    @property
    def rpy_rad(self) -> tuple[float, float, float]:
        return quaternion_to_rpy(self.quaternion_xyzw)

    @property
    def world_yaw_rate_rad_s(self) -> float:
        """Rate of turn about the world's vertical (rad/s) of the bias-corrected gyro."""
        x, y, z, w = self.quaternion_xyzw
        # Third row of R_world_body: the world z axis in body coordinates.
        r20 = 2.0 * (x * z - w * y)
        r21 = 2.0 * (y * z + w * x)
        r22 = 1.0 - 2.0 * (x * x + y * y)
        gx, gy, gz = self.rate_rad_s
        return r20 * gx + r21 * gy + r22 * gz


LEVEL = AttitudeEstimate((0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def quaternion_from_gravity(accel_m_s2: Vec3) -> Quat:
    """The attitude with zero yaw whose body-frame "up" is the measured specific force."""
    ax, ay, az = accel_m_s2
    roll = math.atan2(ay, az)
    pitch = math.atan2(-ax, math.hypot(ay, az))
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    # q = qz(0) · qy(pitch) · qx(roll)
    return (sr * cp, cr * sp, -sr * sp, cr * cp)


def _accel_weight(norm_m_s2: float, band_m_s2: float) -> float:
    off = abs(norm_m_s2 - GRAVITY_M_S2)
    if off <= band_m_s2:
        return 1.0
    return max(0.0, 2.0 - off / band_m_s2)


def _clamp(v: float, limit: float) -> float:
    return max(-limit, min(limit, v))


def attitude_step(
    estimate: AttitudeEstimate,
    gyro_rad_s: Vec3,
    accel_m_s2: Vec3,
    dt_s: float,
    config: AttitudeConfig,
    still: bool = False,
    leg_yaw_rate_rad_s: float | None = None,
) -> AttitudeEstimate:
    """One filter update with a gyro and accelerometer sample taken ``dt_s`` after the last.

    ``still``: the caller knows the body is not meant to move (gait idle, nothing commanded);
    the gyro bias is then also learnt from the rate itself. ``leg_yaw_rate_rad_s``: the yaw
    rate (rad/s) leg odometry measured over the same period, when the caller trusts it (not
    turning); the z bias then follows the gyro − legs difference. Non-finite samples leave the
    estimate as it was (a dropped sample is not a reason to stop the loop).
    """
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"attitude update needs a finite dt_s > 0, not {dt_s}")
    if not all(math.isfinite(v) for v in (*gyro_rad_s, *accel_m_s2)):
        return estimate
    x, y, z, w = estimate.quaternion_xyzw
    bx, by, bz = estimate.gyro_bias_rad_s
    gx, gy, gz = gyro_rad_s
    # Gravity direction the estimate predicts in the body frame (world z in body coordinates).
    vx = 2.0 * (x * z - w * y)
    vy = 2.0 * (y * z + w * x)
    vz = 1.0 - 2.0 * (x * x + y * y)
    ax, ay, az = accel_m_s2
    norm = math.sqrt(ax * ax + ay * ay + az * az)
    ex = ey = ez = 0.0
    if norm > 1e-6:
        k = _accel_weight(norm, config.accel_trust_band_m_s2) / norm
        ax, ay, az = ax * k, ay * k, az * k
        # Error: measured × predicted "up" (a rotation that brings the prediction onto it).
        ex = ay * vz - az * vy
        ey = az * vx - ax * vz
        ez = ax * vy - ay * vx
    limit = config.max_bias_rad_s
    bx = _clamp(bx - config.ki_per_s2 * ex * dt_s, limit)
    by = _clamp(by - config.ki_per_s2 * ey * dt_s, limit)
    bz = _clamp(bz - config.ki_per_s2 * ez * dt_s, limit)
    if still:
        rx, ry, rz = gx - bx, gy - by, gz - bz
        if math.sqrt(rx * rx + ry * ry + rz * rz) < config.still_rate_rad_s:
            alpha = min(1.0, dt_s / config.still_time_constant_s)
            bx = _clamp(bx + alpha * rx, limit)
            by = _clamp(by + alpha * ry, limit)
            bz = _clamp(bz + alpha * rz, limit)
    elif leg_yaw_rate_rad_s is not None and math.isfinite(leg_yaw_rate_rad_s):
        diff = gz - bz - leg_yaw_rate_rad_s
        if abs(diff) < config.odometry_rate_gate_rad_s:
            alpha = min(1.0, dt_s / config.odometry_bias_time_constant_s)
            bz = _clamp(bz + alpha * diff, limit)
    rate = (gx - bx, gy - by, gz - bz)
    wx = rate[0] + config.kp_per_s * ex
    wy = rate[1] + config.kp_per_s * ey
    wz = rate[2] + config.kp_per_s * ez
    # q ← q ⊗ exp(ω dt / 2), exact for a constant rate over the step.
    angle = math.sqrt(wx * wx + wy * wy + wz * wz) * dt_s
    if angle > 1e-12:
        s = math.sin(angle / 2.0) / (angle / dt_s)
        c = math.cos(angle / 2.0)
    else:
        s, c = dt_s / 2.0, 1.0
    dx, dy, dz, dw = wx * s, wy * s, wz * s, c
    nx = w * dx + x * dw + y * dz - z * dy
    ny = w * dy - x * dz + y * dw + z * dx
    nz = w * dz + x * dy - y * dx + z * dw
    nw = w * dw - x * dx - y * dy - z * dz
    n = math.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
    return AttitudeEstimate((nx / n, ny / n, nz / n, nw / n), (bx, by, bz), rate)


class AttitudeFilter:
    """:func:`attitude_step` with its state and the level calibration: what robot-core's tick
    owns."""

    def __init__(self, config: AttitudeConfig | None = None) -> None:
        self.config = config if config is not None else AttitudeConfig()
        self.estimate = LEVEL
        self.accel_offset_m_s2: tuple[float, float] = (0.0, 0.0)
        """Calibrated horizontal accelerometer offset (x, y; m/s²), subtracted from samples."""
        self._started = False
        self._elapsed_s = 0.0
        self._calibration: list[tuple[float, ...]] = []

    def reset(self) -> None:
        """Forget everything; the next sample starts the estimate (level, if calibrating)."""
        self.estimate = LEVEL
        self.accel_offset_m_s2 = (0.0, 0.0)
        self._started = False
        self._elapsed_s = 0.0
        self._calibration = []

    def _calibrate(self, gyro_rad_s: Vec3, accel_m_s2: Vec3, dt_s: float, still: bool) -> None:
        cfg = self.config
        self._elapsed_s += dt_s
        if cfg.calibration_s <= 0.0 or self._elapsed_s > cfg.calibration_s + 1e-9 or not still:
            return
        norm = math.sqrt(sum(a * a for a in accel_m_s2))
        if _accel_weight(norm, cfg.accel_trust_band_m_s2) < 1.0:
            return
        if not all(math.isfinite(g) for g in gyro_rad_s):
            return
        if math.sqrt(sum(g * g for g in gyro_rad_s)) > cfg.max_bias_rad_s + cfg.still_rate_rad_s:
            return
        self._calibration.append((accel_m_s2[0], accel_m_s2[1], *gyro_rad_s))
        n = len(self._calibration)
        mean = [sum(c[i] for c in self._calibration) / n for i in range(5)]
        self.accel_offset_m_s2 = (mean[0], mean[1])
        self.estimate = dataclasses.replace(
            self.estimate, gyro_bias_rad_s=(mean[2], mean[3], mean[4])
        )

    def update(
        self,
        gyro_rad_s: Vec3,
        accel_m_s2: Vec3,
        dt_s: float,
        still: bool = False,
        leg_yaw_rate_rad_s: float | None = None,
    ) -> AttitudeEstimate:
        """Fold in one sample; the first one after a reset initialises the estimate."""
        if not all(math.isfinite(v) for v in accel_m_s2) or not any(accel_m_s2):
            return self.estimate
        if not self._started:
            self._started = True
            if self.config.calibration_s > 0.0:
                self.estimate = LEVEL
                self._calibrate(gyro_rad_s, accel_m_s2, 0.0, still=True)
            else:
                q = quaternion_from_gravity(accel_m_s2)
                self.estimate = AttitudeEstimate(q, (0.0, 0.0, 0.0), LEVEL.rate_rad_s)
            return self.estimate
        self._calibrate(gyro_rad_s, accel_m_s2, dt_s, still)
        ox, oy = self.accel_offset_m_s2
        corrected = (accel_m_s2[0] - ox, accel_m_s2[1] - oy, accel_m_s2[2])
        self.estimate = attitude_step(
            self.estimate, gyro_rad_s, corrected, dt_s, self.config, still, leg_yaw_rate_rad_s
        )
        return self.estimate


__all__ = [
    "LEVEL",
    "AttitudeConfig",
    "AttitudeEstimate",
    "AttitudeFilter",
    "attitude_step",
    "quaternion_from_gravity",
]
