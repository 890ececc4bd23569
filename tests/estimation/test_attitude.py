"""The attitude filter: static tilt, gyro bias on roll/pitch, yaw from the gyro, guards."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.errors import ConfigError
from robot_core.estimation import AttitudeConfig, AttitudeFilter, attitude_step
from robot_core.estimation.attitude import GRAVITY_M_S2, LEVEL
from robot_core.rotations import rotation_rpy, tilt_rad

DT_S = 0.025


def _gravity_in_body(roll: float, pitch: float, yaw: float = 0.0) -> tuple[float, float, float]:
    g = rotation_rpy(roll, pitch, yaw).T @ np.array([0.0, 0.0, GRAVITY_M_S2])
    return (float(g[0]), float(g[1]), float(g[2]))


def _run(f: AttitudeFilter, gyro, accel, seconds: float, still: bool = False):
    for _ in range(round(seconds / DT_S)):
        est = f.update(gyro, accel, DT_S, still=still)
    return est


@settings(max_examples=40, deadline=None)
@given(
    roll=st.floats(-0.5, 0.5),
    pitch=st.floats(-0.5, 0.5),
)
def test_the_first_sample_sets_roll_and_pitch_from_gravity(roll: float, pitch: float) -> None:
    f = AttitudeFilter(AttitudeConfig(calibration_s=0.0))
    r, p, y = f.update((0.0, 0.0, 0.0), _gravity_in_body(roll, pitch), DT_S).rpy_rad
    assert (r, p, y) == pytest.approx((roll, pitch, 0.0), abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    roll=st.floats(-0.4, 0.4),
    pitch=st.floats(-0.4, 0.4),
)
def test_converges_to_a_static_tilt_from_level(roll: float, pitch: float) -> None:
    """Started level (a wrong initial guess), a still, tilted body converges to its tilt."""
    f = AttitudeFilter()
    f.update((0.0, 0.0, 0.0), (0.0, 0.0, GRAVITY_M_S2), DT_S)
    est = _run(f, (0.0, 0.0, 0.0), _gravity_in_body(roll, pitch), 20.0)
    r, p, _ = est.rpy_rad
    assert r == pytest.approx(roll, abs=math.radians(0.1))
    assert p == pytest.approx(pitch, abs=math.radians(0.1))


@settings(max_examples=20, deadline=None)
@given(
    bx=st.floats(-0.01, 0.01),
    by=st.floats(-0.01, 0.01),
)
def test_rejects_gyro_bias_on_roll_and_pitch(bx: float, by: float) -> None:
    """A constant bias of up to 0.57 °/s on x/y: the tilt stays near level and the integral
    term learns the bias; pure gyro integration would drift by up to 34° in 60 s."""
    f = AttitudeFilter()
    level = (0.0, 0.0, GRAVITY_M_S2)
    f.update((0.0, 0.0, 0.0), level, DT_S)
    worst = 0.0
    for _ in range(round(60.0 / DT_S)):
        est = f.update((bx, by, 0.0), level, DT_S)
        worst = max(worst, float(tilt_rad(*est.rpy_rad[:2])))
    assert worst < math.radians(0.6)
    assert float(tilt_rad(*est.rpy_rad[:2])) < math.radians(0.05)
    assert est.gyro_bias_rad_s[0] == pytest.approx(bx, abs=1e-3)
    assert est.gyro_bias_rad_s[1] == pytest.approx(by, abs=1e-3)


def test_without_the_accelerometer_the_same_bias_drifts() -> None:
    """Control: kp = ki = 0 (gyro only) drifts by the bias × time."""
    f = AttitudeFilter(AttitudeConfig(kp_per_s=0.0, ki_per_s2=0.0))
    level = (0.0, 0.0, GRAVITY_M_S2)
    f.update((0.0, 0.0, 0.0), level, DT_S)
    est = _run(f, (0.01, 0.0, 0.0), level, 60.0)
    assert est.rpy_rad[0] == pytest.approx(0.6, abs=0.01)


@settings(max_examples=20, deadline=None)
@given(rate=st.floats(-1.0, 1.0), seconds=st.floats(0.5, 5.0))
def test_yaw_is_the_integral_of_the_gyro(rate: float, seconds: float) -> None:
    f = AttitudeFilter()
    level = (0.0, 0.0, GRAVITY_M_S2)
    f.update((0.0, 0.0, 0.0), level, DT_S)
    n = round(seconds / DT_S)
    for _ in range(n):
        est = f.update((0.0, 0.0, rate), level, DT_S)
    expected = math.remainder(rate * n * DT_S, math.tau)
    assert math.remainder(est.rpy_rad[2] - expected, math.tau) == pytest.approx(0.0, abs=1e-6)
    assert est.world_yaw_rate_rad_s == pytest.approx(rate, abs=1e-9)


def test_a_still_robot_learns_its_yaw_bias_a_moving_one_does_not() -> None:
    level = (0.0, 0.0, GRAVITY_M_S2)
    bias = (0.0, 0.0, 0.005)
    still, moving = AttitudeFilter(), AttitudeFilter()
    for f, flag in ((still, True), (moving, False)):
        f.update((0.0, 0.0, 0.0), level, DT_S)
        _run(f, bias, level, 5.0, still=flag)
    assert still.estimate.gyro_bias_rad_s[2] == pytest.approx(0.005, abs=2e-4)
    assert moving.estimate.gyro_bias_rad_s[2] == 0.0  # gravity cannot see a yaw bias
    # A real turn while "still" is not taken for bias (rate above the gate).
    turning = AttitudeFilter()
    turning.update((0.0, 0.0, 0.0), level, DT_S)
    _run(turning, (0.0, 0.0, 0.3), level, 5.0, still=True)
    assert turning.estimate.gyro_bias_rad_s[2] == 0.0


def test_large_accelerations_do_not_tilt_the_estimate() -> None:
    """A 5 m/s² forward push (|a| ≈ 11.0 m/s², beyond twice the trust band) is not read as pitch;
    with the guard off (huge band) the same push tilts the estimate by degrees."""
    pushed = (5.0, 0.0, GRAVITY_M_S2)
    guarded = AttitudeFilter()
    open_ = AttitudeFilter(AttitudeConfig(accel_trust_band_m_s2=100.0))
    for f in (guarded, open_):
        f.update((0.0, 0.0, 0.0), (0.0, 0.0, GRAVITY_M_S2), DT_S)
        _run(f, (0.0, 0.0, 0.0), pushed, 0.5)
    assert abs(guarded.estimate.rpy_rad[1]) < math.radians(0.5)
    assert abs(open_.estimate.rpy_rad[1]) > math.radians(3.0)


@settings(max_examples=20, deadline=None)
@given(ox=st.floats(-0.5, 0.5), oy=st.floats(-0.5, 0.5))
def test_level_calibration_removes_the_accelerometer_offset(ox: float, oy: float) -> None:
    """An offset of up to 50 mg, read standing level after a reset, is taken out; the body
    then tilts by 5° and the estimate follows the true tilt, not tilt + offset. Control:
    without calibration the same offset reads as up to 2.9° of tilt."""
    calibrated = AttitudeFilter()
    raw = AttitudeFilter(AttitudeConfig(calibration_s=0.0))
    roll = math.radians(5.0)
    for f in (calibrated, raw):
        gx, gy, gz = _gravity_in_body(0.0, 0.0)
        _run(f, (0.0, 0.0, 0.0), (gx + ox, gy + oy, gz), 0.5, still=True)
        gx, gy, gz = _gravity_in_body(roll, 0.0)
        _run(f, (0.0, 0.0, 0.0), (gx + ox, gy + oy, gz), 20.0)
    assert calibrated.estimate.rpy_rad[0] == pytest.approx(roll, abs=math.radians(0.05))
    assert calibrated.estimate.rpy_rad[1] == pytest.approx(0.0, abs=math.radians(0.05))
    offset_tilt = math.atan2(math.hypot(ox, oy), GRAVITY_M_S2)
    raw_error = float(tilt_rad(raw.estimate.rpy_rad[0] - roll, raw.estimate.rpy_rad[1]))
    assert raw_error == pytest.approx(offset_tilt, abs=math.radians(0.3))


def test_non_finite_samples_are_skipped_and_bad_dt_refused() -> None:
    est = attitude_step(LEVEL, (math.nan, 0.0, 0.0), (0.0, 0.0, 9.81), DT_S, AttitudeConfig())
    assert est is LEVEL
    with pytest.raises(ValueError, match="dt_s"):
        attitude_step(LEVEL, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81), 0.0, AttitudeConfig())
    with pytest.raises(ConfigError, match="kp_per_s"):
        AttitudeConfig(kp_per_s=-1.0)


def test_walking_straight_the_legs_teach_the_yaw_bias() -> None:
    """Leg odometry says "not turning" (0 rad/s): a 0.3 °/s z bias is learnt within ~3 τ;
    without the legs' rate it is not, and yaw drifts by the bias × time."""
    level = (0.0, 0.0, GRAVITY_M_S2)
    bias = math.radians(0.3)
    aided, unaided = AttitudeFilter(), AttitudeFilter()
    for f in (aided, unaided):
        f.update((0.0, 0.0, 0.0), level, DT_S)
    for _ in range(round(20.0 / DT_S)):
        aided.update((0.0, 0.0, bias), level, DT_S, leg_yaw_rate_rad_s=0.0)
        unaided.update((0.0, 0.0, bias), level, DT_S)
    assert aided.estimate.gyro_bias_rad_s[2] == pytest.approx(bias, rel=0.05)
    assert abs(aided.estimate.rpy_rad[2]) < 0.4 * bias * 20.0
    assert unaided.estimate.rpy_rad[2] == pytest.approx(bias * 20.0, rel=1e-3)
    # An impact (gyro and legs differing by more than the gate) is not taken for bias.
    jolted = AttitudeFilter()
    jolted.update((0.0, 0.0, 0.0), level, DT_S)
    jolted.update((0.0, 0.0, 1.0), level, DT_S, leg_yaw_rate_rad_s=0.0)
    assert jolted.estimate.gyro_bias_rad_s[2] == 0.0


def test_the_calibration_at_rest_takes_the_mean_gyro_as_bias_and_skips_motion() -> None:
    level = (0.0, 0.0, GRAVITY_M_S2)
    bias = (0.004, -0.003, 0.005)
    f = AttitudeFilter()
    rng = np.random.default_rng(0)
    for _ in range(round(0.5 / DT_S) + 1):
        noisy = tuple(b + rng.normal(0.0, 4e-4) for b in bias)
        f.update(noisy, level, DT_S, still=True)
    assert f.estimate.gyro_bias_rad_s == pytest.approx(bias, abs=3e-4)
    # A body that rotates (faster than any bias) during the window is not calibrated on.
    moving = AttitudeFilter()
    for _ in range(round(0.5 / DT_S) + 1):
        moving.update((0.2, 0.0, 0.0), level, DT_S, still=True)
    assert moving.accel_offset_m_s2 == (0.0, 0.0)
    assert abs(moving.estimate.gyro_bias_rad_s[2]) < 1e-9
