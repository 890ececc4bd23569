"""The robot's world model: depth frames → occupancy and planning maps, and what modes ask of it.

Wraps the pure :class:`~robot_core.mapping.DepthMapper`: robot-core hands it every depth
frame the hardware delivers (at the camera rate) with the robot's pose — odometry by
default, the simulator's ground truth when asked — and modes read the result through the
small query methods here (the corridor check of mode 2, the planning map of mode 5).
A frame that cannot be used (NaN, wrong shape, a non-finite pose) is counted and skipped;
it never stops the loop.
"""

from __future__ import annotations

import logging
import math

import numpy as np
import numpy.typing as npt

from robot_core.estimation import AttitudeEstimate
from robot_core.hardware import SensorFrame
from robot_core.mapping import OCCUPANCY_GRID, DepthMapper, PerceptionConfig
from robot_core.mapping.pipeline import FrameReport
from robot_core.modes.behaviours import CorridorConfig
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose
from robot_core.rotations import quaternion_to_rpy

log = logging.getLogger(__name__)


def depth_of(frame: SensorFrame) -> npt.NDArray[np.float32] | None:
    """The depth image (H, W) in metres in this frame, or None when no new image came."""
    if frame.depth is None:
        return None
    return np.asarray(frame.depth.depth_m, dtype=np.float32)


class WorldModel:
    def __init__(
        self,
        perception: PerceptionConfig | None = None,
        body_height_m: float = 0.09,
        use_ground_truth: bool = False,
        seed: int = 0,
    ) -> None:
        self.config = perception or PerceptionConfig()
        self.body_height_m = body_height_m
        self.use_ground_truth = use_ground_truth
        self.mapper = DepthMapper(self.config, seed=seed)
        self.version = 0
        self.frames = 0
        self.bad_frames = 0
        self.last_report: FrameReport | None = None
        self.last_depth: npt.NDArray[np.float32] | None = None
        self._plan_cache: tuple[int, npt.NDArray[np.uint8]] | None = None
        self._occupied_cache: tuple[int, npt.NDArray[np.float64]] | None = None

    def reset(self) -> None:
        self.mapper.reset()
        self.version += 1
        self.last_report = None
        self._plan_cache = None

    def pose_for(self, frame: SensorFrame, odom: Pose2, attitude: AttitudeEstimate) -> BodyPose:
        """The camera's body pose: odometry's x, y, yaw and the estimated roll and pitch (or,
        with ``use_ground_truth``, the simulator's true pose — a sim-only comparison)."""
        truth = frame.ground_truth
        if self.use_ground_truth and truth is not None:
            roll, pitch, yaw = quaternion_to_rpy(truth.quaternion_xyzw)
            x, y, z = truth.position_m
            return BodyPose(x, y, yaw, z, roll, pitch)
        return BodyPose.from_attitude(
            odom.x_m, odom.y_m, odom.yaw_rad, attitude.quaternion_xyzw, self.body_height_m
        )

    def integrate(
        self, frame: SensorFrame, odom: Pose2, attitude: AttitudeEstimate
    ) -> FrameReport | None:
        """Fold the frame's depth image, if it has one, into the map."""
        depth = depth_of(frame)
        if depth is None:
            return None
        self.frames += 1
        try:
            report = self.mapper.process(depth, self.pose_for(frame, odom, attitude))
        except ValueError as exc:
            self.bad_frames += 1
            log.warning("depth frame skipped: %s", exc)
            return None
        if report.skipped:
            self.bad_frames += 1
        self.last_report = report
        self.last_depth = depth
        self.version += 1
        return report

    # --- queries --------------------------------------------------------------------------

    def planning_map(self) -> npt.NDArray[np.uint8]:
        """The 200 × 200 planning map (``PlanCell`` codes), cached per map version."""
        if self._plan_cache is None or self._plan_cache[0] != self.version:
            self._plan_cache = (self.version, self.mapper.planning_map())
        return self._plan_cache[1]

    def occupancy_states(self) -> npt.NDArray[np.uint8]:
        return np.asarray(self.mapper.map.states(), dtype=np.uint8)

    def _occupied_centres(self) -> npt.NDArray[np.float64]:
        """World xy of every occupied cell, cached per map version (modes ask every tick)."""
        if self._occupied_cache is None or self._occupied_cache[0] != self.version:
            occupied = np.argwhere(self.mapper.map.occupied())
            self._occupied_cache = (self.version, OCCUPANCY_GRID.cell_to_world(occupied))
        return self._occupied_cache[1]

    def obstacle_ahead(self, pose: Pose2, corridor: CorridorConfig) -> bool:
        """Whether an occupied cell lies in the corridor ahead of the robot (map frame).

        Uses the map, not just the current image, so an obstacle that went into the camera's
        blind near field still counts until a ray clears it.
        """
        centres = self._occupied_centres()
        if centres.size == 0:
            return False
        dx = centres[:, 0] - pose.x_m
        dy = centres[:, 1] - pose.y_m
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        ahead = c * dx + s * dy
        left = -s * dx + c * dy
        inside = (
            (ahead >= corridor.start_m)
            & (ahead <= corridor.distance_m)
            & (np.abs(left) <= corridor.half_width_m)
        )
        return bool(inside.any())


__all__ = ["WorldModel", "depth_of"]
