"""Per-frame time from depth image to updated planning map (issue 4; target ≤ 10 ms median).

A synthetic room (walls, boxes, floor) is ray cast at the camera mount once per resolution;
each timed frame runs the whole robot-core path: depth → points (Eq. 2.2) → level frame →
floor fit → world → height band → occupancy update with ray clearing → 200 × 200 planning map.
``python -m hexapod.benchmarks.mapping`` prints median / p95 ms; ``run(quick)`` returns them.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from typing import Any

import numpy as np

from robot_core.mapping import DepthMapper, PerceptionConfig
from robot_core.perception import BodyPose, CameraConfig, FloorConfig
from robot_core.perception.synthetic_depth import Box, render_depth

log = logging.getLogger(__name__)

ROOM: tuple[Box, ...] = (
    Box((3.2, 0.0, 1.0), (0.05, 3.0, 1.0)),
    Box((0.0, 2.0, 1.0), (3.0, 0.05, 1.0)),
    Box((0.0, -2.0, 1.0), (3.0, 0.05, 1.0)),
    Box((1.6, 0.5, 0.15), (0.15, 0.15, 0.15)),
    Box((2.2, -0.6, 0.25), (0.2, 0.1, 0.25)),
    Box((1.2, -0.3, 0.05), (0.05, 0.05, 0.05)),
)

#: name → (camera width, height, decimation)
CASES: dict[str, tuple[int, int, int]] = {
    "320x240": (320, 240, 1),
    "320x240/5 (64x48)": (320, 240, 5),
    "48x48": (48, 48, 1),
}


def _time_case(width: int, height: int, decimation: int, method: str, frames: int) -> list[float]:
    cam = CameraConfig(width_px=width, height_px=height)
    cfg = PerceptionConfig(camera=cam, floor=FloorConfig(method=method), decimation=decimation)  # type: ignore[arg-type]
    mapper = DepthMapper(cfg, seed=0)
    poses = [BodyPose(x_m=0.02 * i, yaw_rad=0.01 * math.sin(i)) for i in range(8)]
    depths = [render_depth(cam, pose.T_world_body() @ cam.T_body_camera(), ROOM) for pose in poses]
    times: list[float] = []
    for i in range(frames + 3):
        k = i % len(poses)
        t0 = time.perf_counter()
        mapper.process(depths[k], poses[k])
        mapper.planning_map()
        if i >= 3:  # warm-up
            times.append((time.perf_counter() - t0) * 1e3)
    return times


def run(quick: bool = False) -> dict[str, Any]:
    """Median and p95 ms per frame for each resolution and floor fit."""
    frames = 30 if quick else 200
    results: dict[str, Any] = {"frames": frames, "target_median_ms_320x240": 10.0, "cases": {}}
    for name, (w, h, dec) in CASES.items():
        for method in ("ransop", "ransac"):
            t = np.asarray(_time_case(w, h, dec, method, frames))
            results["cases"][f"{name} {method}"] = {
                "median_ms": round(float(np.median(t)), 3),
                "p95_ms": round(float(np.percentile(t, 95)), 3),
            }
    full = results["cases"]["320x240 ransop"]["median_ms"]
    results["meets_target"] = bool(full <= 10.0)
    return results


def main() -> int:
    res = run(quick="--quick" in sys.argv)
    print(f"depth image → planning map, {res['frames']} frames per case (synthetic room)")
    print(f"{'case':28s} {'median ms':>10s} {'p95 ms':>10s}")
    for name, r in res["cases"].items():
        print(f"{name:28s} {r['median_ms']:10.2f} {r['p95_ms']:10.2f}")
    verdict = "meets" if res["meets_target"] else "MISSES"
    print(f"320x240 median {verdict} the {res['target_median_ms_320x240']:.0f} ms target")
    return 0 if res["meets_target"] else 1


if __name__ == "__main__":
    sys.exit(main())
