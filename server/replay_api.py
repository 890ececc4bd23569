"""Replay controls of the console: ``GET/POST /api/robots/{robot_id}/replay``.

A robot that is a recording played back (``hexapod replay``) has a timeline; any other robot
answers 404 here. Commands go to the replay as ``ReplayCommand`` queries.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, Depends, HTTPException, Request
from pydantic import BaseModel, Field

from hexapod.server.docs import message_schema
from hexapod.server.responses import errors
from robot_core import codec
from robot_core.bus.replay_client import ReplayWatcher
from robot_core.messages import ReplayAction, ReplayCommand

router = APIRouter(prefix="/api", tags=["replay"])

ANSWER_TIMEOUT_S = 2.0
_ACTIONS = {
    "play": ReplayAction.PLAY,
    "pause": ReplayAction.PAUSE,
    "seek": ReplayAction.SEEK,
    "speed": ReplayAction.SPEED,
}


class ReplayAccepted(BaseModel):
    ok: bool = Field(description="The replay carried the command out.")


class ReplayRequest(BaseModel):
    action: Literal["play", "pause", "seek", "speed"]
    position_s: float = Field(0.0, ge=0.0, description="seek: seconds from the start")
    speed: float = Field(1.0, ge=0.1, le=10.0, description="speed: playback rate")


def get_replays(request: Request) -> ReplayWatcher:
    replays: ReplayWatcher = request.app.state.replays
    return replays


ReplaysDep = Annotated[ReplayWatcher, Depends(get_replays)]


def _status(replays: ReplayWatcher, robot_id: str) -> dict[str, Any]:
    status = replays.status(robot_id)
    if status is None:
        raise HTTPException(404, f"robot {robot_id!r} is not a replay")
    out: dict[str, Any] = codec.to_builtins(status)  # type: ignore[assignment]
    return out


@router.get(
    "/robots/{robot_id}/replay",
    summary="Where a replayed recording is (404: live robot)",
    responses={**message_schema("ReplayStatus"), **errors(404)},
)
def replay_status(robot_id: str, replays: ReplaysDep) -> dict[str, Any]:
    return _status(replays, robot_id)


@router.post(
    "/robots/{robot_id}/replay",
    summary="Play, pause, seek or set the replay speed",
    response_model=ReplayAccepted,
    responses=errors(404, 409, 422, 504),
)
def replay_command(robot_id: str, body: ReplayRequest, replays: ReplaysDep) -> dict[str, Any]:
    _status(replays, robot_id)
    command = ReplayCommand(
        action=_ACTIONS[body.action], position_s=body.position_s, speed=body.speed
    )
    reply = replays.command(robot_id, command, ANSWER_TIMEOUT_S)
    if reply is None:
        raise HTTPException(504, f"replay {robot_id!r} did not answer in {ANSWER_TIMEOUT_S} s")
    if not reply.ok:
        raise HTTPException(409, reply.reason)
    return {"ok": True}
