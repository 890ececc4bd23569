"""The fleet overview: every robot the console knows, where it is and the path it walked.

:class:`Trail` is the pure part: it keeps a robot's odometry positions at least
:data:`TRAIL_STEP_M` apart (at most :data:`TRAIL_POINTS` of them). :class:`FleetTrails` feeds
one trail per robot from the :class:`RobotDirectory`'s state listener (tiny: one append under
a lock on the Zenoh thread). ``GET /api/fleet`` lists the robots with their pose, trail and —
in mode 5 — their planned path, for the page's overview map.

Positions are each robot's own odometry frame (``pose_odom``, trail and path alike). Robots in
separate simulated worlds all start at the origin, so the overview overlays their frames. A
robot in a shared world (``hexapod demo --shared-world``) says where its frame is in that
world (``SceneInfo.start_pose_world``), listed as ``start_world``: the page draws it there, so
the overview is then one map of the shared world.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from typing import Annotated, Any, Final

from fastapi import APIRouter, Depends, Request

from hexapod.server.console import Console
from robot_core.bus.remote import RobotDirectory

TRAIL_STEP_M: Final = 0.05
TRAIL_POINTS: Final = 600

XY = tuple[float, float]


class Trail:
    """Positions at least ``step_m`` apart, the newest ``max_points`` of them."""

    def __init__(self, step_m: float = TRAIL_STEP_M, max_points: int = TRAIL_POINTS) -> None:
        if step_m <= 0 or max_points < 2:
            raise ValueError(
                f"trail needs step_m > 0 and max_points ≥ 2, not {step_m}, {max_points}"
            )
        self._step_m = step_m
        self._points: deque[XY] = deque(maxlen=max_points)

    def add(self, x_m: float, y_m: float) -> bool:
        """Keep ``(x_m, y_m)`` if it is ``step_m`` or more from the last kept point."""
        if self._points:
            last_x, last_y = self._points[-1]
            if math.hypot(x_m - last_x, y_m - last_y) < self._step_m:
                return False
        self._points.append((x_m, y_m))
        return True

    def points(self) -> list[XY]:
        return list(self._points)


class FleetTrails:
    """One :class:`Trail` per robot, fed from the directory's states."""

    def __init__(self, directory: RobotDirectory) -> None:
        self._directory = directory
        self._lock = threading.Lock()
        self._trails: dict[str, Trail] = {}
        directory.add_listener(self._on_change)

    def _on_change(self, robot_id: str, what: str) -> None:
        if what != "state":
            return
        sample = self._directory.latest(robot_id)
        if sample is None:
            return
        pose = sample.state.pose_odom
        with self._lock:
            trail = self._trails.setdefault(robot_id, Trail())
            trail.add(pose.x_m, pose.y_m)

    def trail(self, robot_id: str) -> list[XY]:
        with self._lock:
            trail = self._trails.get(robot_id)
            return trail.points() if trail is not None else []

    def robots(self) -> list[str]:
        with self._lock:
            return sorted(self._trails)

    def close(self) -> None:
        self._directory.remove_listener(self._on_change)


router = APIRouter(prefix="/api")


def _parts(request: Request) -> tuple[Console, FleetTrails]:
    return request.app.state.console, request.app.state.fleet


PartsDep = Annotated[tuple[Console, FleetTrails], Depends(_parts)]


@router.get("/fleet", summary="Every robot seen: online, pose, walked trail and planned path")
def fleet(parts: PartsDep) -> dict[str, Any]:
    console, trails = parts
    directory = console.directory
    listed = []
    for robot_id in sorted(set(directory.online()) | set(trails.robots())):
        sample = directory.latest(robot_id)
        nav = directory.nav(robot_id)
        pose = sample.state.pose_odom if sample is not None else None
        scene = directory.scene(robot_id)
        start = scene.start_pose_world if scene is not None else None
        listed.append(
            {
                "robot_id": robot_id,
                "online": directory.is_online(robot_id),
                "mode": sample.state.mode if sample is not None else None,
                "pose_odom": None
                if pose is None
                else {"x_m": pose.x_m, "y_m": pose.y_m, "yaw_rad": pose.yaw_rad},
                "trail_xy_m": trails.trail(robot_id),
                "path_xy_m": [list(p) for p in nav.path_xy_m] if nav is not None else [],
                "goal_xy_m": list(nav.goal_xy_m) if nav is not None and nav.goal_xy_m else None,
                "start_world": None
                if start is None
                else {"x_m": start[0], "y_m": start[1], "yaw_rad": start[2]},
            }
        )
    shared = bool(listed) and all(r["start_world"] is not None for r in listed)
    frame = "shared world (odom placed by start_world)" if shared else "odom (each robot's own)"
    return {"frame": frame, "robots": listed}
