"""Robot-core (no scenario, no bus) on the dynamixel backend against an emulated servo bus:
it stands, walks a few steps by odometry, freezes on an e-stop and stops on a dead-man."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest

from robot_core.errors import InvalidCommand
from robot_core.messages import EStopCommand, RobotState, TeleopCommand
from robot_core.runtime.core import RobotCore
from tests.drivers.conftest import CONFIG, Rig

DT = CONFIG.gait.period_s


@pytest.fixture
def core(rig: Rig) -> Iterator[RobotCore]:
    c = RobotCore(CONFIG, rig.backend(rig.bus()))
    c.reset(seed=0)
    yield c
    c.close()


def teleop(seq: int, forward: float = 0.1, ttl: float = 0.3) -> TeleopCommand:
    return TeleopCommand(forward_m_s=forward, ttl_s=ttl, seq=seq, source="test")


def walk(core: RobotCore, seconds: float, forward: float = 0.1) -> RobotState:
    state = core.state
    for _ in range(round(seconds / DT)):
        core.submit(teleop(core.state.seq + 1000, forward))
        state = core.tick()
    return state


def test_stands_on_the_emulated_bus(core: RobotCore) -> None:
    state = core.state
    assert state.faults == () and not state.battery_low
    assert state.battery_v == pytest.approx(11.1)
    err = np.abs(np.array(state.joint_positions_rad) - np.array(state.joint_targets_rad))
    assert err.max() < 0.01
    for _ in range(20):
        state = core.tick()
    assert state.pose_odom.x_m == 0.0 and state.command.forward_m_s == 0.0


def test_walks_a_few_steps_and_the_servos_follow(core: RobotCore, rig: Rig) -> None:
    state = walk(core, 1.5)
    assert state.pose_odom.x_m > 0.08
    assert state.mode_status == "walking"
    # Every servo on the bus is where the last sync write sent it (within 2 ticks).
    calibration = core.hardware.calibration  # type: ignore[attr-defined]
    present = [rig.buses[0].servo(i).position for i in calibration.ids]
    goal = calibration.to_ticks(np.array(state.joint_targets_rad))
    assert np.abs(np.array(present) - goal).max() <= 2
    # The readings robot-core got are at most one round-robin cycle (6 ticks) old.
    stale = np.abs(np.array(state.joint_positions_rad) - np.array(state.joint_targets_rad))
    assert stale.max() < 6 * CONFIG.servo.no_load_speed_rad_s * DT


def test_estop_freezes_the_servos(core: RobotCore, rig: Rig) -> None:
    walk(core, 0.5)
    core.submit(EStopCommand(engaged=True))
    frozen = core.tick()
    targets = frozen.joint_targets_rad
    for _ in range(10):
        state = core.tick()
    assert state.estop and state.joint_targets_rad == targets
    with pytest.raises(InvalidCommand, match="e-stop"):
        core.submit(teleop(10**6))
    emulated = rig.buses[0]
    goals = [emulated.servo(i).word(30) for i in core.hardware.calibration.ids]  # type: ignore[attr-defined]
    assert goals == list(core.hardware.calibration.to_ticks(np.array(targets)))  # type: ignore[attr-defined]


def test_deadman_stops_the_walk(core: RobotCore) -> None:
    walk(core, 1.0)
    last = core.now_s
    stopped_at = None
    for _ in range(round(1.0 / DT)):
        state = core.tick()
        if stopped_at is None and state.command.forward_m_s == 0.0:
            stopped_at = state.stamp_s
    assert stopped_at is not None
    assert stopped_at - last <= CONFIG.safety.teleop_deadman_s + DT + 1e-9
    assert state.deadman_tripped


def test_close_switches_the_torque_off(core: RobotCore, rig: Rig) -> None:
    bus = rig.buses[0]
    assert all(s.torque_enabled for s in bus.servos.values())
    core.close()
    deadline = 200
    while any(s.torque_enabled for s in bus.servos.values()) and deadline:
        deadline -= 1
        import time

        time.sleep(0.005)
    assert not any(s.torque_enabled for s in bus.servos.values())


def test_odometry_is_not_fitted_to_stale_round_robin_readings(rig: Rig) -> None:
    """3 of 18 servos read a tick: the readback is up to 6 ticks old, so robot-core fits
    odometry to the commanded feet. Control: the same walk believing the readings are fresh
    (the measured fit) undercounts."""

    def odometry_after_walk(hardware_info_fresh: bool | None) -> float:
        hardware = rig.backend(rig.bus())
        if hardware_info_fresh is not None:
            hardware._info = dataclasses.replace(  # the control: claim every joint is fresh
                hardware.info, joints_read_every_tick=hardware_info_fresh
            )
        core = RobotCore(CONFIG, hardware)
        core.reset(seed=0)
        try:
            return walk(core, 2.0).pose_odom.x_m
        finally:
            core.close()

    assert not rig.backend(rig.bus()).info.joints_read_every_tick
    commanded_fit = odometry_after_walk(None)
    stale_fit = odometry_after_walk(True)
    assert commanded_fit > 0.15
    assert stale_fit < 0.8 * commanded_fit, (stale_fit, commanded_fit)
