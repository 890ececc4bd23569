"""Exploration (issue 14): "map the room" in mode 5 — POST to start it, GET for its progress
(from the robot's nav status), DELETE to stop it. robot-core walks to the nearest reachable
frontier (known free floor next to the unknown) until none is left, and says so in its nav
status. POST and DELETE are command routes: they depend on
:data:`~server.lease_api.SenderDep` (409 naming the holder while another client has the lease).
"""

from __future__ import annotations

import time
from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict

from hexapod.server.lease_api import SenderDep
from hexapod.server.responses import errors
from hexapod.server.validation import cancel_goal_command
from hexapod.server.world_api import ConsoleDep, _ask, _nav, _online
from robot_core.messages import GoalCommand

router = APIRouter(prefix="/api")


class ExploreRequest(BaseModel):
    """No options yet: a body is optional, and one with any field is refused (422) rather
    than ignored."""

    model_config = ConfigDict(extra="forbid")


class ExploreProgress(BaseModel):
    robot_id: str
    active: bool
    """An exploration is under way."""
    detail: str
    """Its progress in words ("to frontier 3 at (1.20, -0.40) m, 5 left", "done: …")."""
    frontier_goals: int
    frontiers_left: int
    known_free_m2: float
    """Known free floor connected to the robot, at the exploration's last look."""
    status: str
    """The navigator's status (``planning``, ``following``, ``goal reached``, …)."""


def explore_command(seq: int) -> GoalCommand:
    return GoalCommand(explore=True, stamp_s=time.time(), seq=seq)


@router.post(
    "/robots/{robot_id}/explore",
    summary="Map the room: walk to the nearest reachable frontier until none is left (mode 5)",
    response_model=ExploreProgress,
    responses=errors(404, 409, 422, 504),
)
def start_explore(
    robot_id: str, console: ConsoleDep, sender: SenderDep, body: ExploreRequest | None = None
) -> dict[str, Any]:
    _online(console, robot_id)
    _ask(console, robot_id, explore_command(console.directory.next_seq()), sender)
    return {
        "robot_id": robot_id,
        "active": True,
        "detail": "looking for the nearest frontier",
        "frontier_goals": 0,
        "frontiers_left": 0,
        "known_free_m2": 0.0,
        "status": "planning",
    }


@router.get(
    "/robots/{robot_id}/explore",
    summary="The exploration's progress (from the nav status)",
    response_model=ExploreProgress,
    responses=errors(404, 503),
)
def get_explore(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    nav = _nav(console, robot_id)
    return {
        "robot_id": robot_id,
        "active": nav.exploring,
        "detail": nav.explore_detail,
        "frontier_goals": nav.explore_goals,
        "frontiers_left": nav.explore_frontiers,
        "known_free_m2": nav.known_free_m2,
        "status": nav.status,
    }


@router.delete(
    "/robots/{robot_id}/explore",
    summary="Stop the exploration (and its current frontier goal)",
    responses=errors(404, 409, 504),
)
def stop_explore(robot_id: str, console: ConsoleDep, sender: SenderDep) -> dict[str, Any]:
    _online(console, robot_id)
    _ask(console, robot_id, cancel_goal_command(console.directory.next_seq()), sender)
    return {"robot_id": robot_id, "cancelled": True}
