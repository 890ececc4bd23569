"""The foot FSRs: curve, divider, ADC, and the plug-in on the standing and lifting robot."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hexapod.sim import FSR_ADC_KEY, create_hardware
from hexapod.sim.fsr import (
    adc_counts,
    counts_to_voltage_v,
    divider_voltage_v,
    fsr_resistance_ohm,
    fsr_voltage_v,
    read_fsr,
)
from robot_core.config import FsrConfig, RobotConfig, config_from_dict
from robot_core.errors import ConfigError
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles
from robot_core.model import Leg

CONFIG = RobotConfig()
FSR = CONFIG.fsr
THRESHOLD = FSR.contact_threshold_v


def test_curve_falls_monotonically_through_the_data_sheet_points() -> None:
    forces = np.geomspace(0.2, 20.0, 200)
    r = fsr_resistance_ohm(forces, FSR)
    assert np.all(np.diff(r) < 0)
    assert fsr_resistance_ohm(0.2, FSR) == pytest.approx(100e3, rel=0.02)
    assert fsr_resistance_ohm(10.0, FSR) == pytest.approx(3e3, rel=0.02)
    # Open below the actuation force, and never above the open resistance.
    assert np.all(fsr_resistance_ohm([0.0, -1.0, 0.1, 0.19], FSR) == FSR.open_ohm)
    assert fsr_resistance_ohm(0.2, FSR) < fsr_resistance_ohm(0.199, FSR)


def test_voltage_rises_with_force_and_respects_the_divider() -> None:
    forces = np.linspace(0.0, 20.0, 401)
    v = fsr_voltage_v(forces, FSR)
    assert np.all(np.diff(v) >= 0) and v[-1] > v[0]
    assert v.max() < FSR.supply_v
    # R_fsr = R_M gives half the supply.
    assert divider_voltage_v(FSR.divider_ohm, FSR) == pytest.approx(FSR.supply_v / 2)


def test_zero_force_reads_below_and_a_standing_foot_well_above_the_threshold() -> None:
    assert fsr_voltage_v(0.0, FSR) < 0.01
    standing = CONFIG.mass.total_kg * 9.81 / 6  # ≈ 2.9 N per foot
    assert fsr_voltage_v(standing, FSR) > 5 * THRESHOLD
    # The threshold sits at the actuation force: 0.2 N already counts as contact.
    assert fsr_voltage_v(FSR.actuation_force_n, FSR) > THRESHOLD


def test_adc_rounds_saturates_and_round_trips() -> None:
    full = FSR.adc_max_counts
    assert full == 4095
    counts = adc_counts([-0.5, 0.0, 0.9, 1.8, 5.0], FSR)
    assert counts.tolist() == [0, 0, 2048, full, full]
    lsb = FSR.adc_reference_v / full
    v = np.array([0.1234, 0.9, 1.5])
    assert np.abs(counts_to_voltage_v(adc_counts(v, FSR), FSR) - v).max() <= lsb / 2 + 1e-12


def test_noise_is_gaussian_and_seeded() -> None:
    forces = np.full(20_000, 3.0)
    clean = fsr_voltage_v(3.0, FSR)
    a, _ = read_fsr(forces, FSR, np.random.default_rng(5))
    b, _ = read_fsr(forces, FSR, np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert abs(a.mean() - clean) < 2e-4
    assert a.std() == pytest.approx(FSR.noise_v, rel=0.05)
    quiet, _ = read_fsr(forces[:3], FSR, None)
    assert np.ptp(quiet) == 0.0


def test_config_is_validated_and_loadable() -> None:
    with pytest.raises(ConfigError):
        FsrConfig(legs=("RF", "XX"))
    with pytest.raises(ConfigError):
        FsrConfig(legs=("RF", "RF"))
    with pytest.raises(ConfigError):
        FsrConfig(contact_threshold_v=2.0)
    with pytest.raises(ConfigError):
        FsrConfig(divider_ohm=0.0)
    cfg = config_from_dict({"fsr": {"legs": ["RF", "LF"], "noise_v": 0}})
    assert cfg.fsr.legs == ("RF", "LF") and cfg.fsr.noise_v == 0.0


def test_plugin_reads_standing_feet_high_and_a_lifted_foot_low() -> None:
    q = standing_joint_angles(CONFIG)
    lifted = q.copy()
    lifted[3 * Leg.RM + 1] += 0.5  # RM femur up: the middle right foot leaves the floor
    with create_hardware(CONFIG, camera=False, seed=0) as sim:
        assert sim.info.has_foot_sensors
        frame = sim.reset(q, seed=0)
        v, counts = frame.fsr_voltage_v, frame.extras[FSR_ADC_KEY]
        assert v.shape == (6,) and counts.shape == (6,) and counts.dtype == np.int64
        assert np.all(v > 0.8), v  # ≈ 0.95 V at ≈ 2.9 N
        np.testing.assert_allclose(v, counts * FSR.adc_reference_v / FSR.adc_max_counts)
        for _ in range(20):
            frame = sim.step(JointCommand(0.0, lifted))
        v = frame.fsr_voltage_v
        assert frame.foot_force_n[Leg.RM] == 0.0
        assert v[Leg.RM] < THRESHOLD / 5, v
        others = np.delete(v, Leg.RM)
        assert np.all(others > 5 * THRESHOLD), v


def test_only_fitted_feet_read_and_noise_follows_the_seed() -> None:
    config = dataclasses.replace(CONFIG, fsr=FsrConfig(legs=("RF", "LF")))
    q = standing_joint_angles(config)

    def run(seed: int) -> list[np.ndarray]:
        with create_hardware(config, camera=False) as sim:
            frames = [sim.reset(q, seed=seed)]
            frames += [sim.step(JointCommand(0.0, q)) for _ in range(5)]
            return [f.extras[FSR_ADC_KEY] for f in frames]

    a, b, c = run(3), run(3), run(4)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))
    fitted = a[0][[Leg.RF, Leg.LF]]
    assert np.all(fitted > 1000)
    assert np.all(np.delete(a[0], [Leg.RF, Leg.LF]) == -1)
    with create_hardware(config, camera=False, fsr=False) as sim:
        assert sim.reset(q).fsr_voltage_v is None


def test_a_push_on_the_side_of_a_foot_presses_no_sole_sensor() -> None:
    """The FSR sits under the sole: it feels contacts on the sole, along the foot's axis. A foot
    pressed sideways against a wall (a probing foot against a table's edge) carries a real
    normal force, which the sensor must not read as ground. Control: the same force read in
    full, as the FSR did before, is well above the contact threshold."""
    from hexapod.sim import Box
    from hexapod.sim.sensors import FOOT_SOLE_FORCE_KEY
    from robot_core.kinematics import BodyKinematics

    q = standing_joint_angles(CONFIG)
    kin = BodyKinematics(CONFIG)
    feet = kin.fk(q)
    lifted = feet.copy()
    lifted[Leg.RM, 2] += 0.03  # RM in the air, 3 cm up
    with create_hardware(CONFIG, camera=False, seed=0) as sim:
        frame = sim.reset(q, seed=0)
        sole = frame.extras[FOOT_SOLE_FORCE_KEY]
        # Standing: the sole feels most of each foot's force (the tibia leans a little).
        assert np.all(sole > 0.8 * frame.foot_force_n) and np.all(sole <= frame.foot_force_n)
        for _ in range(20):
            frame = sim.step(JointCommand(0.0, kin.ik(lifted)))
        foot = sim.foot_positions_m()[Leg.RM]
        radius = CONFIG.sim.foot_radius_m
        # A wall just outside the lifted foot (RM's outside is −y), then the foot pushed into it.
        face_y = foot[1] - radius - 0.002
        sim.world.add_box(Box("wall", (foot[0], face_y - 0.05, 0.1), (0.2, 0.1, 0.2)))
        pushed = lifted.copy()
        pushed[Leg.RM, 1] -= 0.012
        for _ in range(20):
            frame = sim.step(JointCommand(0.0, kin.ik(pushed)))
        force = float(frame.foot_force_n[Leg.RM])
        assert force > 1.0, force  # the wall pushes on the foot
        assert frame.extras[FOOT_SOLE_FORCE_KEY][Leg.RM] < 0.05 * force
        assert frame.fsr_voltage_v[Leg.RM] < THRESHOLD / 5, frame.fsr_voltage_v
        assert float(fsr_voltage_v(force, FSR)) > 2 * THRESHOLD  # read in full: "ground"
