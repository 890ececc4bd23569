"""Recovery by itself: the pure monitor (fallen on true tilt, stuck without progress while
walking), and a fallen robot in the sim respawned by robot-core with the map kept."""

from __future__ import annotations

import math

import msgspec
import pytest

from robot_core.config import RecoveryConfig, RobotConfig
from robot_core.messages import Pose3D, RobotState, Twist2D
from robot_core.runtime.recovery import RecoveryMonitor, Trouble
from tests.bus.fakes import make_state

TICK_S = 0.025
WALK = Twist2D(forward_m_s=0.1)


def _states(
    seconds: float,
    *,
    start_s: float = 0.0,
    x_m: float | None = None,
    speed_m_s: float = 0.0,
    pitch_rad: float = 0.0,
    command: Twist2D = WALK,
    estop: bool = False,
) -> list[RobotState]:
    base = make_state()
    out = []
    for i in range(round(seconds / TICK_S)):
        t = start_s + i * TICK_S
        x = (x_m or 0.0) + speed_m_s * i * TICK_S
        out.append(
            msgspec.structs.replace(
                base,
                stamp_s=t,
                pose_truth=Pose3D(x, 0.0, 0.1, 0.0, pitch_rad, 0.0),
                command=command,
                estop=estop,
            )
        )
    return out


def _first(monitor: RecoveryMonitor, states: list[RobotState]) -> tuple[float, Trouble] | None:
    for s in states:
        found = monitor.update(s)
        if found is not None:
            return s.stamp_s, found.trouble
    return None


def _monitor(**kw: float) -> RecoveryMonitor:
    return RecoveryMonitor(RecoveryConfig(**kw), math.radians(45.0))  # type: ignore[arg-type]


def test_fallen_after_the_hold_time_and_not_below_the_threshold() -> None:
    found = _first(_monitor(), _states(3.0, pitch_rad=math.radians(60), command=Twist2D()))
    assert found is not None and found[1] is Trouble.FALLEN
    assert found[0] == pytest.approx(1.0, abs=0.03)  # fallen_hold_s
    # the control: 40° (below 45°) for as long is not fallen
    assert _first(_monitor(), _states(3.0, pitch_rad=math.radians(40))) is None


def test_stuck_after_30_s_walking_without_progress_only() -> None:
    found = _first(_monitor(), _states(40.0))
    assert found is not None and found[1] is Trouble.STUCK
    assert found[0] == pytest.approx(30.0, abs=0.05)
    # controls: walking with progress, standing still, and the e-stop are never stuck
    assert _first(_monitor(), _states(40.0, speed_m_s=0.05)) is None
    assert _first(_monitor(), _states(40.0, command=Twist2D())) is None
    assert _first(_monitor(), _states(40.0, estop=True)) is None


def test_stops_pause_the_stuck_clock_and_a_real_robot_is_never_judged() -> None:
    monitor = _monitor()
    # 20 s walking, 20 s standing, 9 s walking: 29 s of walking in all, no progress
    assert _first(monitor, _states(20.0)) is None
    assert _first(monitor, _states(20.0, start_s=20.0, command=Twist2D())) is None
    assert _first(monitor, _states(9.0, start_s=40.0)) is None
    assert _first(monitor, _states(2.0, start_s=49.0)) is not None
    no_truth = [msgspec.structs.replace(s, pose_truth=None) for s in _states(40.0)]
    assert _first(_monitor(), no_truth) is None


def test_cooldown_then_a_reset_clock_starts_afresh() -> None:
    monitor = _monitor(cooldown_s=10.0)
    fallen = _states(12.0, pitch_rad=math.radians(80))
    assert _first(monitor, fallen[:60]) is not None  # at 1 s
    assert _first(monitor, fallen[60:400]) is None  # 1.5–10 s: cooling down
    # the sim restarted its clock at 0 (a respawn): the monitor starts afresh
    assert _first(monitor, _states(2.0, pitch_rad=math.radians(80))) is not None


def test_config_refuses_a_bad_map_policy() -> None:
    from robot_core.errors import ConfigError

    with pytest.raises(ConfigError, match="map_policy"):
        RecoveryConfig(map_policy="shred")
    assert RobotConfig().recovery.stuck_s == 30.0


def _run_tipped(recovery: bool) -> list[str]:
    """A sim robot tipped on its side after 0.5 s; the events of the next 3 s (sim time)."""
    import dataclasses
    import threading

    import pybullet as p

    from robot_core.bus.node import with_recovery
    from robot_core.hardware import create_hardware
    from robot_core.runtime.core import RobotCore
    from robot_core.runtime.loop import ControlLoop

    config = RobotConfig()
    config = dataclasses.replace(
        config, recovery=dataclasses.replace(config.recovery, enabled=recovery)
    )
    hardware = create_hardware("sim", config, scene="empty", camera=False)
    core = RobotCore(config, hardware)
    core.reset(seed=0)
    loop = ControlLoop(core, realtime=False)
    stop = threading.Event()
    texts: list[str] = []
    ticks = [0]

    def on_tick(state: RobotState, events: list[object]) -> None:
        ticks[0] += 1
        texts.extend(f"{e.kind}: {e.text}" for e in events)  # type: ignore[attr-defined]
        if ticks[0] == 20:  # tip it over, on the loop's thread (PyBullet is not thread-safe)
            sim = hardware
            quat = p.getQuaternionFromEuler((math.radians(90), 0.0, 0.0))
            p.resetBasePositionAndOrientation(
                sim.robot_id,
                (0.0, 0.0, 0.15),
                quat,
                physicsClientId=sim.client_id,  # type: ignore[attr-defined]
            )
        if ticks[0] >= 160:
            stop.set()

    try:
        loop.run(stop, with_recovery(loop, on_tick, config, is_real=False))  # type: ignore[arg-type]
        texts.extend(f"{e.kind}: {e.text}" for e in core.drain_events())
    finally:
        core.close()
    return texts


def test_a_tipped_sim_robot_is_respawned_and_not_without_recovery() -> None:
    events = _run_tipped(recovery=True)
    assert any(e.startswith("fallen: fallen: true tilt") for e in events), events
    resets = [e for e in events if e.startswith("reset:")]
    assert resets and "recovery, fallen" in resets[0] and "map kept" in resets[0], events
    control = _run_tipped(recovery=False)
    assert not any(e.startswith(("reset:", "fallen:")) for e in control), control


def test_a_real_robot_gets_no_recovery() -> None:
    from robot_core.bus.node import with_recovery

    def tick(s: RobotState, e: list[object]) -> None:
        return None

    assert with_recovery(None, tick, RobotConfig(), is_real=True) is tick  # type: ignore[arg-type]
