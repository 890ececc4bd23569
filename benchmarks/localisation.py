"""Per-frame cost of localisation against the map (issue 14; target ≤ 10 ms at 320×240).

The synthetic room of :mod:`benchmarks.mapping` is ray cast at a row of true poses; the map is
first built from them, then every timed frame is handed to the localiser with odometry 6 cm
and 1.5° off the truth. Timed: the localisation step alone (scan thinning, likelihood field,
correlative search, fusion: ``LocalisationReport.match_s``), the whole frame with it, and the
whole frame with localisation off. Times are the process's CPU time (``time.process_time``,
all threads; on a shared machine wall time also counts waits for a core) and wall time. The
tick's own share is one pose composition per tick (``WorldModel.map_pose``), timed too: the
match runs in the perception worker, not the tick.
``python -m hexapod.benchmarks.localisation`` prints median / p95 ms and the pose error.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np

from hexapod.benchmarks.mapping import ROOM
from robot_core.localisation import LocalisationConfig, LocalisingMapper
from robot_core.localisation.localiser import LocalisationReport, LocalisationStatus
from robot_core.mapping import DepthMapper, PerceptionConfig
from robot_core.odometry import Pose2
from robot_core.perception import BodyPose, CameraConfig
from robot_core.perception.synthetic_depth import render_depth

TARGET_MS = 10.0


def _poses(n: int) -> list[BodyPose]:
    return [
        BodyPose(x_m=0.03 * i, y_m=0.01 * i, yaw_rad=0.15 * math.sin(0.4 * i)) for i in range(n)
    ]


def _case(
    enabled: bool, frames: int
) -> tuple[list[float], list[float], list[float], list[float], list[float]]:
    cam = CameraConfig()
    cfg = PerceptionConfig(camera=cam)
    truth = _poses(10)
    depths = [render_depth(cam, p.T_world_body() @ cam.T_body_camera(), ROOM) for p in truth]
    loc = LocalisingMapper(
        DepthMapper(cfg, seed=0), LocalisationConfig(enabled=enabled, matching=True)
    )
    for pose, depth in zip(truth, depths, strict=True):  # the map, from the true poses
        loc.process(depth, pose)
    match_ms: list[float] = []
    match_cpu_ms: list[float] = []
    frame_ms: list[float] = []
    frame_cpu_ms: list[float] = []
    errors: list[float] = []
    for i in range(frames):
        k = i % len(truth)
        t = truth[k]
        loc.filter.reset()  # each timed frame starts from the same odometry offset
        loc.filter.covariance = np.diag([0.05**2, 0.05**2, math.radians(2.0) ** 2])
        odom = BodyPose(t.x_m + 0.06, t.y_m - 0.03, t.yaw_rad + math.radians(1.5), t.z_m)
        t0, c0 = time.perf_counter(), time.process_time()
        loc.process(depths[k], odom)
        frame_ms.append((time.perf_counter() - t0) * 1e3)
        frame_cpu_ms.append((time.process_time() - c0) * 1e3)
        match_ms.append(loc.last.match_s * 1e3)
        match_cpu_ms.append(loc.last.match_cpu_s * 1e3)
        estimate = loc.last.map_pose(Pose2(odom.x_m, odom.y_m, odom.yaw_rad))
        errors.append(math.hypot(estimate.x_m - t.x_m, estimate.y_m - t.y_m))
    return match_ms, match_cpu_ms, frame_ms, frame_cpu_ms, errors


def _tick_share_us(n: int = 20_000) -> float:
    report = LocalisationReport(
        LocalisationStatus.MATCHED, Pose2(0.05, -0.02, 0.01), 0.01, 0.001, 0.9, True, 100
    )
    odom = Pose2(1.0, 0.5, 0.3)
    t0 = time.perf_counter()
    for _ in range(n):
        report.map_pose(odom)
    return (time.perf_counter() - t0) / n * 1e6


def _stats(values: list[float]) -> dict[str, float]:
    a = np.asarray(values)
    return {
        "median": round(float(np.median(a)), 3),
        "p95": round(float(np.percentile(a, 95)), 3),
    }


def run(quick: bool = False) -> dict[str, Any]:
    frames = 20 if quick else 100
    match_ms, match_cpu_ms, frame_on_ms, frame_on_cpu_ms, errors = _case(True, frames)
    _, _, frame_off_ms, frame_off_cpu_ms, off_errors = _case(False, frames)
    match = _stats(match_cpu_ms)
    return {
        "frames": frames,
        "camera": "320x240",
        "target_median_ms": TARGET_MS,
        "localisation_step_cpu_ms": match,
        "localisation_step_wall_ms": _stats(match_ms),
        "frame_with_localisation_cpu_ms": _stats(frame_on_cpu_ms),
        "frame_without_localisation_cpu_ms": _stats(frame_off_cpu_ms),
        "frame_with_localisation_wall_ms": _stats(frame_on_ms),
        "frame_without_localisation_wall_ms": _stats(frame_off_ms),
        "pose_error_m": _stats(errors),
        "pose_error_off_m": _stats(off_errors),
        "tick_share_us": round(_tick_share_us(), 3),
        "meets_target": bool(match["median"] <= TARGET_MS),
    }


def main() -> int:
    res = run(quick="--quick" in sys.argv)
    print(f"localisation per frame, {res['frames']} frames, {res['camera']} (synthetic room)")
    for key in (
        "localisation_step_cpu_ms",
        "localisation_step_wall_ms",
        "frame_with_localisation_cpu_ms",
        "frame_without_localisation_cpu_ms",
        "frame_with_localisation_wall_ms",
        "frame_without_localisation_wall_ms",
        "pose_error_m",
        "pose_error_off_m",
    ):
        r = res[key]
        print(f"{key:32s} median {r['median']:8.3f}  p95 {r['p95']:8.3f}")
    print(f"tick's share (one pose composition): {res['tick_share_us']:.2f} µs")
    verdict = "meets" if res["meets_target"] else "MISSES"
    print(f"localisation step's median CPU time {verdict} the {TARGET_MS:.0f} ms target")
    return 0 if res["meets_target"] else 1


if __name__ == "__main__":
    sys.exit(main())
