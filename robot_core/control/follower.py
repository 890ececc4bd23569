"""Path follower of thesis 3.13 with the rotation smoothing asked for in thesis 5.1.

Per step (10 Hz in the thesis, Table 3.2): if the current waypoint is closer than
``switch_distance_m``, aim for the next one; the heading error ``ε_θ`` to the waypoint drives a
proportional yaw-rate command; the robot walks forward only while ``|ε_θ|`` is below
``heading_gate_rad``. The yaw-rate command then passes a :class:`RotationFilter`, so a replan
that turns the waypoint around cannot flip the command from +max to −max in one step. The
hexapod is commanded like the thesis's: forward speed and rotation, no sideways walking.

Frames: poses and paths are in the world frame (x forward at start, y left, metres); yaw is
counter-clockwise from +x, radians; a positive yaw rate turns left. The follower knows nothing
of time: the caller passes ``dt`` (s).

Path input: a sequence of world ``(x, y)`` waypoints (or an ``(N, 2)`` array); ``None`` means the
planner reported no path (status ``NO_PATH``, the robot stops); an empty path means no goal
(``IDLE``). A path that differs from the previous call's is a replan: the waypoint search
restarts at the path point nearest the robot (a replanned path normally starts at the robot's
cell, so this is its first point), then the switching rule advances as usual. Stopping sets
forward speed to 0 at once; the yaw rate decays through the filter (at most
``max_yaw_accel_rad_s2``), so every output obeys the filter bound.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from robot_core.control.rotation_filter import RotationFilter, RotationFilterConfig
from robot_core.errors import ConfigError

PathInput = Sequence[tuple[float, float]] | npt.NDArray[np.float64] | None


class FollowerStatus(enum.Enum):
    """What the follower is doing."""

    FOLLOWING = "following"
    GOAL_REACHED = "goal_reached"
    NO_PATH = "no_path"
    IDLE = "idle"


@dataclass(frozen=True)
class FollowerConfig:
    """Parameters of the path follower.

    ``rate_hz`` is the thesis's path-following rate (Table 3.2); the thesis gives no numbers for
    the others, which are ours: switching distance 1.5 planning cells (less cuts corners into the
    margin), goal tolerance 1 cell, a
    heading gate of 20°, a slow PhantomX walk.
    """

    rate_hz: float = 10.0
    switch_distance_m: float = 0.15
    goal_tolerance_m: float = 0.1
    heading_gain_per_s: float = 1.5
    heading_gate_rad: float = math.radians(20.0)
    forward_speed_m_s: float = 0.08
    rotation: RotationFilterConfig = field(default_factory=RotationFilterConfig)

    def __post_init__(self) -> None:
        positive = (
            "rate_hz",
            "switch_distance_m",
            "goal_tolerance_m",
            "heading_gain_per_s",
            "heading_gate_rad",
            "forward_speed_m_s",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"follower.{name} must be finite and > 0, got {value}")
        if self.heading_gate_rad > math.pi:
            raise ConfigError("follower.heading_gate_rad must be <= pi")


@dataclass(frozen=True)
class FollowerOutput:
    """One follower command: forward speed (m/s, body x) and yaw rate (rad/s, CCW positive)."""

    forward_m_s: float
    yaw_rate_rad_s: float
    status: FollowerStatus
    waypoint_index: int
    heading_error_rad: float = 0.0
    distance_to_goal_m: float = 0.0


def wrap_angle(angle_rad: float) -> float:
    """Angle wrapped to [−π, π)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


class PathFollower:
    """Stateful waypoint follower; call :meth:`step` at ``config.rate_hz``."""

    def __init__(self, config: FollowerConfig | None = None) -> None:
        self.config = config if config is not None else FollowerConfig()
        self.rotation = RotationFilter(self.config.rotation)
        self._path: tuple[tuple[float, float], ...] = ()
        self._index = 0

    def reset(self) -> None:
        """Forget the path and zero the rotation state (mode change, e-stop)."""
        self._path = ()
        self._index = 0
        self.rotation.reset(0.0)

    def step(
        self,
        pose_x: float,
        pose_y: float,
        pose_yaw: float,
        path_world_xy: PathInput,
        dt: float,
    ) -> FollowerOutput:
        """Command for the pose ``(pose_x, pose_y)`` m, ``pose_yaw`` rad, after ``dt`` s."""
        if path_world_xy is None:
            return self._stop(FollowerStatus.NO_PATH, dt)
        path = _as_points(path_world_xy)
        if not path:
            return self._stop(FollowerStatus.IDLE, dt)
        if path != self._path:
            self._path = path
            self._index = _nearest(path, pose_x, pose_y)
        cfg = self.config
        last = len(path) - 1
        gx, gy = path[last]
        goal_dist = math.hypot(gx - pose_x, gy - pose_y)
        if goal_dist <= cfg.goal_tolerance_m:
            self._index = last
            return self._stop(FollowerStatus.GOAL_REACHED, dt, goal_dist)
        while self._index < last:
            wx, wy = path[self._index]
            if math.hypot(wx - pose_x, wy - pose_y) >= cfg.switch_distance_m:
                break
            self._index += 1
        wx, wy = path[self._index]
        error = wrap_angle(math.atan2(wy - pose_y, wx - pose_x) - pose_yaw)
        yaw_target = cfg.heading_gain_per_s * error
        yaw_rate = self.rotation.step(yaw_target, dt)
        forward = cfg.forward_speed_m_s if abs(error) < cfg.heading_gate_rad else 0.0
        return FollowerOutput(
            forward, yaw_rate, FollowerStatus.FOLLOWING, self._index, error, goal_dist
        )

    def _stop(self, status: FollowerStatus, dt: float, goal_dist: float = 0.0) -> FollowerOutput:
        yaw_rate = self.rotation.step(0.0, dt)
        return FollowerOutput(0.0, yaw_rate, status, self._index, 0.0, goal_dist)


def _nearest(path: tuple[tuple[float, float], ...], x: float, y: float) -> int:
    return min(range(len(path)), key=lambda i: math.hypot(path[i][0] - x, path[i][1] - y))


def _as_points(
    path: Sequence[tuple[float, float]] | npt.NDArray[np.float64],
) -> tuple[tuple[float, float], ...]:
    array = np.asarray(path, dtype=np.float64)
    if array.size == 0:
        return ()
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"path must be (N, 2) world x, y in metres, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError("path contains non-finite coordinates")
    return tuple((float(x), float(y)) for x, y in array)
