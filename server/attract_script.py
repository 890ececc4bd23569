"""What attract mode shows (issue 15): the acts, each a caption and a sequence of commands.

The acts drive the robot the way an operator would, through the console's commands one by
one (goals in mode 5, mode presses, teleop, sim boxes), and watch the robot's reported state,
nav status and events to know when a step is done — with a time limit on every wait, so a
robot that does not get there moves the show on instead of stalling it. They walk the
``fair`` scene's layout (:mod:`robot_core.fair_layout`):

1. **patrol** — a loop of goals round the booth (mode 5, D* Lite on the camera's map);
2. **replanning** — a box dropped on the planned path ahead of the robot, removed again;
3. **table edge** — mode 3 walks to the stage's open edge; a front foot finds no ground, it
   backs off and stops;
4. **balancing** — onto the rocking platform, mode 6 keeps the body level.

:class:`Driver` is all an act needs; :mod:`server.attract` gives it the console.
"""

from __future__ import annotations

import math
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Protocol

from robot_core import fair_layout
from robot_core.messages import Mode, NavStatus, RobotState

__all__ = ["ACTS", "Act", "Driver", "point_ahead_on_path"]

GOAL_TIMEOUT_S = 60.0
GOAL_REACHED = "goal reached"
NO_PATH = "no path"
DROP_AHEAD_M = 1.2
"""How far along the planned path the replanning act's box lands: beyond the depth camera's
0.8 m blind near field (its near face ≈ 1.07 m from the body centre), so the robot sees it and
plans round it. At 0.6 m (before 2026-12-22) the box landed inside the blind field, where the
robot can only bump into it (seen on a quiet machine: "bumped into something", back off)."""
REPLAN_LEG_XY_M = (fair_layout.PATROL_XY_M[0], fair_layout.PATROL_XY_M[2])
"""The replanning act walks this leg (1.73 m across the booth): the patrol's own legs are
0.9-1.3 m, too short to drop a box beyond the blind near field and still walk round it."""
DROPPED_BOX_SIDE_M = 0.25
EDGE_SPEED_M_S = 0.06
EDGE_TIMEOUT_S = 30.0
BALANCE_HOLD_S = 20.0
TURN_RATE_RAD_S = 0.3
HEADING_TOLERANCE_RAD = 0.08


class Driver(Protocol):
    """Commands and observations of one robot (the console's, for the attract mode)."""

    def caption(self, text: str) -> None: ...
    async def mode(self, mode: Mode) -> None: ...
    async def goal(self, x_m: float, y_m: float) -> bool: ...
    async def cancel_goal(self) -> None: ...
    def teleop(self, forward_m_s: float = 0.0, yaw_rate_rad_s: float = 0.0) -> None: ...
    async def add_box(self, x_m: float, y_m: float, side_m: float) -> str | None: ...
    async def remove_box(self, name: str) -> None: ...
    def state(self) -> RobotState | None: ...
    def nav(self) -> NavStatus | None: ...
    def event_kinds_since(self, mark: int) -> tuple[int, list[str]]: ...
    async def sleep(self, seconds: float) -> None: ...


@dataclass(frozen=True)
class Act:
    name: str
    caption: str
    run: Callable[[Driver], Awaitable[None]]


def point_ahead_on_path(
    path_xy_m: tuple[tuple[float, float], ...], from_xy_m: tuple[float, float], ahead_m: float
) -> tuple[float, float] | None:
    """The point ``ahead_m`` along ``path_xy_m`` (a polyline starting near the robot) from
    its point closest to ``from_xy_m``; None when the path is shorter than that."""
    if len(path_xy_m) < 2:
        return None
    start = min(range(len(path_xy_m)), key=lambda i: math.dist(path_xy_m[i], from_xy_m))
    left = ahead_m
    for a, b in zip(path_xy_m[start:], path_xy_m[start + 1 :], strict=False):
        seg = math.dist(a, b)
        if seg >= left and seg > 0:
            t = left / seg
            return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
        left -= seg
    return None


async def _wait(d: Driver, done: Callable[[], bool], timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if done():
            return True
        await d.sleep(0.2)
    return done()


async def _go_to(d: Driver, xy: tuple[float, float], timeout_s: float = GOAL_TIMEOUT_S) -> bool:
    """Mode 5 to ``xy``; True once the nav status says this goal is reached."""
    if not await d.goal(*xy):
        return False
    await d.mode(Mode.PLANNING)
    seen_ours = False

    def done() -> bool:
        nonlocal seen_ours
        nav = d.nav()
        if nav is None:
            return False
        if nav.goal_xy_m is not None and math.dist(nav.goal_xy_m, xy) < 0.01:
            seen_ours = True  # not the last goal's "goal reached"
        return seen_ours and nav.status in (GOAL_REACHED, NO_PATH)

    await _wait(d, done, timeout_s)
    nav = d.nav()
    return seen_ours and nav is not None and nav.status == GOAL_REACHED


async def patrol(d: Driver) -> None:
    for xy in fair_layout.PATROL_XY_M:
        await _go_to(d, xy)


async def replanning(d: Driver) -> None:
    start, target = REPLAN_LEG_XY_M
    await _go_to(d, start)
    if not await d.goal(*target):
        return
    await d.mode(Mode.PLANNING)

    def path_ahead() -> tuple[float, float] | None:
        nav, state = d.nav(), d.state()
        if nav is None or state is None or not nav.path_xy_m:
            return None
        here = (state.pose_odom.x_m, state.pose_odom.y_m)
        return point_ahead_on_path(nav.path_xy_m, here, DROP_AHEAD_M)

    spot: tuple[float, float] | None = None
    end = time.monotonic() + 15.0
    while spot is None and time.monotonic() < end:
        spot = path_ahead()
        await d.sleep(0.2)
    if spot is None:
        return
    name = await d.add_box(spot[0], spot[1], DROPPED_BOX_SIDE_M)
    d.caption("Replanning: a box dropped in its path — it plans a new way round")
    await d.sleep(12.0)
    if name is not None:
        await d.remove_box(name)
        d.caption("Replanning: the box is gone — the short way is free again")
    await _go_to(d, target, timeout_s=40.0)


async def table_edge(d: Driver) -> None:
    await _go_to(d, fair_layout.EDGE_APPROACH_XY_M)
    await d.cancel_goal()  # reached or not (a time limit): mode 3 walks from here
    await d.mode(Mode.WALK)

    def facing_edge() -> bool:
        state = d.state()
        if state is None:
            return False
        yaw = math.atan2(math.sin(state.pose_odom.yaw_rad), math.cos(state.pose_odom.yaw_rad))
        if abs(yaw) < HEADING_TOLERANCE_RAD:
            d.teleop()
            return True
        d.teleop(yaw_rate_rad_s=-math.copysign(TURN_RATE_RAD_S, yaw))
        return False

    await _wait(d, facing_edge, 15.0)
    await d.mode(Mode.SENSOR_TOUCH)
    mark, _ = d.event_kinds_since(0)
    end = time.monotonic() + EDGE_TIMEOUT_S
    found = False
    while time.monotonic() < end and not found:
        d.teleop(forward_m_s=EDGE_SPEED_M_S)
        mark, kinds = d.event_kinds_since(mark)
        found = "no_ground" in kinds
        await d.sleep(0.1)
    d.teleop()
    if found:
        d.caption("Sensor touch: no ground under a front foot — it backed off and stopped")
    await d.sleep(4.0)
    await d.mode(Mode.WALK)
    end = time.monotonic() + 3.0
    while time.monotonic() < end:  # step back from the edge before the next act
        d.teleop(forward_m_s=-EDGE_SPEED_M_S)
        await d.sleep(0.1)
    d.teleop()


async def balancing(d: Driver) -> None:
    await _go_to(d, fair_layout.PLATFORM_CENTER_XY_M)
    await d.cancel_goal()
    await d.mode(Mode.BALANCING)
    await d.sleep(BALANCE_HOLD_S)
    await d.mode(Mode.WALK)


ACTS: tuple[Act, ...] = (
    Act("patrol", "Patrol: it plans its own way round the booth (mode 5, D* Lite)", patrol),
    Act("replanning", "Replanning: walking on while the world changes", replanning),
    Act(
        "table edge",
        "Sensor touch (mode 3): walking to the table edge — its feet feel for the ground",
        table_edge,
    ),
    Act("balancing", "Balancing (mode 6): the platform rocks, the body stays level", balancing),
)
