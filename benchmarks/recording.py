"""Recording cost: the recorder's time per control tick against robot-core's, and MB per minute.

robot-core walks and turns in the room with the camera, mapping on (as in the demo), and a
:class:`~hexapod.recording.in_process.CoreFeed` records it at the default settings. Reported:

- ``robot_core_tick_ms_mean``: one control tick (gait, IK, sim step, camera, mapping), without
  the recording;
- ``recorder_ms_per_tick``: time inside ``Recorder.record`` (conversions, encoding, zstd,
  writing) per tick — the recording's own cost, whether it is fed in-process or from the bus;
- ``snapshot_ms_per_tick``: building the bus messages (map, depth preview, nav), which the bus
  node pays anyway and an in-process recording pays instead;
- the file's size per minute of run time.

Times are this thread's CPU time (``time.thread_time``): on a shared machine wall time also
counts the other processes. Wall-clock figures are printed beside them.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path
from typing import Any

from hexapod.recording.in_process import CoreFeed
from hexapod.recording.recorder import Recorder
from robot_core.config import RobotConfig
from robot_core.hardware import create_hardware
from robot_core.messages import Message, ModeCommand, TeleopCommand
from robot_core.runtime.core import RobotCore

TARGET_OVERHEAD_PCT = 10.0
TARGET_MB_PER_MIN = 5.0


class _Timed:
    """Stands in for the recorder and adds up the time spent in it."""

    def __init__(self, inner: Recorder) -> None:
        self.inner = inner
        self.seconds = 0.0
        self.wall_s = 0.0

    def set_config(self, config: RobotConfig) -> None:
        self.inner.set_config(config)

    def record(self, message: Message, log_time_ns: int) -> None:
        t0, w0 = time.thread_time(), time.perf_counter()
        self.inner.record(message, log_time_ns)
        self.seconds += time.thread_time() - t0
        self.wall_s += time.perf_counter() - w0


def run(quick: bool = False) -> dict[str, Any]:
    sim_s = 20.0 if quick else 60.0
    config = RobotConfig()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        hardware = create_hardware("sim", config, scene="room", camera=True)
        core = RobotCore(config, hardware)
        try:
            core.reset(seed=0)
            recorder = Recorder(config, path, metadata={"source": "bench"})
            timed = _Timed(recorder)
            feed = CoreFeed(timed)
            listener_s = [0.0, 0.0]
            feed.attach(core)
            inner = core.tick_listeners[-1]

            def timed_listener(c: RobotCore) -> None:
                t0, w0 = time.thread_time(), time.perf_counter()
                inner(c)
                listener_s[0] += time.thread_time() - t0
                listener_s[1] += time.perf_counter() - w0

            core.tick_listeners[-1] = timed_listener
            core.submit(ModeCommand(mode=1))
            ticks = round(sim_s / config.gait.period_s)
            total_s = total_wall_s = 0.0
            for i in range(ticks):
                # Walk forward, turning now and then, so the map keeps changing.
                yaw = 0.3 * math.sin(i * config.gait.period_s / 4.0)
                core.submit(TeleopCommand(forward_m_s=0.06, yaw_rate_rad_s=yaw, ttl_s=0.3,
                                          seq=i + 1, stamp_s=core.now_s))  # fmt: skip
                t0, w0 = time.thread_time(), time.perf_counter()
                core.tick()
                total_s += time.thread_time() - t0
                total_wall_s += time.perf_counter() - w0
            recorder.close()
            size_mb = sum(p.stat().st_size for p in recorder.files) / 1e6
        finally:
            core.close()
    tick_ms = 1e3 * (total_s - listener_s[0]) / ticks
    record_ms = 1e3 * timed.seconds / ticks
    snapshot_ms = 1e3 * (listener_s[0] - timed.seconds) / ticks
    overhead = 100.0 * record_ms / tick_ms
    wall_tick_ms = 1e3 * (total_wall_s - listener_s[1]) / ticks
    wall_record_ms = 1e3 * timed.wall_s / ticks
    per_min = size_mb * 60.0 / sim_s
    return {
        "run_s (simulated, camera + mapping)": sim_s,
        "robot_core_tick_ms_mean": round(tick_ms, 3),
        "recorder_ms_per_tick": round(record_ms, 3),
        "snapshot_ms_per_tick (paid by the bus node anyway)": round(snapshot_ms, 3),
        "recording_overhead_pct": round(overhead, 2),
        "recording_overhead_target_pct": f"≤ {TARGET_OVERHEAD_PCT}",
        "wall_clock: tick_ms / recorder_ms / overhead_pct": (
            f"{wall_tick_ms:.2f} / {wall_record_ms:.3f} / {100 * wall_record_ms / wall_tick_ms:.2f}"
        ),
        "file_mb_per_min": round(per_min, 3),
        "file_mb_per_min_target": f"≤ {TARGET_MB_PER_MIN}",
        "messages": dict(sorted(recorder.counts.items())),
    }
