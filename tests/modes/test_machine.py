"""Mode machine transitions, e-stop precedence, teleop freshness."""

from __future__ import annotations

import pytest

from robot_core.config import RobotConfig
from robot_core.errors import EStopLatched, InvalidCommand
from robot_core.gait import Twist
from robot_core.messages import BUTTON_MODES, MODE_BUTTONS, Mode
from robot_core.modes import SAFE_MODE, ModeInputs, ModeMachine, default_behaviours
from robot_core.modes.teleop import accept

FORWARD = Twist(0.1, 0.0, 0.0)


def machine() -> ModeMachine:
    return ModeMachine(default_behaviours(RobotConfig()))


def test_buttons_match_table_3_3() -> None:
    assert {b: int(m) for b, m in BUTTON_MODES.items()} == {
        "L6": 1,
        "L5": 2,
        "L4": 3,
        "R3": 4,
        "R2": 5,
        "R1": 6,
    }
    assert set(MODE_BUTTONS) == set(Mode)


def test_starts_in_mode_1_and_walks_on_teleop() -> None:
    m = machine()
    assert m.mode is Mode.WALK
    out = m.step(ModeInputs(0.0, FORWARD))
    assert out.twist == FORWARD and out.status == "walking"
    assert m.step(ModeInputs(0.0, None)).twist.is_zero()


@pytest.mark.parametrize("mode", list(Mode))
def test_every_mode_can_be_selected_from_every_mode(mode: Mode) -> None:
    for start in Mode:
        m = machine()
        m.press(int(start))
        t = m.press(int(mode))
        assert (t.previous, t.current, m.mode) == (start, mode, mode)


@pytest.mark.parametrize("mode", [Mode.OBSTACLE_CHECK, Mode.PLANNING])
def test_unavailable_modes_hold_still_and_say_so(mode: Mode) -> None:
    m = machine()
    transition = m.press(int(mode))
    assert "not available yet" in transition.text
    out = m.step(ModeInputs(0.0, FORWARD))
    assert out.twist.is_zero() and out.immediate
    assert out.status.startswith("not available yet")


def test_obstacle_stop_mode_stands() -> None:
    m = machine()
    m.press(int(Mode.OBSTACLE_STOP))
    assert m.step(ModeInputs(0.0, FORWARD)).twist.is_zero()


@pytest.mark.parametrize("bad", [0, 7, -1, 99])
def test_unknown_mode_refused_and_mode_unchanged(bad: int) -> None:
    m = machine()
    m.press(3)
    with pytest.raises(InvalidCommand, match="mode must be 1–6"):
        m.press(bad)
    assert m.mode is Mode.SENSOR_TOUCH


def test_estop_wins_over_every_mode_and_is_latched() -> None:
    m = machine()
    m.set_estop(True)
    for _ in range(5):
        out = m.step(ModeInputs(0.0, FORWARD))
        assert out.twist.is_zero() and out.immediate and out.status == "e-stop engaged"
    assert m.estop
    m.set_estop(False)
    assert m.step(ModeInputs(0.0, FORWARD)).twist == FORWARD


@pytest.mark.parametrize("mode", list(Mode))
def test_button_presses_are_refused_while_latched(mode: Mode) -> None:
    m = machine()
    m.press(3)
    m.set_estop(True)
    with pytest.raises(EStopLatched, match="e-stop is engaged"):
        m.press(int(mode))
    assert m.mode is Mode.SENSOR_TOUCH and m.estop  # nothing changed, still latched


@pytest.mark.parametrize("before", list(Mode))
def test_release_stands_the_robot_in_the_safe_mode(before: Mode) -> None:
    m = machine()
    m.press(int(before))
    m.set_estop(True)
    transition = m.set_estop(False)
    assert m.mode is SAFE_MODE is Mode.WALK and transition.previous is before
    out = m.step(ModeInputs(0.0, None))
    assert out.twist.is_zero() and out.switch_to is None
    # Control: without the e-stop, the mode that was active stays active.
    m2 = machine()
    m2.press(int(before))
    assert m2.mode is before


def test_teleop_freshness_and_ordering() -> None:
    t = accept(None, FORWARD, seq=5, ttl_s=1.0, deadman_s=0.5, now_s=10.0, source="a")
    assert t is not None
    assert t.expires_s == pytest.approx(10.5)  # the dead-man caps a long TTL
    assert t.fresh(10.49) and not t.fresh(10.5)
    # An older sequence number from the same sender is dropped while the current one is fresh.
    assert accept(t, Twist(), seq=4, ttl_s=0.3, deadman_s=0.5, now_s=10.1, source="a") is None
    # ... but accepted once it has gone stale (a restarted sender counts from zero).
    assert accept(t, Twist(), seq=0, ttl_s=0.3, deadman_s=0.5, now_s=11.0, source="a") is not None
    # A different sender is always heard.
    assert accept(t, Twist(), seq=1, ttl_s=0.3, deadman_s=0.5, now_s=10.1, source="b") is not None
