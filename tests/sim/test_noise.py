"""Imperfect sensors by default, exact ones behind ``ideal_sensors``: the statistics of each
simulated imperfection match its configured figure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexapod.sim import create_hardware
from hexapod.sim.fsr import FsrSensor, read_fsr
from hexapod.sim.imu import ImuNoise, white_sigma
from hexapod.sim.sensors import FOOT_SOLE_FORCE_KEY
from hexapod.sim.servo import SPEED_UNIT_RAD_S, ServoModel
from robot_core.config import RobotConfig, SensorNoiseConfig, with_ideal_sensors
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles
from robot_core.perception import CameraConfig

CONFIG = RobotConfig()
IDEAL = with_ideal_sensors(CONFIG)
NOISE = CONFIG.sim.noise
PERIOD_S = CONFIG.gait.period_s
Q = standing_joint_angles(CONFIG)
SMALL = CameraConfig(width_px=80, height_px=60)


def test_defaults_are_the_datasheet_figures() -> None:
    assert not CONFIG.sim.ideal_sensors
    assert math.degrees(NOISE.gyro_noise_density_rad_s_rthz) == pytest.approx(0.005)
    assert NOISE.accel_noise_density_m_s2_rthz == pytest.approx(400e-6 * 9.81)
    assert math.degrees(NOISE.servo_tick_rad) * 1024 == pytest.approx(300.0)
    assert NOISE.depth_noise_coeff_per_m * 1.0**2 == pytest.approx(0.0015)


def test_imu_white_noise_matches_the_density() -> None:
    """Zero input, no bias: σ per 40 Hz reading = density · √(1 / 2T), within 3 %."""
    cfg = SensorNoiseConfig(
        gyro_bias_rad_s=0.0,
        gyro_bias_walk_rad_s_rts=0.0,
        accel_bias_m_s2=0.0,
        accel_bias_walk_m_s2_rts=0.0,
    )
    imu = ImuNoise(cfg, PERIOD_S)
    imu.reset(np.random.default_rng(1))
    zero = np.zeros(3)
    samples = np.array([np.concatenate(imu.apply(zero, zero)) for _ in range(20_000)])
    gyro_sigma = white_sigma(cfg.gyro_noise_density_rad_s_rthz, PERIOD_S)
    accel_sigma = white_sigma(cfg.accel_noise_density_m_s2_rthz, PERIOD_S)
    np.testing.assert_allclose(samples[:, :3].std(axis=0), gyro_sigma, rtol=0.03)
    np.testing.assert_allclose(samples[:, 3:].std(axis=0), accel_sigma, rtol=0.03)
    assert math.degrees(gyro_sigma) == pytest.approx(0.0224, abs=5e-4)  # °/s at 40 Hz


def test_imu_turn_on_bias_and_its_random_walk() -> None:
    biases = []
    for seed in range(400):
        imu = ImuNoise(NOISE, PERIOD_S)
        imu.reset(np.random.default_rng(seed))
        biases.append(np.concatenate([imu.gyro_bias_rad_s, imu.accel_bias_m_s2]))
    b = np.array(biases)
    np.testing.assert_allclose(b[:, :3].std(axis=0), NOISE.gyro_bias_rad_s, rtol=0.15)
    np.testing.assert_allclose(b[:, 3:].std(axis=0), NOISE.accel_bias_m_s2, rtol=0.15)
    # Random walk: after t seconds the bias has moved by σ_walk · √t (over 200 parts, 100 s).
    imus = [ImuNoise(NOISE, PERIOD_S) for _ in range(200)]
    for k, imu in enumerate(imus):
        imu.reset(np.random.default_rng(10_000 + k))
    start = np.array([imu.gyro_bias_rad_s for imu in imus])
    zero = np.zeros(3)
    for _ in range(round(100.0 / PERIOD_S)):
        for imu in imus:
            imu.apply(zero, zero)
    moved = np.array([imu.gyro_bias_rad_s for imu in imus]) - start
    expected = NOISE.gyro_bias_walk_rad_s_rts * math.sqrt(100.0)
    assert moved.std() == pytest.approx(expected, rel=0.15)


def _standing_gyro(config: RobotConfig, seed: int) -> np.ndarray:
    with create_hardware(config, camera=False, seed=seed) as sim:
        sim.reset(Q, seed=seed)
        return np.array(
            [sim.step(JointCommand(0.0, Q)).imu.angular_velocity_rad_s for _ in range(200)]
        )


def test_default_sim_gyro_is_noisy_and_biased_the_ideal_one_exact() -> None:
    noisy, ideal = _standing_gyro(CONFIG, 3), _standing_gyro(IDEAL, 3)
    sigma = white_sigma(NOISE.gyro_noise_density_rad_s_rthz, PERIOD_S)
    assert np.abs(ideal).max() < 0.2 * sigma  # the standing body hardly moves
    np.testing.assert_allclose(noisy.std(axis=0), sigma, rtol=0.25)
    bias = noisy.mean(axis=0)
    assert np.abs(bias).max() > 3 * sigma / math.sqrt(200)  # a turn-on bias is there
    assert np.abs(bias).max() < 4 * NOISE.gyro_bias_rad_s


def test_servo_readback_is_quantised_and_small_goal_changes_are_ignored() -> None:
    tick = NOISE.servo_tick_rad
    servo = ServoModel(NOISE)
    start = servo.reset(np.full(18, 0.1))
    np.testing.assert_allclose(start / tick, np.rint(start / tick), atol=1e-9)
    nudged = servo.goal(start + NOISE.servo_deadband_ticks * tick)
    np.testing.assert_array_equal(nudged, start)  # within the deadband: no move
    moved = servo.goal(start + (NOISE.servo_deadband_ticks + 1) * tick)
    np.testing.assert_allclose(moved - start, (NOISE.servo_deadband_ticks + 1) * tick)
    q, dq = servo.read(np.full(18, 0.1234567), np.full(18, 0.0503))
    np.testing.assert_allclose(q / tick, np.rint(q / tick), atol=1e-9)
    np.testing.assert_allclose(dq / SPEED_UNIT_RAD_S, np.rint(dq / SPEED_UNIT_RAD_S), atol=1e-9)
    exact = ServoModel(None)
    assert exact.goal(np.full(18, 0.1234567))[0] == 0.1234567


def test_sim_joint_readback_in_ticks_by_default_exact_when_ideal() -> None:
    tick = NOISE.servo_tick_rad
    with create_hardware(CONFIG, camera=False, seed=0) as sim:
        q = sim.reset(Q, seed=0).joint_positions_rad
        np.testing.assert_allclose(q / tick, np.rint(q / tick), atol=1e-9)
    with create_hardware(IDEAL, camera=False, seed=0) as sim:
        q = sim.reset(Q, seed=0).joint_positions_rad
        assert np.abs(q / tick - np.rint(q / tick)).max() > 0.05


def test_fsr_parts_spread_and_noise_by_default_exact_when_ideal() -> None:
    class _Sim:  # what FsrSensor.reset needs of the simulator
        def __init__(self, seed: int) -> None:
            self.rng = np.random.default_rng(seed)

    gains = []
    for seed in range(300):
        sensor = FsrSensor(CONFIG.fsr, NOISE.fsr_gain_spread)
        sensor.reset(_Sim(seed))  # type: ignore[arg-type]
        gains.append(sensor.gains)
    assert np.std(gains) == pytest.approx(NOISE.fsr_gain_spread, rel=0.1)
    # The sensor reads the force under the sole (sim.sensors.FOOT_SOLE_FORCE_KEY).
    with create_hardware(IDEAL, camera=False, seed=0) as sim:
        frame = sim.reset(Q, seed=0)
        exact, _ = read_fsr(frame.extras[FOOT_SOLE_FORCE_KEY], CONFIG.fsr, None)
        np.testing.assert_array_equal(frame.fsr_voltage_v, exact)
    with create_hardware(CONFIG, camera=False, seed=0) as sim:
        frame = sim.reset(Q, seed=0)
        exact, _ = read_fsr(frame.extras[FOOT_SOLE_FORCE_KEY], CONFIG.fsr, None)
        assert not np.array_equal(frame.fsr_voltage_v, exact)


def _depth_pair(seed: int) -> tuple[np.ndarray, np.ndarray]:
    frames = []
    for config in (CONFIG, IDEAL):
        with create_hardware(config, scene="room", camera_config=SMALL, seed=seed) as sim:
            frames.append(sim.reset(Q, seed=seed).depth.depth_m.astype(np.float64))
    return frames[0], frames[1]


def test_depth_noise_grows_with_range_squared_and_grazing_returns_drop() -> None:
    noisy, ideal = _depth_pair(0)
    both = (noisy > 0) & (ideal > 0)
    z, err = ideal[both], (noisy - ideal)[both]
    # Normalised by the configured σ(z) = k z², the error is unit Gaussian.
    normalised = err / (NOISE.depth_noise_coeff_per_m * z**2)
    assert normalised.size > 1000
    assert normalised.std() == pytest.approx(1.0, rel=0.15)
    assert abs(normalised.mean()) < 0.1
    dropped = (ideal > 0) & (noisy == 0)
    assert dropped.sum() > 0.02 * (ideal > 0).sum()  # grazing floor returns lost
    noisy_again, ideal_again = _depth_pair(0)
    np.testing.assert_array_equal(ideal, ideal_again)  # exact and repeatable
    np.testing.assert_array_equal(noisy, noisy_again)  # the noise is the seed's
    assert not np.array_equal(noisy, _depth_pair(1)[0])


def test_the_switch_and_the_numbers_come_from_the_config_file_and_are_checked() -> None:
    from robot_core.config import config_from_dict
    from robot_core.errors import ConfigError

    cfg = config_from_dict({"sim": {"ideal_sensors": True, "noise": {"servo_deadband_ticks": 2}}})
    assert cfg.sim.ideal_sensors and cfg.sim.noise.servo_deadband_ticks == 2
    with pytest.raises(ConfigError, match="gyro_bias_rad_s"):
        config_from_dict({"sim": {"noise": {"gyro_bias_rad_s": -1.0}}})
    with pytest.raises(ConfigError, match="depth_grazing_dropout_deg"):
        SensorNoiseConfig(depth_grazing_dropout_deg=(85.0, 80.0))
    with pytest.raises(ValueError, match="gain_spread"):
        FsrSensor(CONFIG.fsr, gain_spread=0.7)
