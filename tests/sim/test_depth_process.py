"""The depth camera rendered in its own process: the same frames as the in-thread camera (same
world, same seeded noise), delivered later with their capture stamps; boxes added and removed
at run time are mirrored; the control step no longer renders."""

from __future__ import annotations

import time

import numpy as np

from hexapod.sim import Box, create_hardware
from hexapod.sim.depth_process import ProcessDepthSensor
from robot_core.config import RobotConfig
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles
from robot_core.perception import CameraConfig

CONFIG = RobotConfig()
Q = standing_joint_angles(CONFIG)
SMALL = CameraConfig(width_px=80, height_px=60)
BOX = Box("crate", (1.6, 0.0, 0.15), (0.4, 0.4, 0.3))


def _frames(camera_process: bool, ticks: int) -> dict[float, np.ndarray]:
    """Depth frames by capture stamp over ``ticks`` ticks (a box dropped in view at tick 10,
    removed at tick 30); the process camera gets time to render each frame."""
    out: dict[float, np.ndarray] = {}
    with create_hardware(
        CONFIG, scene="empty", camera_config=SMALL, camera_process=camera_process
    ) as sim:
        frames = [sim.reset(Q, seed=3)]
        for k in range(ticks):
            if k == 10:
                sim.add_box(BOX.name, BOX.center_m, BOX.size_m)
            if k == 30:
                sim.remove_box(BOX.name)
            frames.append(sim.step(JointCommand(0.0, Q)))
            if camera_process:
                time.sleep(0.05)
        for _ in range(40):  # the last frames still rendering
            if not camera_process:
                break
            time.sleep(0.05)
            frames.append(sim.step(JointCommand(0.0, Q)))
        for frame in frames:
            if frame.depth is not None:
                out.setdefault(round(frame.depth.stamp_s, 6), frame.depth.depth_m)
        if camera_process:
            sensor = next(s for s in sim.sensors if isinstance(s, ProcessDepthSensor))
            assert sensor.skipped == 0 and sensor.failed == 0 and sensor.waits == 0
    return out


def test_the_process_camera_renders_the_in_thread_cameras_frames_late_with_their_stamps() -> None:
    inline = _frames(camera_process=False, ticks=40)
    relayed = _frames(camera_process=True, ticks=40)
    assert len(inline) == 11  # the reset frame, then every 4th tick
    assert set(inline) <= set(relayed)
    for stamp, depth in inline.items():
        assert np.array_equal(depth, relayed[stamp]), stamp
    # control: the box is in the frames between its drop and its removal, not before or after
    frames = [relayed[s] for s in sorted(inline)]

    def changed(a: np.ndarray, b: np.ndarray) -> float:  # share of pixels > 5 cm apart
        return float(np.mean(np.abs(a - b) > 0.05))

    # (the noise's dropouts alone change ≈ 7 % of the pixels from frame to frame)
    assert changed(frames[4], frames[0]) > 1.6 * changed(frames[10], frames[0])
    assert changed(frames[4], frames[0]) > 1.6 * changed(frames[1], frames[0])


def test_frames_of_the_process_camera_come_after_their_tick() -> None:
    with create_hardware(CONFIG, scene="empty", camera_config=SMALL, camera_process=True) as sim:
        first = sim.reset(Q, seed=0)
        assert first.depth is None  # rendering, not yet delivered
        late = None
        for _ in range(200):
            frame = sim.step(JointCommand(0.0, Q))
            if frame.depth is not None:
                late = frame
                break
            time.sleep(0.01)
        assert late is not None and late.depth is not None
        assert late.depth.stamp_s == first.stamp_s < late.stamp_s


def test_a_capture_waits_for_a_frame_still_rendering_so_none_is_lost() -> None:
    """Stepped faster than the renderer (no pause between ticks): the camera keeps 10 Hz of
    simulated time, waiting for the previous frame when it is a whole period behind."""
    with create_hardware(CONFIG, scene="empty", camera_process=True) as sim:
        frames = [sim.reset(Q, seed=0)] + [sim.step(JointCommand(0.0, Q)) for _ in range(80)]
        sensor = next(s for s in sim.sensors if isinstance(s, ProcessDepthSensor))
        stamps = [f.depth.stamp_s for f in frames if f.depth is not None]
        expected = [f.stamp_s for f in frames[0:-4:4]]  # every capture but the last one or two
        assert stamps[: len(expected) - 1] == expected[: len(expected) - 1]
        assert sensor.skipped == 0 and sensor.waits > 0
