"""The 40 Hz tick under load: robot-core's own compute per tick with the workers on and off.

The room scene in mode 5, goals sent in a loop, the sim's depth camera at 10 Hz, paced in
real time on the 25 ms grid exactly as :class:`~robot_core.runtime.loop.ControlLoop` paces
it (missed deadlines skipped, not caught up). Each configuration runs idle and then with a
bounded busy process loading one core (started and stopped here). Printed per run:

- robot-core compute per tick (the tick's wall time minus the sim's ``step``), p50/p99/max,
  and the sim's step apart (physics, and the camera's snapshot: the hardware's cost, not
  ours; the camera renders in a process of its own as in robot-core's processes);
- robot-core's CPU time per tick (the loop thread's ``thread_time``, the sim step's excluded):
  its own compute, without the time the OS gave other processes on a shared machine;
- missed 25 ms deadlines, each blamed on the largest of: robot-core's CPU time, the sim step,
  scheduling (the loop woken late, or its tick preempted / waiting for the GIL);
- frame → map-published latency (depth frame handed to the mapper → snapshot available to
  the tick), p50/p95, and frames dropped as stale;
- replans per wall second and per simulated second (mode 5's D* Lite answers applied; the
  navigator's rate limit, 5 Hz, is on robot-core's clock, which lags the wall clock when the
  loop cannot keep real time).

``hexapod bench --only realtime [--minutes N]`` (60 s per run by default; ``--quick`` 10 s).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import multiprocessing
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from hexapod.benchmarks.control import TimedHardware
from hexapod.benchmarks.load import busy_core
from robot_core.config import RobotConfig, WorkersConfig
from robot_core.errors import InvalidCommand
from robot_core.hardware import create_hardware
from robot_core.messages import GoalCommand, Mode, ModeCommand
from robot_core.navigation import NavState
from robot_core.runtime.core import RobotCore

log = logging.getLogger(__name__)

ACCEPTS_MINUTES = True

#: Goals in the room scene (4 m × 4 m, boxes at (1.4, 0.5), (−0.6, 1.3), (0.3, −1.4), (−1.3, −1)).
GOALS_XY_M = ((1.3, -0.4), (0.9, 1.3), (-1.2, 0.3), (0.2, -0.7), (0.0, 0.0))
GOAL_TIMEOUT_S = 20.0

#: The configurations compared: name → workers.
CONFIGURATIONS: dict[str, WorkersConfig] = {
    "off (in-tick)": WorkersConfig(mapping="inline", planning="inline"),
    "on: thread map + process plan": WorkersConfig(mapping="thread", planning="process"),
    "on: process map + process plan": WorkersConfig(mapping="process", planning="process"),
}
QUICK_CONFIGURATIONS = ("off (in-tick)", "on: thread map + process plan")
CONFIGURATIONS_OFF = "off (in-tick)"
"""The configuration the others are compared with (the old in-tick path)."""


@dataclass
class RunStats:
    compute_s: list[float] = dataclasses.field(default_factory=list)
    compute_cpu_s: list[float] = dataclasses.field(default_factory=list)
    sim_s: list[float] = dataclasses.field(default_factory=list)
    missed: Counter[str] = dataclasses.field(default_factory=Counter)
    ticks: int = 0
    skipped: int = 0


def _percentile_ms(values_s: list[float] | Any, q: float) -> float:
    values = np.asarray(list(values_s), dtype=np.float64)
    if values.size == 0:
        return float("nan")
    return round(float(np.percentile(values, q)) * 1e3, 2)


@dataclass
class Drive:
    elapsed_s: float = 0.0
    goals_sent: int = 0
    goals_reached: int = 0
    replans: int = 0


def _next_goal(core: RobotCore, goal_index: int) -> int:
    """Send the next goal of the loop that robot-core accepts; returns the next index."""
    for _ in GOALS_XY_M:
        x, y = GOALS_XY_M[goal_index % len(GOALS_XY_M)]
        goal_index += 1
        try:
            core.submit(GoalCommand(x_m=x, y_m=y, source="bench"))
        except InvalidCommand:
            continue
        break
    return goal_index


def _drive(core: RobotCore, hardware: TimedHardware, duration_s: float, stats: RunStats) -> Drive:
    """Tick in real time on the 25 ms grid (ControlLoop's pacing), sending goals in a loop."""
    period = core.config.gait.period_s
    drive = Drive()
    goal_index, goal_started = 0, -math.inf
    started = time.monotonic()
    deadline = started
    replans0 = core.navigator.replans
    while time.monotonic() - started < duration_s:
        late_s = time.monotonic() - deadline
        nav = core.navigator
        if (
            nav.goal_xy is None
            or nav.state in (NavState.GOAL_REACHED, NavState.NO_PATH)
            or core.now_s - goal_started > GOAL_TIMEOUT_S
        ):
            drive.goals_reached += nav.state is NavState.GOAL_REACHED
            goal_index = _next_goal(core, goal_index)
            drive.goals_sent += 1
            goal_started = core.now_s
        t0, c0 = time.perf_counter(), time.thread_time()
        core.tick()
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
        sim = hardware.step_wall_s[-1]
        stats.compute_s.append(wall - sim)
        stats.compute_cpu_s.append(cpu - hardware.step_cpu_s[-1])
        stats.sim_s.append(sim)
        stats.ticks += 1
        deadline += period
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)
            continue
        core_cpu = cpu - hardware.step_cpu_s[-1]
        causes = {
            "robot-core": core_cpu,
            "sim step": sim,
            # woken late, or robot-core's thread preempted or waiting for the GIL in its tick
            "scheduling": max(late_s, 0.0) + max(wall - sim - core_cpu, 0.0),
        }
        stats.missed[max(causes, key=lambda k: causes[k])] += 1
        if -delay >= period:
            missed = math.floor(-delay / period)
            stats.skipped += missed
            deadline += missed * period
    drive.elapsed_s = time.monotonic() - started
    drive.replans = core.navigator.replans - replans0
    return drive


def run_once(
    workers: WorkersConfig, duration_s: float, loaded: bool, camera_process: bool = True
) -> dict[str, Any]:
    """One run; ``camera_process``: the sim renders its camera in a process of its own, as in
    every robot-core process (``--sim-camera process``), else in its step."""
    config = dataclasses.replace(RobotConfig(), workers=workers)
    hardware = TimedHardware(
        create_hardware("sim", config, scene="room", camera=True, camera_process=camera_process)
    )
    core = RobotCore(config, hardware)
    stats = RunStats()
    try:
        core.reset(seed=0)
        core.submit(ModeCommand(mode=int(Mode.PLANNING)))
        world = core.world
        assert world is not None
        with busy_core(loaded, max_s=duration_s + 60.0):
            # Let the worker processes start (spawn imports numpy) before the clock runs.
            core.tick()
            time.sleep(2.0)
            world.executor.latencies_s.clear()
            handled0, dropped0 = world.executor.stats.handled, world.executor.stats.dropped
            drive = _drive(core, hardware, duration_s, stats)
            map_latency = list(world.executor.latencies_s)
            frames_mapped = world.executor.stats.handled - handled0
            frames_dropped = world.executor.stats.dropped - dropped0
    finally:
        core.close()
    return {
        "ticks": stats.ticks,
        "ticks_due": round(drive.elapsed_s / config.gait.period_s),
        "robot_core_ms_p50": _percentile_ms(stats.compute_s, 50),
        "robot_core_ms_p99": _percentile_ms(stats.compute_s, 99),
        "robot_core_ms_max": round(max(stats.compute_s) * 1e3, 2),
        "robot_core_cpu_ms_p50": _percentile_ms(stats.compute_cpu_s, 50),
        "robot_core_cpu_ms_p99": _percentile_ms(stats.compute_cpu_s, 99),
        "robot_core_cpu_ms_max": round(max(stats.compute_cpu_s) * 1e3, 2),
        "sim_step_ms_p50": _percentile_ms(stats.sim_s, 50),
        "sim_step_ms_p99": _percentile_ms(stats.sim_s, 99),
        "missed_deadlines": dict(stats.missed),
        "deadlines_skipped": stats.skipped,
        "map_latency_ms_p50": _percentile_ms(map_latency, 50),
        "map_latency_ms_p95": _percentile_ms(map_latency, 95),
        "frames_mapped": frames_mapped,
        "frames_dropped_stale": frames_dropped,
        "replans_per_s": round(drive.replans / drive.elapsed_s, 2),
        "replans_per_sim_s": round(drive.replans / (stats.ticks * config.gait.period_s), 2),
        "goals_sent": drive.goals_sent,
        "goals_reached": drive.goals_reached,
    }


def run(quick: bool = False, minutes: float | None = None) -> dict[str, Any]:
    duration_s = 60.0 * minutes if minutes is not None else (10.0 if quick else 60.0)
    names = QUICK_CONFIGURATIONS if quick else tuple(CONFIGURATIONS)
    results: dict[str, Any] = {
        "duration_s_per_run": duration_s,
        "cpus": multiprocessing.cpu_count(),
        "targets": "robot-core p99 ≤ 2 ms, max ≤ 5 ms; no miss for robot-core; "
        "map p95 ≤ 60 ms; ≥ 5 replans/s",
    }
    for name in names:
        for loaded in (False, True):
            key = f"{name} / {'loaded' if loaded else 'idle'}"
            results[key] = run_once(CONFIGURATIONS[name], duration_s, loaded)
            log.info("%s: %s", key, results[key])
    results["table"] = "\n" + table(results)
    return results


def table(results: dict[str, Any]) -> str:
    """The results as a markdown table (for docs)."""
    rows = [
        "| workers / load | ticks run / due | robot-core wall ms p50 / p99 / max | "
        "robot-core CPU ms p50 / p99 / max | sim step ms p50 / p99 | missed 25 ms "
        "(cause) | map latency ms p50 / p95 | frames mapped / dropped | replans / s (wall, sim) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for key, r in results.items():
        if not isinstance(r, dict) or "ticks" not in r:
            continue
        missed = ", ".join(f"{n} {c}" for c, n in r["missed_deadlines"].items()) or "0"
        rows.append(
            f"| {key} | {r['ticks']} / {r['ticks_due']} | "
            f"{r['robot_core_ms_p50']} / {r['robot_core_ms_p99']} / "
            f"{r['robot_core_ms_max']} | {r['robot_core_cpu_ms_p50']} / "
            f"{r['robot_core_cpu_ms_p99']} / {r['robot_core_cpu_ms_max']} | "
            f"{r['sim_step_ms_p50']} / {r['sim_step_ms_p99']} | "
            f"{missed} | {r['map_latency_ms_p50']} / {r['map_latency_ms_p95']} | "
            f"{r['frames_mapped']} / {r['frames_dropped_stale']} | {r['replans_per_s']}, "
            f"{r['replans_per_sim_s']} |"
        )
    return "\n".join(rows) + "\n\n" + ratio_table(results)


#: The figures compared between workers on and off in :func:`ratio_table`.
RATIO_FIGURES = (
    ("robot-core CPU p99", "robot_core_cpu_ms_p99"),
    ("robot-core CPU max", "robot_core_cpu_ms_max"),
    ("robot-core wall p99", "robot_core_ms_p99"),
    ("sim step p50", "sim_step_ms_p50"),
    ("ticks run", "ticks"),
)


def ratio_table(results: dict[str, Any]) -> str:
    """Each workers-on run ÷ the workers-off run at the same load, from the same bench run
    (the shared machine's load drifts between runs; the ratios say more than the ms)."""
    off = CONFIGURATIONS_OFF
    rows = [
        "| workers on ÷ off, same load | " + " | ".join(name for name, _ in RATIO_FIGURES) + " |",
        "|---|" + "---|" * len(RATIO_FIGURES),
    ]
    for key, r in results.items():
        if not isinstance(r, dict) or "ticks" not in r or key.startswith(off):
            continue
        load = key.rsplit(" / ", 1)[1]
        base = results.get(f"{off} / {load}")
        if not isinstance(base, dict):
            continue
        cells = []
        for _, figure in RATIO_FIGURES:
            a, b = float(r[figure]), float(base[figure])
            cells.append(f"{a / b:.2f}" if b > 0 and math.isfinite(a / b) else "—")
        rows.append(f"| {key} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main() -> None:
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--minutes", type=float, default=None)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    results = run(args.quick, args.minutes)
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
