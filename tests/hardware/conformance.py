"""The conformance checks every ``Hardware`` backend must pass (fake, sim, a real driver).

Each check takes a factory that builds a fresh backend and the config it was built with; a
check closes what it opens. ``CHECKS`` lists them for parametrized tests.

The sensor checks read the frames through robot-core's own readers (``depth_of``,
``fsr_voltages``, the attitude filter's inputs), so a backend passes only if robot-core gets
its readings: a driver that puts its depth image anywhere but ``SensorFrame.depth`` fails.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from robot_core.config import RobotConfig
from robot_core.contact import fsr_voltages
from robot_core.hardware import DepthImage, Hardware, JointCommand, SensorFrame
from robot_core.kinematics import BodyKinematics, BodyPosture, standing_joint_angles
from robot_core.model import LEG_NAMES
from robot_core.runtime.world_model import depth_of

Factory = Callable[[], Hardware]

CONTRACT_FIELDS = frozenset(f.name for f in dataclasses.fields(SensorFrame)) - {"extras"}
"""The typed readings; an extras key shadowing one (or its old ``depth_m`` spelling) means a
backend put a contract reading where robot-core does not look."""
SHADOW_KEYS = CONTRACT_FIELDS | {"depth_m", "depth_stamp_s", "depth_image"}

TRACK_STEPS = 20
"""Control periods (0.5 s at 40 Hz) a backend gets to reach a small posture change."""
TRACK_TOLERANCE_RAD = 0.02
HOLD_STEPS = 40


def _check_frame(frame: SensorFrame) -> None:
    assert frame.joint_positions_rad.shape == (18,)
    assert frame.joint_velocities_rad_s.shape == (18,)
    assert frame.foot_force_n.shape == (6,)
    for array in (frame.joint_positions_rad, frame.joint_velocities_rad_s, frame.foot_force_n):
        assert np.all(np.isfinite(array))
    assert np.all(frame.foot_force_n >= 0.0)
    values = (*frame.imu.angular_velocity_rad_s, *frame.imu.linear_acceleration_m_s2)
    assert len(values) == 6 and all(math.isfinite(v) for v in values)
    assert not hasattr(frame.imu, "quaternion_xyzw"), "the IMU gives rates and forces only"
    assert math.isfinite(frame.stamp_s)
    shadowed = SHADOW_KEYS & set(frame.extras)
    assert not shadowed, f"contract readings in extras, where robot-core never looks: {shadowed}"


def _posed(config: RobotConfig) -> np.ndarray:
    """A small posture change from standing: body 1.5 cm lower and rolled 3°."""
    kin = BodyKinematics(config)
    return kin.ik(kin.neutral_feet, BodyPosture(roll_rad=math.radians(3.0), dz_m=-0.015))


def check_info(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    try:
        assert isinstance(hw, Hardware)
        assert hw.info.name
        assert math.isclose(hw.info.control_period_s, config.gait.period_s)
    finally:
        hw.close()


def check_reset_frame(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    try:
        q = standing_joint_angles(config)
        frame = hw.reset(q, seed=0)
        _check_frame(frame)
        assert frame.stamp_s == 0.0
        assert np.allclose(frame.joint_positions_rad, q, atol=0.02)
        assert math.isclose(sum(frame.foot_force_n), config.mass.total_kg * 9.81, rel_tol=0.1)
        assert frame.imu.linear_acceleration_m_s2[2] > 9.0
    finally:
        hw.close()


def check_stamp_advances_one_period(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    try:
        q = standing_joint_angles(config)
        previous = hw.reset(q, seed=0).stamp_s
        for k in range(10):
            frame = hw.step(JointCommand(k * config.gait.period_s, q))
            _check_frame(frame)
            assert abs(frame.stamp_s - previous - config.gait.period_s) < 1e-9
            previous = frame.stamp_s
        assert hw.reset(q, seed=0).stamp_s == 0.0
    finally:
        hw.close()


def check_tracks_and_holds(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    try:
        hw.reset(standing_joint_angles(config), seed=0)
        target = _posed(config)
        for _ in range(TRACK_STEPS):
            frame = hw.step(JointCommand(0.0, target))
        assert np.abs(frame.joint_positions_rad - target).max() < TRACK_TOLERANCE_RAD
        for _ in range(HOLD_STEPS):
            frame = hw.step(JointCommand(0.0, target))
            assert np.abs(frame.joint_positions_rad - target).max() < TRACK_TOLERANCE_RAD
        assert np.abs(frame.joint_velocities_rad_s).max() < 0.05
    finally:
        hw.close()


def check_rejects_bad_commands(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    try:
        q = standing_joint_angles(config)
        hw.reset(q, seed=0)
        for bad in (np.zeros(17), np.full(18, np.nan), np.full(18, 3.0)):
            try:
                hw.step(JointCommand(0.0, bad))
            except ValueError:
                continue
            raise AssertionError(f"accepted the command {bad}")
    finally:
        hw.close()


def check_close_idempotent(factory: Factory, config: RobotConfig) -> None:
    hw = factory()
    hw.close()
    hw.close()
    try:
        hw.step(JointCommand(0.0, standing_joint_angles(config)))
    except RuntimeError:
        return
    raise AssertionError("step after close did not raise")


def check_deterministic(factory: Factory, config: RobotConfig) -> None:
    def run(hw: Hardware) -> list[SensorFrame]:
        frames = [hw.reset(standing_joint_angles(config), seed=7)]
        target = _posed(config)
        frames += [hw.step(JointCommand(0.0, target)) for _ in range(15)]
        return frames

    a, b = factory(), factory()
    try:
        runs = (run(a), run(b), run(a))
    finally:
        a.close()
        b.close()
    for other in runs[1:]:
        for fa, fb in zip(runs[0], other, strict=True):
            assert fa.stamp_s == fb.stamp_s
            assert np.array_equal(fa.joint_positions_rad, fb.joint_positions_rad)
            assert np.array_equal(fa.joint_velocities_rad_s, fb.joint_velocities_rad_s)
            assert np.array_equal(fa.foot_force_n, fb.foot_force_n)
            assert fa.imu == fb.imu
            assert (fa.depth is None) == (fb.depth is None)
            if fa.depth is not None and fb.depth is not None:
                assert fa.depth.stamp_s == fb.depth.stamp_s
                assert np.array_equal(fa.depth.depth_m, fb.depth.depth_m)
            if fa.fsr_voltage_v is not None or fb.fsr_voltage_v is not None:
                assert np.array_equal(fa.fsr_voltage_v, fb.fsr_voltage_v, equal_nan=True)
            assert fa.ground_truth == fb.ground_truth
            assert sorted(fa.extras) == sorted(fb.extras)
            for key, value in fa.extras.items():
                if isinstance(value, np.ndarray):
                    assert np.array_equal(value, fb.extras[key], equal_nan=True), key


def check_sensor_contract(factory: Factory, config: RobotConfig) -> None:
    """The optional sensors, read as robot-core reads them: FSR voltages per foot in every
    frame of a backend with ``info.has_fsr`` (standing feet above the contact threshold, NaN
    for a foot without a sensor), and depth images at the camera rate for one with
    ``info.has_depth_camera`` — and neither for a backend that does not claim them."""
    hw = factory()
    try:
        q = standing_joint_angles(config)
        frames = [hw.reset(q, seed=0)]
        frames += [hw.step(JointCommand(0.0, q)) for _ in range(8)]
        fitted = np.array([leg in config.fsr.legs for leg in LEG_NAMES])
        for frame in frames:
            volts = fsr_voltages(frame)
            if not hw.info.has_fsr:
                assert volts is None, "FSR voltages from a backend that says it has no FSRs"
                continue
            assert volts is not None, "a backend with FSRs sent a frame without fsr_voltage_v"
            assert np.all(volts[fitted] > config.fsr.contact_threshold_v)
            assert np.all(np.isnan(volts[~fitted]))
        depth_frames = [f for f in frames if depth_of(f) is not None]
        if not hw.info.has_depth_camera:
            assert not depth_frames, "depth images from a backend without a depth camera"
            return
        assert depth_frames, "a depth camera delivered no SensorFrame.depth in 0.2 s"
        assert frames[0].depth is not None, "the reset frame carries no depth image"
        for frame in depth_frames:
            assert isinstance(frame.depth, DepthImage)
            depth = frame.depth.depth_m
            assert isinstance(depth, np.ndarray) and depth.ndim == 2
            assert depth.dtype == np.float32 and np.all(np.isfinite(depth)) and depth.min() >= 0
            assert depth.size > 0
            stamp = frame.depth.stamp_s
            assert isinstance(stamp, float) and stamp <= frame.stamp_s + 1e-9
    finally:
        hw.close()


CHECKS: tuple[Callable[[Factory, RobotConfig], None], ...] = (
    check_info,
    check_reset_frame,
    check_stamp_advances_one_period,
    check_tracks_and_holds,
    check_rejects_bad_commands,
    check_close_idempotent,
    check_deterministic,
    check_sensor_contract,
)
