"""RobotCore on the in-memory fake: dead-man, e-stop, modes, validation, joint limits."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import numpy as np
import pytest

from robot_core.config import RobotConfig
from robot_core.errors import EStopLatched, InvalidCommand
from robot_core.hardware import create_hardware
from robot_core.messages import (
    EStopCommand,
    Mode,
    ModeCommand,
    Refusal,
    RobotState,
    TeleopCommand,
)
from robot_core.runtime.core import RobotCore
from robot_core.runtime.loop import ControlLoop

CONFIG = RobotConfig()
DT = CONFIG.gait.period_s


@pytest.fixture
def core() -> Iterator[RobotCore]:
    c = RobotCore(CONFIG, create_hardware("fake", CONFIG))
    c.reset(seed=0)
    yield c
    c.close()


def teleop(seq: int, forward: float = 0.1, ttl: float = 0.3, **kw: float) -> TeleopCommand:
    return TeleopCommand(forward_m_s=forward, ttl_s=ttl, seq=seq, source="test", **kw)


def walk(core: RobotCore, seconds: float, forward: float = 0.1) -> RobotState:
    state = core.state
    for _ in range(round(seconds / DT)):
        core.submit(teleop(core.state.seq + 1000, forward))
        state = core.tick()
    return state


def test_walks_in_mode_1_and_stands_still_without_teleop(core: RobotCore) -> None:
    for _ in range(40):
        state = core.tick()
    assert state.pose_odom.x_m == 0.0 and state.mode == 1
    state = walk(core, 2.0)
    assert state.pose_odom.x_m > 0.15
    assert state.command.forward_m_s == pytest.approx(0.1)
    assert state.mode_status == "walking"


def test_deadman_stops_within_half_a_second_and_one_tick(core: RobotCore) -> None:
    walk(core, 1.0)
    core.submit(teleop(10**6, 0.1, ttl=2.0))  # a long TTL is capped by the dead-man
    last_command_at = core.now_s
    stopped_at = None
    for _ in range(round(1.0 / DT)):
        state = core.tick()
        if state.command.forward_m_s == 0.0 and stopped_at is None:
            stopped_at = state.stamp_s
    assert stopped_at is not None
    assert stopped_at - last_command_at <= CONFIG.safety.teleop_deadman_s + DT + 1e-9
    assert state.deadman_tripped
    (stale,) = [e for e in core.drain_events() if e.kind == "deadman"]
    # The event carries the measured gap (the console shows it while a key is held).
    gap = float(stale.text.split("no command for ")[1].split(" s")[0])
    assert gap == pytest.approx(stopped_at - last_command_at, abs=DT + 0.006)
    assert "time-to-live 0.50 s" in stale.text
    # A fresh command clears the trip and drives again.
    state = walk(core, 0.5)
    assert not state.deadman_tripped and state.command.forward_m_s > 0


def test_estop_freezes_at_once_refuses_teleop_and_is_latched(core: RobotCore) -> None:
    walk(core, 1.0)
    core.submit(EStopCommand(engaged=True))
    frozen = core.tick()
    assert frozen.estop and frozen.command.forward_m_s == 0.0
    assert frozen.mode_status == "e-stop engaged"
    with pytest.raises(EStopLatched, match="e-stop"):
        core.submit(teleop(10**7))
    for mode in range(1, 7):
        with pytest.raises(EStopLatched, match="e-stop is engaged"):
            core.submit(ModeCommand(mode=mode))
        state = core.tick()
        assert state.estop and state.mode == 1
        assert state.joint_targets_rad == frozen.joint_targets_rad
        assert state.pose_odom == frozen.pose_odom
    core.submit(EStopCommand(engaged=False))
    state = walk(core, 1.0)
    assert not state.estop and state.pose_odom.x_m > frozen.pose_odom.x_m


def test_release_after_estop_stands_in_mode_1_even_from_an_autonomous_mode(
    core: RobotCore,
) -> None:
    core.submit(ModeCommand(mode=int(Mode.OBSTACLE_STOP)))
    core.tick()
    core.submit(EStopCommand(engaged=True))
    core.tick()
    core.submit(EStopCommand(engaged=False))
    for _ in range(40):
        state = core.tick()
    assert not state.estop and state.mode == int(Mode.WALK)
    assert state.command.forward_m_s == 0.0 and state.mode_status.startswith("standing")
    texts = [e.text for e in core.drain_events() if e.kind == "estop"]
    assert texts[-1].startswith("e-stop released: standing in mode 1 (was mode 4")


def test_the_loop_answers_a_latched_refusal_as_such(core: RobotCore) -> None:
    loop = ControlLoop(core, realtime=False)
    refused = loop.submit_future(ModeCommand(mode=2))
    invalid = loop.submit_future(ModeCommand(mode=9))
    loop.submit(EStopCommand(engaged=True))
    latched = loop.submit_future(ModeCommand(mode=2))
    loop._apply_commands()
    assert refused.result().ok  # submitted before the latch: applied
    assert invalid.result().refusal is Refusal.INVALID
    reply = latched.result()
    assert not reply.ok and reply.refusal is Refusal.ESTOP_LATCHED
    assert "e-stop is engaged" in reply.reason


@pytest.mark.parametrize(
    "command",
    [
        TeleopCommand(forward_m_s=1.0),
        TeleopCommand(sideways_m_s=-0.5),
        TeleopCommand(yaw_rate_rad_s=float("nan")),
        TeleopCommand(ttl_s=0.0),
        TeleopCommand(ttl_s=60.0),
        TeleopCommand(seq=-1),
        ModeCommand(mode=0),
        ModeCommand(mode=7),
    ],
)
def test_invalid_commands_are_refused_and_change_nothing(core: RobotCore, command: object) -> None:
    walk(core, 0.5)
    before = core.state
    teleop_before, mode_before = core.teleop, core.modes.mode
    with pytest.raises(InvalidCommand):
        core.submit(command)  # type: ignore[arg-type]
    assert core.teleop == teleop_before and core.modes.mode == mode_before
    assert core.state == before


@pytest.mark.parametrize("mode", [Mode.OBSTACLE_CHECK, Mode.PLANNING])
def test_unavailable_modes_report_and_hold_still(core: RobotCore, mode: Mode) -> None:
    core.submit(ModeCommand(mode=int(mode)))
    state = walk(core, 1.0)
    assert state.mode == int(mode)
    assert state.mode_status.startswith("not available yet")
    assert state.pose_odom.x_m == 0.0
    availability = {m.mode: m for m in state.modes}
    assert not availability[int(mode)].available and availability[int(mode)].reason
    assert availability[1].available and availability[1].button == "L6"


def test_joint_targets_stay_within_limits(core: RobotCore) -> None:
    lo = np.array([CONFIG.leg.limits_rad[i % 3][0] for i in range(18)])
    hi = np.array([CONFIG.leg.limits_rad[i % 3][1] for i in range(18)])
    rng = np.random.default_rng(1)
    for i in range(400):
        if i % 40 == 0:
            f, s, w = rng.uniform(-1, 1, 3) * [0.12, 0.08, 0.6]
        core.submit(
            TeleopCommand(forward_m_s=f, sideways_m_s=s, yaw_rate_rad_s=w, seq=i + 1, source="r")
        )
        q = np.array(core.tick().joint_targets_rad)
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)


def test_control_loop_applies_queued_commands_and_reports_refusals(core: RobotCore) -> None:
    loop = ControlLoop(core, realtime=False)
    stop = threading.Event()
    seen: list[str] = []

    def on_tick(state: RobotState, events: list) -> None:
        seen.extend(e.kind for e in events)
        if state.tick >= 20:
            stop.set()

    loop.submit(ModeCommand(mode=9))
    loop.submit(ModeCommand(mode=2))
    loop.run(stop, on_tick)
    assert "refused" in seen and "mode" in seen
    assert core.state.mode == 2


def test_reset_command_respawns_a_simulated_robot_and_is_refused_on_a_real_one(
    core: RobotCore,
) -> None:
    import dataclasses

    from robot_core.messages import ResetCommand

    walk(core, 1.0)
    assert core.state.seq > 0 and core.pose.x_m > 0.01
    core.submit(ResetCommand(seq=1, reason="test"))
    assert core.pose.x_m == 0.0
    assert any(e.kind == "reset" for e in core.drain_events())
    # Control: the same command to a backend that says it is a real robot is refused.
    real = dataclasses.replace(core.hardware.info, is_real=True)
    core.hardware._info = real  # type: ignore[attr-defined]
    with pytest.raises(InvalidCommand, match="real robot: nobody can respawn it"):
        core.submit(ResetCommand(seq=2))
