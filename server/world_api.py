"""REST routes of mode 5 and the sim: goals, dropped boxes, the map, the navigation status.

Goal and box commands go to robot-core as queries; the route answers with robot-core's
verdict: **200** accepted, **422** refused (with robot-core's reason, e.g. "goal … is outside
the map"), **409** refused because the e-stop is latched (a new goal; cancelling is allowed),
**404** robot not online, **504** no answer in time. The server only checks shape
and ranges; robot-core decides.
"""

from __future__ import annotations

import base64
import time
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Depends, HTTPException, Request
from pydantic import BaseModel, ConfigDict, Field

from hexapod.server.console import Console, NoAnswer, RobotNotFound
from hexapod.server.docs import message_schema
from hexapod.server.follow_camera import MAX_ORBIT_RAD_S
from hexapod.server.lease_api import SenderDep
from hexapod.server.mapview import data_url, depth_rgb, png, render_map
from hexapod.server.responses import (
    BoxAdded,
    BoxRemoved,
    DepthResponse,
    GoalAccepted,
    GoalCancelled,
    MapResponse,
    ResetDone,
    ViewOptionsResponse,
    errors,
    refusal_status,
)
from hexapod.server.validation import (
    BoxRequest,
    GoalRequest,
    InvalidRequest,
    box_command,
    cancel_goal_command,
    goal_command,
    remove_box_command,
)
from robot_core import codec
from robot_core.messages import ArrayBlob, Command, CommandReply, NavStatus, ResetCommand

router = APIRouter(prefix="/api")


def _console(request: Request) -> Console:
    console: Console = request.app.state.console
    return console


ConsoleDep = Annotated[Console, Depends(_console)]


def _online(console: Console, robot_id: str) -> None:
    try:
        console.require_online(robot_id)
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None


def _nav(console: Console, robot_id: str) -> NavStatus:
    """The robot's newest nav status; 503 before robot-core has sent one."""
    nav = console.directory.nav(robot_id)
    if nav is None:
        raise HTTPException(status_code=503, detail=f"robot {robot_id!r} has sent no nav yet")
    return nav


def _ask(console: Console, robot_id: str, command: Command, sender: str = "") -> CommandReply:
    """robot-core's answer to ``command``, as HTTP: 422 (409 while latched) with its reason
    when refused."""
    try:
        reply = console.request(robot_id, command, sender=sender)
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None
    except NoAnswer as exc:
        raise HTTPException(status_code=504, detail=str(exc)) from None
    if not reply.ok:
        raise HTTPException(
            status_code=refusal_status(reply), detail=reply.reason or "refused by robot-core"
        )
    return reply


def _build(builder: Any, *args: Any) -> Any:
    try:
        return builder(*args)
    except InvalidRequest as exc:
        raise HTTPException(status_code=422, detail=str(exc)) from None


@router.post(
    "/robots/{robot_id}/goal",
    summary="Set the mode-5 goal (robot-core checks it)",
    response_model=GoalAccepted,
    responses=errors(404, 409, 422, 504),
)
def set_goal(
    robot_id: str, body: GoalRequest, console: ConsoleDep, sender: SenderDep
) -> dict[str, Any]:
    _online(console, robot_id)
    command = _build(goal_command, body, console.directory.next_seq(), console.limits.commands)
    _ask(console, robot_id, command, sender)
    return {"robot_id": robot_id, "accepted": True, "goal_xy_m": [command.x_m, command.y_m]}


@router.delete(
    "/robots/{robot_id}/goal",
    summary="Cancel the mode-5 goal",
    response_model=GoalCancelled,
    responses=errors(404, 409, 422, 504),
)
def cancel_goal(robot_id: str, console: ConsoleDep, sender: SenderDep) -> dict[str, Any]:
    _online(console, robot_id)
    _ask(console, robot_id, cancel_goal_command(console.directory.next_seq()), sender)
    return {"robot_id": robot_id, "cancelled": True}


@router.post(
    "/robots/{robot_id}/sim/boxes",
    summary="Drop a box into the simulated world",
    response_model=BoxAdded,
    responses=errors(404, 409, 422, 504),
)
def add_box(
    robot_id: str, body: BoxRequest, console: ConsoleDep, sender: SenderDep
) -> dict[str, Any]:
    _online(console, robot_id)
    command = _build(box_command, body, console.directory.next_seq(), console.limits.commands)
    _ask(console, robot_id, command, sender)
    return {
        "robot_id": robot_id,
        "name": command.name,
        "center_m": list(command.center_m),
        "size_m": list(command.size_m),
    }


@router.post(
    "/robots/{robot_id}/reset",
    summary="Respawn the robot at a safe pose (sim only; robot-core refuses on real hardware)",
    response_model=ResetDone,
    responses=errors(404, 409, 422, 504),
)
def reset_robot(robot_id: str, console: ConsoleDep, sender: SenderDep) -> dict[str, Any]:
    _online(console, robot_id)
    command = ResetCommand(stamp_s=time.time(), seq=console.directory.next_seq())
    _ask(console, robot_id, command, sender)
    return {"robot_id": robot_id, "reset": True}


@router.delete(
    "/robots/{robot_id}/sim/boxes/{name}",
    summary="Remove a box from the sim",
    response_model=BoxRemoved,
    responses=errors(404, 409, 422, 504),
)
def remove_box(robot_id: str, name: str, console: ConsoleDep, sender: SenderDep) -> dict[str, Any]:
    _online(console, robot_id)
    limits = console.limits.commands
    command = _build(remove_box_command, name, console.directory.next_seq(), limits)
    _ask(console, robot_id, command, sender)
    return {"robot_id": robot_id, "removed": name}


def _blob(blob: ArrayBlob) -> dict[str, Any]:
    return {
        "data_b64": base64.b64encode(blob.data).decode(),
        "shape": list(blob.shape),
        "dtype": blob.dtype,
        "compression": blob.compression,
    }


@router.get(
    "/robots/{robot_id}/map",
    summary="The occupancy and planning maps",
    response_model=MapResponse,
    responses=errors(404, 503),
)
def get_map(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    update = console.directory.map(robot_id)
    if update is None:
        raise HTTPException(status_code=503, detail=f"robot {robot_id!r} has sent no map yet")
    picture = render_map(update)
    return {
        "robot_id": robot_id,
        "version": update.version,
        "stamp_s": update.stamp_s,
        "grid_min_m": -10.0,
        "occupancy": {**_blob(update.occupancy), "resolution_m": update.occupancy_resolution_m},
        "planning": {**_blob(update.planning), "resolution_m": update.planning_resolution_m},
        "floor": {
            "found": update.floor_found,
            "normal": list(update.floor_normal),
            "offset_m": update.floor_offset_m,
        },
        "picture": {"png": data_url(png(picture.image)), "bounds_m": list(picture.bounds_m)},
    }


@router.get(
    "/robots/{robot_id}/nav",
    summary="Mode 5: goal, path, trail and status",
    responses={**message_schema("NavStatus"), **errors(404, 503)},
)
def get_nav(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    result = codec.to_builtins(_nav(console, robot_id))
    assert isinstance(result, dict)
    return result


@router.get(
    "/robots/{robot_id}/depth",
    summary="The depth preview, colour-mapped (PNG)",
    response_model=DepthResponse,
    responses=errors(404, 503),
)
def get_depth(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    depth = console.directory.depth(robot_id)
    if depth is None:
        raise HTTPException(status_code=503, detail=f"robot {robot_id!r} has sent no depth yet")
    rgb, shown = depth_rgb(depth)
    return {
        "robot_id": robot_id,
        "png": data_url(png(rgb)),
        "min_range_m": depth.min_range_m,
        "max_range_m": depth.max_range_m,
        "shown_m": list(shown),
    }


class ViewOptions(BaseModel):
    """What a click on the 3D floor does, and whether the fitted floor is drawn."""

    model_config = ConfigDict(extra="forbid")
    click_tool: Literal["goal", "box"] | None = None
    show_floor_fit: bool | None = None
    follow: bool | None = None
    """The follow camera (default on)."""
    frame_robot: bool | None = None
    """True: point the camera at the robot now."""
    orbit_rad_s: float | None = Field(default=None, ge=-MAX_ORBIT_RAD_S, le=MAX_ORBIT_RAD_S)
    """A slow orbit of the following cameras about the robot (0: none; the kiosk view's)."""


@router.post(
    "/view3d",
    summary="Options of the 3D view (click tool, floor fit)",
    response_model=ViewOptionsResponse,
    responses=errors(422, 503),
)
def view_options(body: ViewOptions, request: Request) -> dict[str, Any]:
    view = request.app.state.view
    if view is None:
        raise HTTPException(status_code=503, detail="this server runs without the 3D view")
    if body.click_tool is not None:
        view.click_tool = body.click_tool
    if body.show_floor_fit is not None:
        view.show_floor_fit = body.show_floor_fit
    if body.follow is not None:
        view.follow = body.follow
    if body.orbit_rad_s is not None:
        view.orbit_rad_s = body.orbit_rad_s
    if body.frame_robot and not view.frame_robot():
        raise HTTPException(status_code=503, detail="no robot is drawn in the 3D view yet")
    return {
        "click_tool": view.click_tool,
        "show_floor_fit": view.show_floor_fit,
        "follow": view.follow,
        "orbit_rad_s": view.orbit_rad_s,
    }


@router.get(
    "/robots/{robot_id}/scene",
    summary="The simulated world: floor and boxes",
    responses={**message_schema("SceneInfo"), **errors(404, 503)},
)
def get_scene(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    scene = console.directory.scene(robot_id)
    if scene is None:
        raise HTTPException(status_code=503, detail=f"robot {robot_id!r} has no sim scene")
    result = codec.to_builtins(scene)
    assert isinstance(result, dict)
    return result
