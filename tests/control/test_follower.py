"""The thesis 3.13 follower on straight and curved paths, with replans and stops."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from robot_core.control import FollowerConfig, FollowerStatus, PathFollower, wrap_angle
from robot_core.errors import ConfigError

DT = 0.1  # 10 Hz, thesis Table 3.2


def _simulate(follower: PathFollower, path, pose=(0.0, 0.0, 0.0), steps: int = 2000):
    """Integrate the commanded forward speed and yaw rate (the hexapod walks where it points)."""
    x, y, yaw = pose
    trace, outputs = [(x, y)], []
    for _ in range(steps):
        out = follower.step(x, y, yaw, path, DT)
        outputs.append(out)
        if out.status is FollowerStatus.GOAL_REACHED:
            break
        yaw = wrap_angle(yaw + out.yaw_rate_rad_s * DT)
        x += out.forward_m_s * math.cos(yaw) * DT
        y += out.forward_m_s * math.sin(yaw) * DT
        trace.append((x, y))
    return np.array(trace), outputs


def _distance_to_polyline(p: np.ndarray, path: np.ndarray) -> float:
    best = math.inf
    for a, b in itertools.pairwise(path):
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(p - (a + t * ab))))
    return best


def _accel_bound_holds(outputs, config: FollowerConfig) -> bool:
    limit = config.rotation.max_yaw_accel_rad_s2 * DT * (1 + 1e-9)
    rates = [0.0] + [o.yaw_rate_rad_s for o in outputs]
    return all(abs(b - a) <= limit for a, b in itertools.pairwise(rates))


def test_straight_path_reaches_goal_on_the_line() -> None:
    cfg = FollowerConfig()
    path = [(0.1 * i, 0.0) for i in range(31)]
    trace, outputs = _simulate(PathFollower(cfg), path)
    assert outputs[-1].status is FollowerStatus.GOAL_REACHED
    assert np.hypot(*(trace[-1] - np.array(path[-1]))) <= cfg.goal_tolerance_m + 1e-9
    assert np.max(np.abs(trace[:, 1])) < 1e-9
    assert len(outputs) < 1.2 * 3.0 / cfg.forward_speed_m_s / DT


def test_curved_path_followed_closely() -> None:
    cfg = FollowerConfig()
    angles = np.linspace(0.0, math.pi, 60)
    path = np.stack([np.sin(angles), 1.0 - np.cos(angles)], axis=1)  # half circle, r = 1 m
    trace, outputs = _simulate(PathFollower(cfg), path)
    assert outputs[-1].status is FollowerStatus.GOAL_REACHED
    deviation = max(_distance_to_polyline(p, path) for p in trace)
    assert deviation < 0.1, deviation
    assert _accel_bound_holds(outputs, cfg)
    indices = [o.waypoint_index for o in outputs]
    assert indices == sorted(indices)


def test_heading_gate_turns_in_place_first() -> None:
    cfg = FollowerConfig()
    follower = PathFollower(cfg)
    path = [(-1.0, 0.0), (-2.0, 0.0)]  # behind the robot
    trace, outputs = _simulate(follower, path)
    assert outputs[0].forward_m_s == 0.0 and outputs[0].yaw_rate_rad_s != 0.0
    first_walk = next(i for i, o in enumerate(outputs) if o.forward_m_s > 0)
    assert abs(outputs[first_walk].heading_error_rad) < cfg.heading_gate_rad
    assert np.max(np.abs(trace[:first_walk, 0])) < 1e-9  # no walking while turning
    assert outputs[-1].status is FollowerStatus.GOAL_REACHED


def test_replan_reversal_never_flips_rotation_in_one_step() -> None:
    cfg = FollowerConfig()
    follower = PathFollower(cfg)
    left = [(0.0, 0.0), (0.0, 2.0)]
    right = [(0.0, 0.0), (0.0, -2.0)]
    outputs = [follower.step(0.0, 0.0, 0.0, left, DT) for _ in range(20)]
    outputs += [follower.step(0.0, 0.0, 0.0, left, DT) for _ in range(20)]
    assert outputs[-1].yaw_rate_rad_s == pytest.approx(cfg.rotation.max_yaw_rate_rad_s)
    outputs += [follower.step(0.0, 0.0, 0.0, right, DT) for _ in range(40)]
    assert outputs[-1].yaw_rate_rad_s == pytest.approx(-cfg.rotation.max_yaw_rate_rad_s)
    assert _accel_bound_holds(outputs, cfg)
    assert outputs[40].yaw_rate_rad_s > 0.0  # still turning left one step after the flip


def test_new_path_restarts_waypoint_search() -> None:
    follower = PathFollower()
    a = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]
    assert follower.step(2.05, 0.0, 0.0, a, DT).waypoint_index == 3
    b = [(2.0, 0.0), (2.0, 1.0)]
    out = follower.step(2.05, 0.0, 0.0, b, DT)
    assert out.waypoint_index == 1 and out.status is FollowerStatus.FOLLOWING


def test_no_path_and_idle_stop_the_robot() -> None:
    cfg = FollowerConfig()
    follower = PathFollower(cfg)
    path = [(0.0, 0.0), (0.0, 3.0)]
    turning = [follower.step(0.0, 0.0, 0.0, path, DT) for _ in range(10)]
    outputs = [follower.step(0.0, 0.0, 0.0, None, DT) for _ in range(30)]  # 3 s
    assert _accel_bound_holds(turning + outputs, cfg)
    assert all(o.status is FollowerStatus.NO_PATH and o.forward_m_s == 0.0 for o in outputs)
    assert outputs[-1].yaw_rate_rad_s == 0.0
    rates = [o.yaw_rate_rad_s for o in outputs]
    assert all(abs(b) <= abs(a) for a, b in itertools.pairwise(rates))
    idle = follower.step(0.0, 0.0, 0.0, [], DT)
    assert idle.status is FollowerStatus.IDLE and idle.forward_m_s == 0.0


def test_goal_within_tolerance_is_reached_at_once() -> None:
    out = PathFollower().step(1.0, 1.0, 0.3, [(1.05, 1.0)], DT)
    assert out.status is FollowerStatus.GOAL_REACHED and out.forward_m_s == 0.0


def test_bad_inputs_and_config() -> None:
    with pytest.raises(ConfigError):
        FollowerConfig(switch_distance_m=0.0)
    with pytest.raises(ConfigError):
        FollowerConfig(heading_gate_rad=4.0)
    with pytest.raises(ValueError):
        PathFollower().step(0.0, 0.0, 0.0, [(0.0, float("nan"))], DT)
    with pytest.raises(ValueError):
        PathFollower().step(0.0, 0.0, 0.0, np.zeros((3, 3)), DT)


def test_wrap_angle() -> None:
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
