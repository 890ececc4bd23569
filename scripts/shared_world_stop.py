"""Mode 2 stops for another robot in a shared world (docs/deploy.md, "A shared world").

    python scripts/shared_world_stop.py [--seconds 8] [--gap-m 1.8] [--seed 0]

Robot A starts at the origin in mode 2 (L5: walk forward until the camera sees an obstacle);
robot B stands ``--gap-m`` ahead of it, facing it. Default sensor noise, the empty scene, both
cores ticked in lockstep on their own threads (as ``hexapod world`` runs them, not paced).
Printed for the shared world and for the control (each robot in its own world, where A cannot
see B): when A switched to mode 4 (obstacle stop), where it stood (ground truth), the gap
between the bodies' centres, and whether any non-foot part of A touched anything. Both runs
go side by side in two processes. Not in CI: ≈ 1 min per run on the 2-core machine.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import threading
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from hexapod.sim.backend import create_hardware, sim_plugins
from hexapod.sim.shared import SharedWorld
from hexapod.sim.start_poses import StartPose
from robot_core.config import RobotConfig
from robot_core.hardware import Hardware
from robot_core.messages import Mode, ModeCommand
from robot_core.runtime.core import RobotCore


def run(shared: bool, seconds: float, gap_m: float, seed: int) -> dict[str, Any]:
    config = RobotConfig()
    ca = dataclasses.replace(config, robot_id="a")
    cb = dataclasses.replace(config, robot_id="b")
    b_start = StartPose(gap_m, 0.0, math.pi)
    world = SharedWorld(config, "empty", gate_timeout_s=60.0) if shared else None
    hardware: list[Hardware]
    if world is not None:
        hardware = [
            world.add_robot(ca, StartPose(), sim_plugins(ca), seed=seed),
            world.add_robot(cb, b_start, sim_plugins(cb, camera=False), seed=seed + 1),
        ]
    else:
        hardware = [
            create_hardware(ca, "empty", seed=seed),
            create_hardware(cb, "empty", seed=seed + 1, camera=False),
        ]
    a, b = RobotCore(ca, hardware[0]), RobotCore(cb, hardware[1])
    ticks = round(seconds / config.gait.period_s)
    stop_tick: int | None = None
    touched: set[str] = set()
    try:
        a.reset(seed=seed)
        b.reset(seed=seed + 1)
        a.submit(ModeCommand(mode=int(Mode.OBSTACLE_CHECK)))

        def run_a() -> None:
            nonlocal stop_tick
            for k in range(ticks):
                state = a.tick()
                if stop_tick is None and state.mode == Mode.OBSTACLE_STOP:
                    stop_tick = k
                assert a.frame is not None and a.frame.ground_truth is not None
                touched.update(a.frame.ground_truth.non_foot_contacts)

        def run_b() -> None:
            for _ in range(ticks):
                b.tick()

        threads = [threading.Thread(target=run_a), threading.Thread(target=run_b)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert a.frame is not None and a.frame.ground_truth is not None
        x_m = a.frame.ground_truth.position_m[0]
        final_mode = Mode(a.state.mode).name
    finally:
        a.close()
        b.close()
        if world is not None:
            world.close()
    period = config.gait.period_s
    return {
        "world": "shared" if shared else "own (control)",
        "mode 4 at s": None if stop_tick is None else round(stop_tick * period, 2),
        "A at x m": round(x_m, 3),
        "centre gap m": round(gap_m - x_m, 3),
        "final mode": final_mode,
        "A touched": sorted(touched) or "nothing",
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=8.0, help="sim time per run")
    parser.add_argument("--gap-m", type=float, default=1.8, help="B's centre ahead of A's")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    with ProcessPoolExecutor(2) as pool:
        futures = [
            pool.submit(run, shared, args.seconds, args.gap_m, args.seed)
            for shared in (True, False)
        ]
        rows = [f.result() for f in futures]
    header = list(rows[0])
    print(
        f"mode 2 towards a standing robot {args.gap_m} m ahead, {args.seconds} s, seed {args.seed}"
    )
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(str(row[h]) for h in header) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
