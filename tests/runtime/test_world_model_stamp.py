"""A depth frame delivered after the tick it was captured in is placed at that tick's pose."""

from __future__ import annotations

import numpy as np

from robot_core.estimation.attitude import LEVEL
from robot_core.hardware import DepthImage, ImuReading, SensorFrame
from robot_core.odometry import Pose2
from robot_core.runtime.world_model import POSE_HISTORY_S, WorldModel

DT = 0.025
DEPTH = np.full((240, 320), 1.5, dtype=np.float32)


def _frame(stamp_s: float, depth_stamp_s: float | None = None) -> SensorFrame:
    return SensorFrame(
        stamp_s=stamp_s,
        joint_positions_rad=np.zeros(18),
        joint_velocities_rad_s=np.zeros(18),
        imu=ImuReading((0.0, 0.0, 0.0), (0.0, 0.0, 9.81)),
        foot_force_n=np.zeros(6),
        depth=None if depth_stamp_s is None else DepthImage(depth_stamp_s, DEPTH),
    )


def _submitted(world: WorldModel) -> list[object]:
    jobs: list[object] = []
    world.executor.submit = jobs.append  # type: ignore[method-assign]
    return jobs


def _walk(world: WorldModel, ticks: int, late_ticks: int | None) -> None:
    """The robot walks +x at 0.1 m/s; on the last tick a frame arrives captured
    ``late_ticks`` earlier (None: no frame)."""
    for k in range(ticks):
        last = k == ticks - 1
        depth_stamp = (k - late_ticks) * DT if last and late_ticks is not None else None
        world.integrate(_frame(k * DT, depth_stamp), Pose2(0.1 * k * DT, 0.0, 0.0), LEVEL)


def test_a_late_frame_gets_the_pose_of_the_tick_it_was_captured_in() -> None:
    world = WorldModel()
    jobs = _submitted(world)
    _walk(world, ticks=10, late_ticks=2)
    (job,) = jobs
    assert abs(job.pose.x_m - 0.1 * 7 * DT) < 1e-9  # type: ignore[attr-defined]
    assert abs(job.stamp_s - 7 * DT) < 1e-9  # type: ignore[attr-defined]


def test_a_frame_of_this_tick_gets_this_ticks_pose() -> None:
    """Control: a camera in step with the tick (the in-thread sim camera) is unchanged."""
    world = WorldModel()
    jobs = _submitted(world)
    _walk(world, ticks=10, late_ticks=0)
    (job,) = jobs
    assert abs(job.pose.x_m - 0.1 * 9 * DT) < 1e-9  # type: ignore[attr-defined]


def test_the_history_is_bounded_and_forgotten_on_a_reset() -> None:
    world = WorldModel()
    _submitted(world)
    _walk(world, ticks=200, late_ticks=None)
    kept = world._posed  # the bounded history
    assert kept[-1].stamp_s - kept[0].stamp_s <= POSE_HISTORY_S + 1e-9
    world.reset()
    assert not kept
