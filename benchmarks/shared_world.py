"""A shared world's cost: N robots in ONE PyBullet world vs. N robots in a world each.

For N = 1, 2, 3 robots of the ``room`` scene (depth camera at 10 Hz, default sensor noise,
standing still in mode 1, so the world does the same work in both set-ups), robot-core's tick
with its mapping inline (so all of a robot's work is in this process) is run for ``ticks``
control periods:

With ``--mapping process`` (what ``hexapod world`` runs) the mapping is in worker processes and
only this process's CPU is counted: the share that has to fit in one Python process.

- ``shared``: one :class:`sim.shared.SharedWorld`, each robot's core ticked on its own thread
  (as ``hexapod world`` does; the gate steps the world once all have handed in a command);
- ``own``: N :class:`sim.hardware.SimHardware` worlds ticked one after the other (as N
  ``hexapod core`` processes would, but in one process so the CPU time adds up the same way).

Printed per row: process CPU time per control period for all N robots together (ms; the
whole robot-core + sim work of one 25 ms period: < 25 ms fits one core in real time), the
wall time per period, and the CPU per robot. CPU time, not wall time, is the measure on this
shared machine (others' load stretches the wall time, not our CPU time).

``python -m hexapod.benchmarks.shared_world [--ticks 120]``, or
``hexapod bench --only shared-world``.
"""

from __future__ import annotations

import argparse
import dataclasses
import threading
import time
from typing import Any

from hexapod.sim.backend import create_hardware, sim_plugins
from hexapod.sim.shared import SharedWorld
from hexapod.sim.start_poses import row_starts
from robot_core.config import RobotConfig, WorkersConfig
from robot_core.hardware import Hardware
from robot_core.runtime.core import RobotCore

SCENE = "room"
COUNTS = (1, 2, 3)


def _configs(count: int, mapping: str) -> list[RobotConfig]:
    base = dataclasses.replace(RobotConfig(), workers=WorkersConfig(mapping, "inline"))
    return [dataclasses.replace(base, robot_id=f"robot-{k + 1}") for k in range(count)]


def _tick_threaded(cores: list[RobotCore], ticks: int) -> None:
    def run(core: RobotCore) -> None:
        for _ in range(ticks):
            core.tick()

    threads = [threading.Thread(target=run, args=(c,)) for c in cores]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def measure(count: int, shared: bool, ticks: int, mapping: str = "inline") -> dict[str, Any]:
    """One row: ``count`` robots, shared world or a world each, ``ticks`` periods."""
    configs = _configs(count, mapping)
    world = SharedWorld(configs[0], SCENE) if shared else None
    hardware: list[Hardware] = []
    for k, (config, start) in enumerate(zip(configs, row_starts(count), strict=True)):
        if world is not None:
            hardware.append(world.add_robot(config, start, sim_plugins(config), seed=k))
        else:
            hardware.append(create_hardware(config, SCENE, seed=k))
    cores = [RobotCore(c, h) for c, h in zip(configs, hardware, strict=True)]
    try:
        for k, core in enumerate(cores):
            core.reset(seed=k)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        if world is not None:
            _tick_threaded(cores, ticks)
        else:
            for _ in range(ticks):
                for core in cores:
                    core.tick()
        cpu_s, wall_s = time.process_time() - cpu0, time.perf_counter() - wall0
    finally:
        for core in cores:
            core.close()
        if world is not None:
            world.close()
    period_ms = 1e3 * configs[0].gait.period_s
    cpu_ms = 1e3 * cpu_s / ticks
    return {
        "robots": count,
        "world": "shared" if shared else "own",
        "cpu_ms_per_period": round(cpu_ms, 1),
        "wall_ms_per_period": round(1e3 * wall_s / ticks, 1),
        "cpu_ms_per_robot": round(cpu_ms / count, 1),
        "realtime_core_share": round(cpu_ms / period_ms, 2),
        "left_behind": world.left_behind if world is not None else 0,
    }


def run(quick: bool = False, ticks: int | None = None, mapping: str = "inline") -> dict[str, Any]:
    n = ticks if ticks is not None else (40 if quick else 120)
    rows = [measure(count, shared, n, mapping) for count in COUNTS for shared in (False, True)]
    header = ("robots", "world", "cpu_ms_per_period", "wall_ms_per_period", "cpu_ms_per_robot",
              "realtime_core_share", "left_behind")  # fmt: skip
    print(f"shared world vs. a world each: {n} periods of 25 ms, room scene, camera 10 Hz, "
          f"mapping {mapping} (CPU of this process only)")  # fmt: skip
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(str(row[h]) for h in header) + " |")
    return {"ticks": n, "rows": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=120, help="control periods per row")
    parser.add_argument(
        "--mapping",
        choices=("inline", "process"),
        default="inline",
        help="where each robot's depth → map runs (process: its CPU is not counted here)",
    )
    args = parser.parse_args(argv)
    run(ticks=args.ticks, mapping=args.mapping)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
