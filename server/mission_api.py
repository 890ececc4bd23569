"""Missions (issue 13): ordered waypoints for mode 5, optionally looping — POST to start one,
GET for its progress (from the robot's nav status), DELETE to cancel. robot-core checks every
waypoint as it checks a goal (422 with the reason, naming the waypoint). POST and DELETE are
command routes: they depend on :data:`~server.lease_api.SenderDep` (409 naming the holder
while another client has the lease)."""

from __future__ import annotations

import time
from typing import Any

from fastapi import APIRouter, HTTPException
from pydantic import BaseModel, ConfigDict, Field

from hexapod.server.lease_api import SenderDep
from hexapod.server.responses import errors
from hexapod.server.validation import InvalidRequest, cancel_goal_command
from hexapod.server.world_api import ConsoleDep, _ask, _nav, _online
from robot_core.messages import GoalCommand

router = APIRouter(prefix="/api")

MAX_WAYPOINTS = 100  # robot-core's robot_core.navigation.mission.MAX_WAYPOINTS checks it too


class MissionRequest(BaseModel):
    """Waypoints in the world frame (m), walked in order; ``loop`` starts over (a patrol)."""

    model_config = ConfigDict(extra="forbid")
    waypoints_xy_m: list[tuple[float, float]] = Field(examples=[[[1.0, 0.0], [1.0, 1.0]]])
    loop: bool = False
    tolerance_m: float | None = Field(default=None, description="as for a goal; default 0.3")


class MissionProgress(BaseModel):
    robot_id: str
    active: bool
    waypoints_xy_m: list[tuple[float, float]]
    index: int
    loop: bool
    laps: int
    visited: list[int]
    status: str
    detail: str


def mission_command(body: MissionRequest, seq: int, bound_m: float) -> GoalCommand:
    if not 1 <= len(body.waypoints_xy_m) <= MAX_WAYPOINTS:
        raise InvalidRequest(f"a mission needs 1 to {MAX_WAYPOINTS} waypoints")
    for k, (x, y) in enumerate(body.waypoints_xy_m):
        for name, v in (("x", x), ("y", y)):
            if not (abs(v) <= bound_m):  # also refuses NaN
                raise InvalidRequest(f"waypoint {k + 1}: {name} must be within ±{bound_m:g} m")
    if body.tolerance_m is not None and not 0 <= body.tolerance_m <= bound_m:
        raise InvalidRequest(f"tolerance_m must be within 0..{bound_m:g} m")
    x0, y0 = body.waypoints_xy_m[0]
    return GoalCommand(
        x_m=x0,
        y_m=y0,
        waypoints_xy_m=tuple((float(x), float(y)) for x, y in body.waypoints_xy_m),
        loop=body.loop,
        tolerance_m=body.tolerance_m,
        stamp_s=time.time(),
        seq=seq,
    )


@router.post(
    "/robots/{robot_id}/mission",
    summary="Start a mission: waypoints walked in order in mode 5, optionally looping",
    response_model=MissionProgress,
    responses=errors(404, 409, 422, 504),
)
def start_mission(
    robot_id: str, body: MissionRequest, console: ConsoleDep, sender: SenderDep
) -> dict[str, Any]:
    _online(console, robot_id)
    try:
        command = mission_command(
            body, console.directory.next_seq(), console.limits.commands.goal_max_abs_m
        )
    except InvalidRequest as exc:
        raise HTTPException(status_code=422, detail=str(exc)) from None
    _ask(console, robot_id, command, sender)
    return {
        "robot_id": robot_id,
        "active": True,
        "waypoints_xy_m": list(command.waypoints_xy_m),
        "index": 0,
        "loop": command.loop,
        "laps": 0,
        "visited": [],
        "status": "planning",
        "detail": "mission started",
    }


@router.get(
    "/robots/{robot_id}/mission",
    summary="The mission's progress (from the nav status)",
    response_model=MissionProgress,
    responses=errors(404, 503),
)
def get_mission(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    nav = _nav(console, robot_id)
    waypoints = list(nav.mission_waypoints_xy_m)
    return {
        "robot_id": robot_id,
        "active": bool(waypoints) and (nav.mission_loop or nav.mission_index < len(waypoints)),
        "waypoints_xy_m": waypoints,
        "index": nav.mission_index,
        "loop": nav.mission_loop,
        "laps": nav.mission_laps,
        "visited": list(nav.mission_visited),
        "status": nav.status,
        "detail": nav.detail,
    }


@router.delete(
    "/robots/{robot_id}/mission",
    summary="Cancel the mission (and its current goal)",
    responses=errors(404, 409, 504),
)
def cancel_mission(robot_id: str, console: ConsoleDep, sender: SenderDep) -> dict[str, Any]:
    _online(console, robot_id)
    _ask(console, robot_id, cancel_goal_command(console.directory.next_seq()), sender)
    return {"robot_id": robot_id, "cancelled": True}
