"""``hexapod servos …`` against the emulated bus, through the CLI."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from hexapod.cli import main
from hexapod.drivers.dynamixel.calibration import load_calibration
from hexapod.drivers.emulator import PtyBus
from robot_core.kinematics import standing_joint_angles
from tests.drivers.conftest import CALIBRATION, CONFIG, Rig

# Phoenix's habit: LF coxa renumbered from 1 to 19, so ID 1 only ever means "a reset servo".
PHOENIX = dataclasses.replace(
    CALIBRATION,
    servos=tuple(
        dataclasses.replace(s, servo_id=19) if s.servo_id == 1 else s for s in CALIBRATION.servos
    ),
)


def robot_toml(tmp_path: Path, calibration=PHOENIX) -> str:
    cal = tmp_path / "calibration.toml"
    cal.write_text(calibration.to_toml())
    path = tmp_path / "robot.toml"
    path.write_text(f'[dynamixel]\ncalibration_path = "{cal}"\npacket_timeout_ms = 50.0\n')
    return str(path)


def servos(bus: PtyBus, config: str, *args: str) -> int:
    return main(["servos", "--config", config, "--port", bus.port_path, *args])


def test_scan_finds_all_and_names_a_browned_out_servo(
    rig: Rig, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = robot_toml(tmp_path)
    bus = rig.bus_of(PHOENIX)
    assert servos(bus, config, "scan", "--max-id", "30") == 0
    out = capsys.readouterr().out
    assert "18 servo(s) answered" in out and "MISSING" not in out
    with bus.lock:  # RM coxa (14) browns out and comes back as the factory ID 1
        reset = bus.servos.pop(14)
        reset.table[3] = 1
        bus.servos[1] = reset
    assert servos(bus, config, "scan", "--max-id", "30") == 1
    out = capsys.readouterr().out
    assert "MISSING ID 14 (RM_coxa)" in out and "UNEXPECTED ID 1" in out
    assert "browned-out servo that was 14 (RM_coxa)" in out
    assert "hexapod servos set-id 1 14" in out
    assert servos(bus, config, "set-id", "1", "14") == 0
    assert servos(bus, config, "scan", "--max-id", "30") == 0
    assert "MISSING" not in capsys.readouterr().out


def test_set_id_refuses_a_taken_id(rig: Rig, tmp_path: Path, capsys) -> None:
    bus = rig.bus_of(PHOENIX)
    assert servos(bus, robot_toml(tmp_path), "set-id", "2", "4") == 2
    assert "ID 4 is taken" in capsys.readouterr().err


def test_center_sends_every_servo_to_512(rig: Rig, tmp_path: Path) -> None:
    bus = rig.bus_of(PHOENIX, standing_joint_angles(CONFIG))
    assert any(s.word(30) != 512 for s in bus.servos.values())
    assert servos(bus, robot_toml(tmp_path), "center") == 0
    assert all(s.word(30) == 512 and s.torque_enabled for s in bus.servos.values())


def test_calibrate_takes_the_held_pose_as_zero(rig: Rig, tmp_path: Path) -> None:
    bus = rig.bus_of(PHOENIX)
    with bus.lock:
        bus.servo(2).position = 530  # RF coxa horn mounted 18 ticks off
        bus.servo(18).position = 500
    out = tmp_path / "new.toml"
    assert servos(bus, robot_toml(tmp_path), "calibrate", "--out", str(out)) == 0
    new = load_calibration(out, CONFIG.leg)
    offsets = {s.servo_id: s.offset_ticks for s in new.servos}
    assert offsets[2] == 18 and offsets[18] == -12 and offsets[4] == 0
    assert new.ids == PHOENIX.ids
    assert not any(s.torque_enabled for s in bus.servos.values())


def test_monitor_prints_a_table(rig: Rig, tmp_path: Path, capsys) -> None:
    bus = rig.bus_of(PHOENIX)
    with bus.lock:
        bus.servo(16).set_temperature(72)
    assert servos(bus, robot_toml(tmp_path), "monitor", "--count", "1") == 0
    rows = capsys.readouterr().out.splitlines()
    assert len(rows) == 19
    rm_femur = next(r for r in rows if r.startswith("RM_femur"))
    assert " 11.1 " in rm_femur and " 72 " in rm_femur and "overheating" in rm_femur


def test_a_missing_port_is_a_clear_error(tmp_path: Path, capsys) -> None:
    code = main(["servos", "--port", str(tmp_path / "ttyNONE"), "scan"])
    assert code == 2 and "cannot open the servo bus" in capsys.readouterr().err


def test_the_emulator_honours_the_return_delay(rig: Rig) -> None:
    import time

    from hexapod.drivers.dynamixel.bus import ServoBus

    bus = rig.bus_of(PHOENIX)
    port = ServoBus(bus.port_path, 1_000_000, 50.0)
    try:
        fastest = {}
        for delay_us in (0, 508):  # register 5 in 2 µs units: 0 and the maximum 254
            with bus.lock:
                bus.servo(2).table[5] = delay_us // 2
            times = []
            for _ in range(20):
                start = time.perf_counter()
                assert port.read(2, 36, 2).ok
                times.append(time.perf_counter() - start)
            fastest[delay_us] = min(times)
        assert fastest[508] >= 508e-6 > fastest[0]
    finally:
        port.close()


def test_the_emulator_flags_a_request_with_a_bad_checksum(rig: Rig) -> None:
    import os
    import select

    from hexapod.drivers.dynamixel.control_table import ErrorBit, packet

    bus = rig.bus_of(PHOENIX)
    fd = os.open(bus.port_path, os.O_RDWR | os.O_NOCTTY)
    try:
        good = packet(2, 0x01)
        for request, expected_error in ((good, 0), (good[:-1] + bytes([good[-1] ^ 1]), 0x10)):
            os.write(fd, request)
            reply = b""
            while len(reply) < 6 and select.select([fd], [], [], 2.0)[0]:
                reply += os.read(fd, 64)
            assert reply == packet(2, expected_error), reply
        assert ErrorBit(0x10) is ErrorBit.CHECKSUM
    finally:
        os.close(fd)
