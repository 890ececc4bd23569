"""Mode-3 swing flow (thesis Fig. 3.19), table-driven: stone, step down, edge, no sensing."""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable

import numpy as np
import pytest

from robot_core.config import RobotConfig
from robot_core.gait import GaitParams, GaitRequest, GaitState, Twist, gait_step, initial_state
from robot_core.kinematics import BodyKinematics

CONFIG = RobotConfig()
KIN = BodyKinematics(CONFIG)
PARAMS = GaitParams.from_config(CONFIG.gait, KIN.neutral_feet)
Z0 = -CONFIG.stance.body_height_m
FORWARD = Twist(0.1, 0.0, 0.0)

#: Ground height under a foot (body frame z of the surface) as a function of the leg.
Ground = Callable[[int], float]


def contacts_for(state: GaitState, ground: Ground) -> tuple[bool, ...]:
    return tuple(bool(state.feet[i, 2] <= ground(i) + 1e-6) for i in range(6))


def run(ground: Ground, ticks: int, sensing: bool = True) -> list[GaitState]:
    state = initial_state(PARAMS)
    states = [state]
    for _ in range(ticks):
        contacts = contacts_for(state, ground) if sensing else None
        state = gait_step(state, GaitRequest(FORWARD, contacts=contacts), PARAMS)
        states.append(state)
    return states


def first_swing_of(leg: int, states: list[GaitState]) -> tuple[int, int]:
    start = next(i for i, s in enumerate(states) if s.swing_tick[leg] >= 0)
    end = next(i for i in range(start, len(states)) if states[i].swing_tick[leg] < 0)
    return start, end


def test_flat_ground_swings_are_plain_half_ellipses() -> None:
    states = run(lambda leg: Z0, 60)
    assert not any(s.probing for s in states)
    assert all(not s.no_ground for s in states)
    assert states[-1].twist.forward_m_s == pytest.approx(FORWARD.forward_m_s)


def test_stone_stops_the_leg_where_it_touches() -> None:
    stone = Z0 + 0.02  # a 2 cm stone under the right front foot
    states = run(lambda leg: stone if leg == 0 else Z0, 40)
    start, end = first_swing_of(0, states)
    landed = states[end]
    assert landed.feet[0, 2] == pytest.approx(stone, abs=0.01)
    assert landed.feet[0, 2] > Z0 + 0.01
    # The swing ended before its ellipse's end (one tick held to confirm the contact).
    assert end - start < CONFIG.gait.swing_ticks + CONFIG.gait.contact_confirm_ticks - 1
    assert not any(s.moving_state[0] > 0 for s in states[start:end])
    # In stance the foot keeps the stone's height; the other feet keep theirs.
    later = states[end + 3]
    if later.swing_tick[0] < 0:
        assert later.feet[0, 2] == pytest.approx(landed.feet[0, 2])
    np.testing.assert_allclose(later.feet[later.stance & (np.arange(6) != 0), 2], Z0)


def test_step_down_extends_and_lands_lower() -> None:
    low = Z0 - 0.01  # the ground is 1 cm lower under the right front foot
    states = run(lambda leg: low if leg == 0 else Z0, 60)
    assert any(s.moving_state[0] == 1 for s in states)
    _start, end = first_swing_of(0, states)
    assert states[end].feet[0, 2] == pytest.approx(low, abs=0.004)
    assert not any(s.no_ground for s in states)
    # Walking goes on: the body moves in most of the later ticks.
    moving = [s.twist.forward_m_s > 0.0 for s in states[end:]]
    assert sum(moving) > 0.7 * len(moving)


def test_edge_runs_moving_states_1_2_3_and_reports_no_ground() -> None:
    states = run(lambda leg: -1.0 if leg == 0 else Z0, 80)
    seen = [int(s.moving_state[0]) for s in states if s.swing_tick[0] >= 0]
    assert seen.index(1) < seen.index(2) < seen.index(3)  # in the thesis's order
    reported = [i for i, s in enumerate(states) if 0 in s.no_ground]
    assert len(reported) >= 1
    i = reported[0]
    start, _ = first_swing_of(0, states)
    np.testing.assert_allclose(states[i].feet[0], states[start].lift_off[0], atol=1e-12)
    # The deepest point is the probe depth below the swing's end.
    deepest = min(s.feet[0, 2] for s in states[start:i])
    assert deepest == pytest.approx(Z0 - CONFIG.gait.probe_depth_m, abs=1e-9)
    # While a leg probes, the body does not move.
    for before, after in itertools.pairwise(states[start:i]):
        if before.probing:
            assert after.twist.is_zero()


def test_without_sensing_the_foot_lands_in_the_air() -> None:
    states = run(lambda leg: -1.0 if leg == 0 else Z0, 40, sensing=False)
    assert not any(s.probing or s.no_ground for s in states)


def _params_with(**gait: float) -> GaitParams:
    return GaitParams.from_config(dataclasses.replace(CONFIG.gait, **gait), KIN.neutral_feet)


def _run_lagged(params: GaitParams, lag: int, ticks: int) -> list[GaitState]:
    """Flat ground read by a sensor ``lag`` ticks behind the command (the servos follow late)."""
    state = initial_state(params)
    states = [state]
    for _ in range(ticks):
        seen = states[max(0, len(states) - 1 - lag)]
        contacts = contacts_for(seen, lambda leg: Z0)
        state = gait_step(state, GaitRequest(FORWARD, contacts=contacts), params)
        states.append(state)
    return states


def test_a_lagging_sensor_on_flat_ground_does_not_extend_a_leg() -> None:
    """fsr-step-down's flat-floor criterion, in the pure gait: a foot that loads a reading late
    waits on target instead of entering moving state 1. Control: a wait of one reading (the
    flow as first built) extends legs with the same lag."""
    states = _run_lagged(PARAMS, lag=2, ticks=120)
    assert sum(s.swing_tick[0] >= 0 for s in states) > 20  # it walked
    assert not any(s.probing for s in states)
    assert not any(s.no_ground for s in states)
    one_reading = _run_lagged(_params_with(contact_wait_s=1 / CONFIG.gait.rate_hz), 2, 120)
    assert any(s.probing for s in one_reading)


def _run_brush(params: GaitParams, ticks: int) -> list[GaitState]:
    """RF swings over an edge (no ground below) and its sensor reads one tick of contact in
    the descending half of its first swing, as a foot brushing the table's corner does."""
    state = initial_state(params)
    states = [state]
    brushed = False
    for _ in range(ticks):
        contacts = list(contacts_for(state, lambda leg: -1.0 if leg == 0 else Z0))
        if not brushed and state.swing_tick[0] == params.config.swing_ticks - 2:
            contacts[0] = brushed = True
        state = gait_step(state, GaitRequest(FORWARD, contacts=tuple(contacts)), params)
        states.append(state)
    return states


def test_a_one_tick_brush_does_not_end_the_swing() -> None:
    """The foot holds for the unconfirmed reading, then goes on feeling for the ground and
    finds none. Control: with one reading enough the brush ends the swing in the air."""
    states = _run_brush(PARAMS, 80)
    start, end = first_swing_of(0, states)
    assert 0 in states[end].no_ground
    assert any(s.moving_state[0] == 1 for s in states[start:end])
    single = _run_brush(_params_with(contact_confirm_s=1 / CONFIG.gait.rate_hz), 80)
    start, end = first_swing_of(0, single)
    assert not single[end].no_ground
    assert all(s.moving_state[0] == 0 for s in single[start:end])
