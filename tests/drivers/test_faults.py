"""Fault injection on the emulated bus, one test per fault: each ends with the robot stopped
(e-stop latched, no motion) and the fault named in the state; nothing crashes."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

import numpy as np
import pytest

from hexapod.drivers.emulator import EmulatedAx12
from robot_core.errors import HardwareError, InvalidCommand
from robot_core.hardware import FaultKind
from robot_core.messages import EStopCommand, RobotState, TeleopCommand
from robot_core.runtime.core import RobotCore
from tests.drivers.conftest import CALIBRATION, CONFIG, Rig

DT = CONFIG.gait.period_s
VICTIM = 14  # RM coxa
VICTIM_JOINT = "RM_coxa"


@pytest.fixture
def core(rig: Rig) -> Iterator[RobotCore]:
    c = RobotCore(CONFIG, rig.backend(rig.bus()))
    c.reset(seed=0)
    yield c
    c.close()


def drive(core: RobotCore, ticks: int, forward: float = 0.1) -> RobotState:
    state = core.state
    for _ in range(ticks):
        with contextlib.suppress(InvalidCommand):  # refused once stopped: that is the point
            core.submit(
                TeleopCommand(forward_m_s=forward, ttl_s=0.3, seq=core.state.seq, source="t")
            )
        state = core.tick()
    return state


def inject(rig: Rig, change: Callable[[EmulatedAx12], None], servo_id: int = VICTIM) -> None:
    bus = rig.buses[0]
    with bus.lock:
        change(bus.servo(servo_id))


def assert_stopped_naming(core: RobotCore, state: RobotState, kind: FaultKind) -> None:
    text = f"servo {VICTIM} ({VICTIM_JOINT}): {kind.value}"
    assert text in state.faults, state.faults
    assert state.estop and state.command.forward_m_s == 0.0
    assert text in state.mode_status
    held = state.joint_targets_rad
    later = drive(core, 5)
    assert later.joint_targets_rad == held
    moved = (later.pose_odom.x_m - state.pose_odom.x_m, later.pose_odom.y_m - state.pose_odom.y_m)
    assert max(abs(m) for m in moved) < 1e-6
    with pytest.raises(InvalidCommand, match="servo fault"):
        core.submit(EStopCommand(engaged=False))
    assert any(e.kind == "fault" and text in e.text for e in core.drain_events())


def test_walks_until_a_fault_then_stops(core: RobotCore) -> None:
    """The control: without an injected fault the robot keeps walking."""
    state = drive(core, 30)
    assert not state.estop and state.faults == () and state.command.forward_m_s > 0


def test_overheating(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: s.set_temperature(75))
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.OVERHEATING)


def test_overload(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: setattr(s.inject, "overload", True))
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.OVERLOAD)


def test_input_voltage_bit(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: s.set_voltage(5.5))  # below the servo's own 6.0 V minimum
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.INPUT_VOLTAGE)


def test_angle_limit(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)

    def narrow(servo: EmulatedAx12) -> None:
        goal = servo.word(30)
        servo.table[8:10] = (goal - 20).to_bytes(2, "little")  # CCW limit below the goal

    inject(rig, narrow)
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.ANGLE_LIMIT)


def test_servo_stops_answering(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: setattr(s.inject, "silent", True))
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.NO_REPLY)


def test_bad_checksum(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: setattr(s.inject, "corrupt_checksum", True))
    state = drive(core, 12)
    assert_stopped_naming(core, state, FaultKind.CORRUPT_REPLY)


def test_one_lost_reply_is_not_a_fault(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    inject(rig, lambda s: setattr(s.inject, "silent", True))
    hw = core.hardware
    joint = CALIBRATION.joint_of(VICTIM)
    while not hw.faults.failing(joint):  # type: ignore[attr-defined]
        drive(core, 1)
    inject(rig, lambda s: setattr(s.inject, "silent", False))
    state = drive(core, 12)
    assert state.faults == () and not state.estop


def test_low_battery_sits_down_and_refuses_to_walk(core: RobotCore, rig: Rig) -> None:
    drive(core, 10)
    for servo_id in CALIBRATION.ids:
        inject(rig, lambda s: s.set_voltage(9.4), servo_id)
    ticks = round((CONFIG.battery.debounce_s + 0.5) / DT) + 6
    state = drive(core, ticks)
    assert state.battery_low and state.battery_v == pytest.approx(9.4)
    assert "battery low (9.4 V)" in state.mode_status
    with pytest.raises(InvalidCommand, match="battery low"):
        core.submit(TeleopCommand(forward_m_s=0.1, ttl_s=0.3, seq=10**6, source="t"))
    for _ in range(60):
        state = core.tick()
    assert state.command.forward_m_s == 0.0
    assert core.posture.dz_m == pytest.approx(CONFIG.battery.sit_dz_m)
    standing_height = -core.kinematics.fk(np.array(state.joint_targets_rad))[:, 2].mean()
    assert standing_height < CONFIG.stance.body_height_m + CONFIG.battery.sit_dz_m + 0.005
    assert not [e for e in core.drain_events() if e.kind == "ik"]
    # Back above resume_v: walking is allowed again.
    for servo_id in CALIBRATION.ids:
        inject(rig, lambda s: s.set_voltage(11.0), servo_id)
    state = drive(core, 12)
    assert not state.battery_low and state.command.forward_m_s > 0


def test_a_servo_missing_at_start_is_named(rig: Rig) -> None:
    bus = rig.bus()
    bus.servo(VICTIM).inject.silent = True
    with pytest.raises(HardwareError, match=rf"missing .*{VICTIM} \({VICTIM_JOINT}\)"):
        rig.backend(bus)


def test_torque_off_on_estop_by_policy(rig: Rig) -> None:
    import dataclasses

    config = dataclasses.replace(
        CONFIG, safety=dataclasses.replace(CONFIG.safety, torque_off_on_estop=True)
    )
    bus = rig.bus()
    core = RobotCore(config, rig.backend(bus, config))
    core.reset(seed=0)
    core.submit(EStopCommand(engaged=True))
    core.tick()  # the broadcast is answered by nobody; a tick's reads flush it through
    assert not any(s.torque_enabled for s in bus.servos.values())
    core.submit(EStopCommand(engaged=False))
    assert all(s.torque_enabled for s in bus.servos.values())
    core.close()
