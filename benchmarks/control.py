"""Control-cycle compute time and the simulator's real-time factor while walking.

The control cycle is everything robot-core does in one tick except the hardware step
(mode machine, gait, IK, limit checks, odometry, building the state message — and, with the
camera on, the depth → map pipeline on the ticks that bring a frame); its budget is the 25 ms
period of the 40 Hz leg operation. The hardware step is timed separately: its sim
time over its wall time is the simulator's real-time factor.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from robot_core.config import RobotConfig
from robot_core.hardware import Hardware, HardwareInfo, JointCommand, SensorFrame, create_hardware
from robot_core.messages import TeleopCommand
from robot_core.runtime.core import RobotCore


class TimedHardware:
    """Wraps a backend and accumulates the wall time spent inside ``step``."""

    def __init__(self, inner: Hardware) -> None:
        self.inner = inner
        self.step_wall_s: list[float] = []
        self.step_cpu_s: list[float] = []
        """CPU time of the calling thread inside ``step`` (excludes time preempted)."""

    @property
    def info(self) -> HardwareInfo:
        return self.inner.info

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def reset(self, joint_positions_rad: np.ndarray, seed: int | None = None) -> SensorFrame:
        return self.inner.reset(joint_positions_rad, seed)

    def step(self, command: JointCommand) -> SensorFrame:
        t0, c0 = time.perf_counter(), time.thread_time()
        frame = self.inner.step(command)
        self.step_wall_s.append(time.perf_counter() - t0)
        self.step_cpu_s.append(time.thread_time() - c0)
        return frame

    def close(self) -> None:
        self.inner.close()


def run(quick: bool = False) -> dict[str, Any]:
    results = _run(quick, camera=False)
    with_camera = _run(True, camera=True)
    results["sim_real_time_factor_with_camera"] = with_camera["sim_real_time_factor"]
    results["loop_real_time_factor_with_camera_and_mapping"] = with_camera["loop_real_time_factor"]
    results["control_cycle_ms_p99_with_mapping"] = with_camera["control_cycle_ms_p99"]
    return results


def _run(quick: bool, camera: bool) -> dict[str, Any]:
    """Walk on flat floor; ``camera`` adds the 320×240 camera (and so robot-core's mapping)."""
    config = RobotConfig()
    sim_seconds = 10.0 if quick else 30.0
    hardware = TimedHardware(create_hardware("sim", config, scene="empty", camera=camera))
    core = RobotCore(config, hardware)
    core.reset(seed=0)
    ticks = round(sim_seconds / config.gait.period_s)
    tick_wall: list[float] = []
    try:
        for i in range(ticks):
            # Walk forward with a slow turn: every leg swings, IK works over the whole stroke.
            command = TeleopCommand(
                forward_m_s=config.gait.max_forward_m_s * 0.8,
                yaw_rate_rad_s=0.2,
                ttl_s=0.3,
                seq=i + 1,
                source="bench",
            )
            t0 = time.perf_counter()
            core.submit(command)
            core.tick()
            tick_wall.append(time.perf_counter() - t0)
    finally:
        core.close()
    compute_ms = np.array(tick_wall) * 1e3 - np.array(hardware.step_wall_s) * 1e3
    budget_ms = config.gait.period_s * 1e3
    sim_wall = float(sum(hardware.step_wall_s))
    loop_wall = float(sum(tick_wall))
    p99 = float(np.percentile(compute_ms, 99))
    return {
        "ticks": ticks,
        "control_cycle_ms_median": round(statistics.median(compute_ms), 4),
        "control_cycle_ms_p99": round(p99, 4),
        "control_cycle_budget_ms": budget_ms,
        "control_cycle_budget_used_p99": round(p99 / budget_ms, 4),
        "control_cycle_target_p99_ms": 1.0,
        "sim_real_time_factor": round(sim_seconds / sim_wall, 2),
        "loop_real_time_factor": round(sim_seconds / loop_wall, 2),
        "real_time_factor_target": 5.0,
    }


def main() -> None:
    for key, value in run().items():
        print(f"{key:34s} {value}")


if __name__ == "__main__":
    main()
