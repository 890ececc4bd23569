"""The driver's pure parts: units, calibration, the read schedule, fault latching, packets."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexapod.drivers.dynamixel.bus import Comm, Reply
from hexapod.drivers.dynamixel.calibration import Calibration, load_calibration, stock_calibration
from hexapod.drivers.dynamixel.control_table import (
    ErrorBit,
    baud_register,
    checksum,
    faults_of,
    packet,
)
from hexapod.drivers.dynamixel.faults import FaultTracker
from hexapod.drivers.dynamixel.schedule import RoundRobin
from hexapod.drivers.dynamixel.units import RAD_PER_TICK, Telemetry, signed_magnitude, speed_units
from robot_core.config import LegGeometry
from robot_core.errors import ConfigError
from robot_core.hardware import FaultKind

LEG = LegGeometry()


def test_speed_is_never_the_full_speed_zero() -> None:
    assert speed_units(0.0) == 1
    assert speed_units(1e-6) == 1
    assert speed_units(100.0) == 1023
    assert speed_units(0.111 * 2 * math.pi / 60 * 300) == 300
    with pytest.raises(ValueError):
        speed_units(float("nan"))


def test_signed_values_and_telemetry() -> None:
    assert signed_magnitude(0x400 | 100) == -100 and signed_magnitude(100) == 100
    t = Telemetry.decode([0x00, 0x02, 0x0A, 0x04, 0xFF, 0x03, 111, 40])
    assert t.position_ticks == 512 and t.speed_units == -10
    assert t.load_fraction == pytest.approx(1.0) and t.voltage_v == 11.1 and t.temperature_c == 40


@given(st.lists(st.floats(-1.7, 1.7), min_size=18, max_size=18))
def test_ticks_round_trip_within_half_a_tick(q: list[float]) -> None:
    cal = stock_calibration(LegGeometry(tibia_limits_rad=(-1.8, 1.8)))
    back = cal.to_rad(cal.to_ticks(np.array(q)))
    assert np.abs(back - np.array(q)).max() <= RAD_PER_TICK / 2 + 1e-12


def test_offset_and_direction() -> None:
    cal = stock_calibration(LEG)
    servos = list(cal.servos)
    servos[0] = dataclasses.replace(servos[0], offset_ticks=10, direction=-1)
    cal = Calibration(tuple(servos))
    q = np.zeros(18)
    q[0] = 10 * RAD_PER_TICK
    assert cal.to_ticks(q)[0] == 512 + 10 - 10
    assert cal.to_rad([522] + [512] * 17)[0] == 0.0


def test_calibration_toml_round_trip(tmp_path) -> None:
    cal = stock_calibration(LEG)
    path = tmp_path / "cal.toml"
    path.write_text(cal.to_toml())
    loaded = load_calibration(path, LEG)
    assert loaded.ids == cal.ids
    assert all(
        abs(a.max_rad - b.max_rad) < 1e-4 for a, b in zip(loaded.servos, cal.servos, strict=True)
    )


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace("id = 4\n", "id = 2\n", 1), r"servo id\(s\) \[2\] used by more"),
        (lambda t: t.replace("direction = 1", "direction = 2", 1), "direction must be 1 or -1"),
        (lambda t: t.replace('joint = "RF_coxa"', 'joint = "RF_hip"', 1), "unknown joint"),
        (lambda t: t.replace("offset_ticks = 0", "offset_ticks = 400", 1), "outside the servo's"),
        (
            lambda t: t.replace('[[servo]]\njoint = "LR_tibia"', '[[nope]]\njoint = "LR_tibia"'),
            "unknown key",
        ),
    ],
)
def test_bad_calibration_is_refused_by_name(tmp_path, edit, message) -> None:
    path = tmp_path / "cal.toml"
    path.write_text(edit(stock_calibration(LEG).to_toml()))
    with pytest.raises(ConfigError, match=message):
        load_calibration(path, LEG)


def test_limits_are_checked_by_joint() -> None:
    cal = stock_calibration(LEG)
    q = np.zeros(18)
    q[7] = 1.5  # RR femur: within its ±100°
    q[8] = 1.3  # RR tibia: beyond its +67°
    with pytest.raises(ValueError, match="RR_tibia"):
        cal.check_limits(q)


def test_round_robin_covers_all_and_puts_failing_first() -> None:
    rr = RoundRobin(18, 3)
    seen = [i for _ in range(6) for i in rr.batch(lambda i: False)]
    assert sorted(seen) == list(range(18))
    batch = rr.batch(lambda i: i == 11)
    assert batch[0] == 11 and len(set(batch)) == 3
    with pytest.raises(ValueError):
        RoundRobin(18, 0)


def test_faults_latch_from_error_bits_and_repeated_failures() -> None:
    tracker = FaultTracker(tuple(range(1, 19)), max_failures=3)
    assert tracker.record(0, Reply(Comm.OK, int(ErrorBit.OVERHEATING | ErrorBit.OVERLOAD)))
    kinds = {f.kind for f in tracker.faults}
    assert kinds == {FaultKind.OVERHEATING, FaultKind.OVERLOAD}
    tracker.record(0, Reply(Comm.OK, 0))
    assert {f.kind for f in tracker.faults} == kinds  # latched
    for _ in range(2):
        tracker.record(5, Reply(Comm.TIMEOUT))
    tracker.record(5, Reply(Comm.OK))
    tracker.record(5, Reply(Comm.CORRUPT))
    assert not any(f.joint == 5 for f in tracker.faults)  # never 3 in a row
    for _ in range(2):
        tracker.record(5, Reply(Comm.CORRUPT))
    assert any(f.joint == 5 and f.kind is FaultKind.CORRUPT_REPLY for f in tracker.faults)
    assert tracker.faults[0].describe() == "servo 1 (RF_coxa): overheating"
    tracker.clear()
    assert tracker.faults == ()


def test_packets_and_bits() -> None:
    assert packet(1, 0x01) == bytes([0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB])  # the e-manual's ping
    assert checksum(bytes([1, 2, 1])) == 0xFB
    assert faults_of(0b0100001) == (FaultKind.INPUT_VOLTAGE, FaultKind.OVERLOAD)
    assert baud_register(1_000_000) == 1 and baud_register(115_200) == 16
    with pytest.raises(ValueError):
        baud_register(300)


def test_the_backend_is_registered() -> None:
    from robot_core.hardware import available_backends

    assert "dynamixel" in available_backends()


def test_the_config_example_in_the_docs_loads(tmp_path) -> None:
    from pathlib import Path

    from robot_core.config import load_config

    text = (Path(__file__).parents[2] / "docs" / "hardware.md").read_text()
    example = text.split("```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "robot.toml").write_text(example)
    config = load_config(tmp_path / "robot.toml")
    assert config.dynamixel.fsr_adc_channels == (0, 1, 2, 3, 4, 5)
    assert config.battery.low_v == 10.0 and not config.safety.torque_off_on_estop
