"""The world model in the 3D view: the map on the floor, path, trail, goal, the fitted floor,
and clicks on the floor (set the goal or drop a box, forwarded to robot-core as commands).

The map is an image texture lying on the floor (z ≈ 0), redrawn at most :data:`MAP_HZ`; the
planned path and the walked trail are line segments just above it; the goal is a marker; a
mission's waypoints are numbered markers joined by their route (as on the page's map).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import viser

from hexapod.server.mapview import render_map
from robot_core.bus.remote import RobotDirectory
from robot_core.messages import MapUpdate, NavStatus

log = logging.getLogger(__name__)

MAP_HZ = 2.0
"""Texture updates per second (≤ 5 Hz; each is a re-upload, costly in software WebGL)."""
MAP_Z_M = 0.002
PATH_Z_M = 0.012
PATH_RGB = (37, 99, 235)
TRAIL_RGB = (16, 185, 129)
GOAL_RGB = (220, 38, 38)
FLOOR_FIT_RGB = (59, 130, 246)
WAYPOINT_RGB = {"visited": (148, 163, 184), "current": (245, 158, 11), "ahead": PATH_RGB}
"""A mission waypoint's colour: reached already (grey), walked to now (amber), still ahead."""
MISSION_ROUTE_RGB = (250, 204, 21)

Point = tuple[float, float]


def floor_hit(
    origin: Sequence[float] | None, direction: Sequence[float] | None
) -> tuple[float, float] | None:
    """Where the ray ``origin + t·direction`` (t > 0) meets the floor z = 0, if it does."""
    if origin is None or direction is None:
        return None
    oz, dz = float(origin[2]), float(direction[2])
    if abs(dz) < 1e-9:
        return None
    t = -oz / dz
    if t <= 0 or not math.isfinite(t):
        return None
    return (float(origin[0]) + t * float(direction[0]), float(origin[1]) + t * float(direction[1]))


def polyline_segments(points: Sequence[Point], z_m: float) -> npt.NDArray[np.float32]:
    """(N−1, 2, 3) segments joining consecutive points at height ``z_m``."""
    if len(points) < 2:
        return np.zeros((0, 2, 3), dtype=np.float32)
    xyz = np.array([(x, y, z_m) for x, y in points], dtype=np.float32)
    return np.stack([xyz[:-1], xyz[1:]], axis=1)


def rotation_z_to(normal: Sequence[float]) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) turning +z onto the unit vector ``normal``."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / (np.linalg.norm(n) or 1.0)
    if n[2] < 0:
        n = -n
    axis = np.cross((0.0, 0.0, 1.0), n)
    s = float(np.linalg.norm(axis))
    angle = math.atan2(s, float(n[2]))
    if s < 1e-12:
        return (1.0, 0.0, 0.0, 0.0)
    axis /= s
    h = math.sin(angle / 2)
    return (math.cos(angle / 2), float(axis[0] * h), float(axis[1] * h), float(axis[2] * h))


@dataclass(frozen=True)
class WaypointMarker:
    """One mission waypoint as the 3D view draws it."""

    number: int
    """1-based, as the page numbers them."""
    xy_m: Point
    state: str
    """``visited``, ``current`` or ``ahead`` (a key of :data:`WAYPOINT_RGB`)."""


def mission_markers(nav: NavStatus) -> list[WaypointMarker]:
    """The markers of ``nav``'s mission (none without one). On a looping mission a waypoint
    counts as visited when it was reached on the current lap."""
    points = nav.mission_waypoints_xy_m
    index = nav.mission_index
    markers = []
    for i, xy in enumerate(points):
        if i == index:
            state = "current"
        elif i < index:
            state = "visited"
        else:
            state = "ahead"
        markers.append(WaypointMarker(i + 1, (float(xy[0]), float(xy[1])), state))
    return markers


def mission_route(nav: NavStatus) -> list[Point]:
    """The polyline joining the mission's waypoints in order (closed on a looping mission)."""
    points = [(float(x), float(y)) for x, y in nav.mission_waypoints_xy_m]
    if nav.mission_loop and len(points) > 2:
        points.append(points[0])
    return points


class WorldDrawing:
    """Scene nodes of one robot's world model, updated from the directory."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._map_key: object = None
        self._map_at = 0.0
        self._nav_key: object = None
        self._floor_key: object = None
        self.map_image: viser.ImageHandle | None = None
        self.goal_xy: Point | None = None
        self._mission_key: object = None

    def update(
        self, directory: RobotDirectory, robot_id: str, pose_xy: Point | None, show_floor: bool
    ) -> None:
        update = directory.map(robot_id)
        if update is not None:
            self._draw_map(update)
            self._draw_floor_fit(update if show_floor else None, pose_xy)
        nav = directory.nav(robot_id)
        if nav is not None:
            self._draw_nav(nav)

    def _draw_map(self, update: MapUpdate) -> None:
        key = (update.seq, update.stamp_s, update.version)
        now = time.monotonic()
        if key == self._map_key or now - self._map_at < 1.0 / MAP_HZ:
            return
        self._map_key, self._map_at = key, now
        picture = render_map(update)
        x0, y0, x1, y1 = picture.bounds_m
        self.map_image = self.server.scene.add_image(
            "/world/map",
            picture.image[..., :3],
            render_width=x1 - x0,
            render_height=y1 - y0,
            format="png",
            position=((x0 + x1) / 2, (y0 + y1) / 2, MAP_Z_M),
            cast_shadow=False,
            receive_shadow=False,
        )

    def _draw_nav(self, nav: NavStatus) -> None:
        key = (nav.seq, nav.stamp_s)
        if key == self._nav_key:
            return
        self._nav_key = key
        scene = self.server.scene
        self._draw_polyline("/world/path", nav.path_xy_m, PATH_RGB, PATH_Z_M)
        self._draw_polyline("/world/trail", nav.trail_xy_m, TRAIL_RGB, PATH_Z_M - 0.004)
        self._draw_mission(nav)
        goal = nav.goal_xy_m
        if goal != self.goal_xy:
            self.goal_xy = goal
            scene.remove_by_name("/world/goal")
            if goal is not None:
                scene.add_frame("/world/goal", show_axes=False, position=(goal[0], goal[1], 0.0))
                # Smaller than the robot (0.25 m body, 0.1 m high): a marker, not a landmark.
                scene.add_cylinder(
                    "/world/goal/pole", radius=0.005, height=0.12, color=GOAL_RGB,
                    position=(0.0, 0.0, 0.06),
                )  # fmt: skip
                scene.add_cylinder(
                    "/world/goal/disc", radius=0.05, height=0.004, color=GOAL_RGB,
                    opacity=0.5, position=(0.0, 0.0, 0.003),
                )  # fmt: skip
                scene.add_icosphere(
                    "/world/goal/head", radius=0.015, color=GOAL_RGB, position=(0.0, 0.0, 0.12)
                )

    def _draw_polyline(
        self,
        name: str,
        points: Sequence[Point],
        rgb: tuple[int, int, int],
        z_m: float,
        thickness_px: float = 4.0,
    ) -> None:
        """``points`` joined by lines of one colour at height ``z_m`` as node ``name``; the
        node removed when there is no segment to draw."""
        segments = polyline_segments(points, z_m)
        if len(segments) == 0:
            self.server.scene.remove_by_name(name)
            return
        colors = np.broadcast_to(np.array(rgb, dtype=np.uint8), segments.shape).copy()
        self.server.scene.add_line_segments(
            name, segments, colors, thickness=thickness_px, thickness_units="screen"
        )

    def _draw_mission(self, nav: NavStatus) -> None:
        key = (nav.mission_waypoints_xy_m, nav.mission_index, nav.mission_loop)
        if key == self._mission_key:
            return
        self._mission_key = key
        scene = self.server.scene
        scene.remove_by_name("/world/mission")
        markers = mission_markers(nav)
        if not markers:
            return
        scene.add_frame("/world/mission", show_axes=False)
        self._draw_polyline(
            "/world/mission/route", mission_route(nav), MISSION_ROUTE_RGB, PATH_Z_M + 0.004, 2.5
        )
        for marker in markers:
            name = f"/world/mission/waypoint_{marker.number}"
            x, y = marker.xy_m
            scene.add_icosphere(
                name, radius=0.03, color=WAYPOINT_RGB[marker.state], position=(x, y, 0.03)
            )
            scene.add_label(
                f"{name}/number", str(marker.number), position=(0.0, 0.0, 0.07),
                anchor="bottom-center", font_screen_scale=1.4,
            )  # fmt: skip

    def _draw_floor_fit(self, update: MapUpdate | None, pose_xy: Point | None) -> None:
        if update is None or not update.floor_found or pose_xy is None:
            if self._floor_key is not None:
                self.server.scene.remove_by_name("/world/floor_fit")
                self._floor_key = None
            return
        key = (update.seq, round(pose_xy[0], 2), round(pose_xy[1], 2))
        if key == self._floor_key:
            return
        self._floor_key = key
        nx, ny, nz = update.floor_normal
        x, y = pose_xy
        z = -(update.floor_offset_m + nx * x + ny * y) / nz if abs(nz) > 1e-6 else 0.0
        self.server.scene.add_box(
            "/world/floor_fit",
            color=FLOOR_FIT_RGB,
            dimensions=(1.2, 1.2, 0.004),
            opacity=0.35,
            wxyz=rotation_z_to(update.floor_normal),
            position=(x, y, z + 0.006),
            cast_shadow=False,
        )


def run_in_thread(target: object, *args: object) -> None:
    """Run a blocking click action away from Viser's callback thread."""
    if callable(target):
        threading.Thread(target=target, args=args, daemon=True, name="view3d-click").start()
