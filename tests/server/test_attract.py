"""Attract mode's decisions: when it may start (pure), where a box lands on the path, and that
the fair layout the acts walk is the one the simulator builds."""

from __future__ import annotations

import math

import pytest

from hexapod.server.attract import Readiness, readiness
from hexapod.server.attract_script import ACTS, point_ahead_on_path
from robot_core import fair_layout

READY = {
    "enabled": True, "online": True, "scene": "fair", "holder": None, "estop": False,
    "idle_for_s": 61.0, "idle_s": 60.0,
}  # fmt: skip


def test_it_starts_only_when_idle_long_enough_in_the_fair_scene_with_nobody_in_control() -> None:
    assert readiness(**READY) is Readiness.READY  # type: ignore[arg-type]
    for change, why in (
        ({"enabled": False}, Readiness.DISABLED),
        ({"online": False}, Readiness.OFFLINE),
        ({"scene": "room"}, Readiness.NOT_FAIR),
        ({"holder": "booth laptop"}, Readiness.HELD),
        ({"estop": True}, Readiness.ESTOP),
        ({"busy": True}, Readiness.BUSY),  # mapping the room, or a mission, left running
        ({"idle_for_s": 59.0}, Readiness.RECENT),
    ):
        assert readiness(**{**READY, **change}) is why, change  # type: ignore[arg-type]


def test_the_dropped_box_lands_ahead_on_the_path() -> None:
    path = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))
    assert point_ahead_on_path(path, (0.0, 0.0), 0.6) == pytest.approx((0.6, 0.0))
    assert point_ahead_on_path(path, (0.9, 0.05), 0.6) == pytest.approx((1.0, 0.6))
    assert point_ahead_on_path(path, (0.0, 0.0), 5.0) is None  # the path is shorter
    assert point_ahead_on_path(((0.0, 0.0),), (0.0, 0.0), 0.1) is None


def test_the_acts_walk_the_scene_the_sim_builds() -> None:
    from hexapod.sim.fair import fair_scene

    scene = fair_scene()
    assert scene.start_height_m == fair_layout.STAGE_HEIGHT_M
    assert scene.platform is not None
    assert scene.platform.pivot_m[:2] == fair_layout.PLATFORM_CENTER_XY_M
    stage_x_max = max(b.center_m[0] + b.size_m[0] / 2 for b in scene.boxes if "stage" in b.name)
    assert stage_x_max == pytest.approx(fair_layout.TABLE_EDGE_X_M)
    crates = [b for b in scene.boxes if b.name.startswith("crate")]
    for x, y in (*fair_layout.PATROL_XY_M, fair_layout.EDGE_APPROACH_XY_M):
        # every goal on the stage, clear of the crates by 0.6 m (the robot's half-footprint and
        # the planning margin: (-0.9, 0.2), 0.46 m from crate_c, was refused as in the margin),
        # the platform's hole and the table edge
        assert all(b.distance_xy_m(x, y) > 0.6 for b in crates), (x, y)
        assert math.dist((x, y), fair_layout.PLATFORM_CENTER_XY_M) > 0.6, (x, y)
        assert fair_layout.TABLE_EDGE_X_M - x >= 0.7, (x, y)
    assert [a.name for a in ACTS] == ["patrol", "replanning", "table edge", "balancing"]
