"""The robot's world model: depth frames → occupancy and planning maps, and what modes ask of it.

Robot-core hands it every depth frame the hardware delivers (at the camera rate) with the
robot's pose — odometry by default, the simulator's ground truth when asked; the pure
:class:`~robot_core.mapping.DepthMapper` integrates it inside a worker core
(:mod:`robot_core.runtime.world_worker`) run inline, in a thread or in a process
(:mod:`robot_core.runtime.workers`). Modes read the newest immutable snapshot through the
small query methods here (the corridor check of modes 2 and 4, the planning map of mode 5);
:meth:`WorldModel.refresh` adopts a newer one at the start of each tick without waiting.
A frame that cannot be used (NaN, wrong shape, a non-finite pose) is counted and skipped;
it never stops the loop.
"""

from __future__ import annotations

import bisect
import dataclasses
import logging
import math
from collections import deque
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from robot_core.estimation import AttitudeEstimate
from robot_core.hardware import GroundTruth, SensorFrame
from robot_core.localisation import LocalisationConfig, LocalisationReport
from robot_core.mapping import DepthMapper, PerceptionConfig
from robot_core.mapping.pipeline import FrameReport
from robot_core.modes.behaviours import CorridorConfig
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose
from robot_core.rotations import quaternion_to_rpy
from robot_core.runtime.workers import Done, Executor, InlineExecutor, WorkerMode, make_executor
from robot_core.runtime.world_worker import (
    FrameJob,
    MapperCore,
    MapperFactory,
    MapSnapshot,
    empty_snapshot,
)

log = logging.getLogger(__name__)


POSE_HISTORY_S = 0.5
"""How far back the tick's poses are kept, to place a depth frame captured before its tick
(a camera that delivers frames late: the sim's rendering process, a real camera's driver)."""


class _Posed(NamedTuple):
    stamp_s: float
    odom: Pose2
    attitude: AttitudeEstimate
    truth: GroundTruth | None


def depth_of(frame: SensorFrame) -> npt.NDArray[np.float32] | None:
    """The depth image (H, W) in metres in this frame, or None when no new image came."""
    if frame.depth is None:
        return None
    return np.asarray(frame.depth.depth_m, dtype=np.float32)


class WorldModel:
    """The tick's view of the map: the newest :class:`MapSnapshot` of the mapping worker.

    ``workers`` picks where the depth → map pipeline runs (:class:`WorkerMode`): ``INLINE``
    integrates each frame inside :meth:`integrate` (the old in-tick path, deterministic);
    ``THREAD`` / ``PROCESS`` hand the newest frame to a worker and return at once — the
    queries below then answer from the newest snapshot the worker published.
    """

    def __init__(
        self,
        perception: PerceptionConfig | None = None,
        body_height_m: float = 0.09,
        use_ground_truth: bool = False,
        seed: int = 0,
        workers: WorkerMode = WorkerMode.INLINE,
        localisation: LocalisationConfig | None = None,
    ) -> None:
        self.config = perception or PerceptionConfig()
        self.body_height_m = body_height_m
        self.use_ground_truth = use_ground_truth
        self.workers = workers
        loc = localisation or LocalisationConfig()
        # Ground truth needs no correcting: localisation is for the pose robot-core estimates.
        self.localisation = dataclasses.replace(loc, enabled=loc.enabled and not use_ground_truth)
        self.executor: Executor[FrameJob, MapSnapshot] = make_executor(
            workers,
            MapperFactory(
                self.config,
                seed,
                compress=workers is not WorkerMode.INLINE,
                localisation=self.localisation,
            ),
            "world-model",
        )
        self.version = 0
        """Bumped whenever the tick adopts a changed snapshot (and on reset)."""
        self.epoch = 0
        self._adopted: Done[MapSnapshot] | None = None
        self.snapshot: MapSnapshot = empty_snapshot(DepthMapper(self.config), 0)
        self.frames_submitted = 0
        self._posed: deque[_Posed] = deque()
        """The poses of the last :data:`POSE_HISTORY_S` of ticks, oldest first."""
        self._marks: list[tuple[float, float]] = []
        self._marks_left = 0

    @property
    def mapper(self) -> DepthMapper:
        """The inline worker's mapper (scenarios' plots); not reachable in a worker."""
        if not isinstance(self.executor, InlineExecutor):
            raise RuntimeError("the depth mapper runs in a worker: read the snapshot instead")
        core: MapperCore = self.executor.core  # type: ignore[assignment]
        return core.mapper

    @property
    def frames(self) -> int:
        return self.snapshot.frames

    @property
    def bad_frames(self) -> int:
        return self.snapshot.bad_frames

    @property
    def last_report(self) -> FrameReport | None:
        return self.snapshot.report

    @property
    def last_depth(self) -> npt.NDArray[np.float32] | None:
        return self.snapshot.depth_m

    @property
    def localisation_report(self) -> LocalisationReport:
        """How the newest frame was placed (its correction ``T_map_odom``, confidence)."""
        return self.snapshot.localisation

    def map_pose(self, odom: Pose2) -> Pose2:
        """The map pose of the current odometry pose: the newest frame's correction applied
        (a frame older than the tick is fine: the correction, not the pose, is carried)."""
        return self.snapshot.localisation.map_pose(odom)

    def mark_obstacle(self, points_xy_m: list[tuple[float, float]]) -> None:
        """Obstacle points (map frame) to go into the map with the next depth frame."""
        self._marks.extend(points_xy_m)
        self._marks_left = 1 if isinstance(self.executor, InlineExecutor) else 4

    def reset(self) -> None:
        self._marks = []
        self._posed.clear()
        self._marks_left = 0
        self.epoch += 1
        self.version += 1
        self.snapshot = empty_snapshot(DepthMapper(self.config), self.epoch)
        if isinstance(self.executor, InlineExecutor):
            core: MapperCore = self.executor.core  # type: ignore[assignment]
            core.reset(self.epoch)

    def close(self) -> None:
        self.executor.close()

    def pose_for(
        self, truth: GroundTruth | None, odom: Pose2, attitude: AttitudeEstimate
    ) -> BodyPose:
        """The camera's body pose: odometry's x, y, yaw and the estimated roll and pitch (or,
        with ``use_ground_truth``, the simulator's true pose — a sim-only comparison)."""
        if self.use_ground_truth and truth is not None:
            roll, pitch, yaw = quaternion_to_rpy(truth.quaternion_xyzw)
            x, y, z = truth.position_m
            return BodyPose(x, y, yaw, z, roll, pitch)
        return BodyPose.from_attitude(
            odom.x_m, odom.y_m, odom.yaw_rad, attitude.quaternion_xyzw, self.body_height_m
        )

    def integrate(self, frame: SensorFrame, odom: Pose2, attitude: AttitudeEstimate) -> None:
        """Hand the frame's depth image, if it has one, to the mapper (inline: integrate it
        now; worker: replace any frame the worker has not started, return at once). Called
        every tick: the image is placed at the pose of the tick it was captured in."""
        self._remember(_Posed(frame.stamp_s, odom, attitude, frame.ground_truth))
        depth = depth_of(frame)
        if depth is None:
            return
        assert frame.depth is not None
        self.frames_submitted += 1
        posed = self._posed_at(frame.depth.stamp_s)
        pose = self.pose_for(posed.truth, posed.odom, posed.attitude)
        # A worker drops a job it has not started when a newer one comes: the marks ride on
        # the next few jobs so that one of them surely gets integrated (hits saturate).
        marks = tuple(self._marks)
        self._marks_left -= 1
        if self._marks_left <= 0:
            self._marks = []
        self.executor.submit(FrameJob(self.epoch, depth, pose, frame.depth.stamp_s, marks))
        self.refresh()

    def _remember(self, posed: _Posed) -> None:
        history = self._posed
        if history and posed.stamp_s < history[-1].stamp_s:
            history.clear()  # the backend's clock went back: a reset
        history.append(posed)
        while history[0].stamp_s < posed.stamp_s - POSE_HISTORY_S:
            history.popleft()

    def _posed_at(self, stamp_s: float) -> _Posed:
        """The remembered tick nearest ``stamp_s`` (the newest for a frame of this tick)."""
        history = self._posed
        stamps = [p.stamp_s for p in history]
        i = bisect.bisect_left(stamps, stamp_s)
        near = [k for k in (i - 1, i) if 0 <= k < len(history)]
        return history[min(near, key=lambda k: abs(stamps[k] - stamp_s))]

    def refresh(self) -> bool:
        """Adopt the worker's newest snapshot, if it is new (a reference read, never waits).
        Returns whether the map changed."""
        done = self.executor.latest()
        if done is None or done is self._adopted:
            return False
        self._adopted = done
        if done.result.epoch != self.epoch:
            return False  # made before a reset
        self.snapshot = done.result
        if done.result.changed:
            self.version += 1
        return done.result.changed

    # --- queries --------------------------------------------------------------------------

    def planning_map(self) -> npt.NDArray[np.uint8]:
        """The 200 × 200 planning map (``PlanCell`` codes) of the newest snapshot (read-only)."""
        return self.snapshot.planning

    def occupancy_states(self) -> npt.NDArray[np.uint8]:
        return self.snapshot.occupancy

    def _occupied_centres(self) -> npt.NDArray[np.float64]:
        """World xy of every occupied cell (computed once per frame by the worker)."""
        return self.snapshot.occupied_xy_m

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
