"""Send a robot on a mission through the console's API and report how it went.

    python examples/mission.py http://127.0.0.1:8000 1.0,0.0 1.0,0.8 0.2,0.8
    python examples/mission.py http://127.0.0.1:8000 1,0 1,1 --loop --laps 2

The waypoints (world frame, m) are walked in order in mode 5; with ``--loop`` the mission
starts over after the last one (a patrol) and the script waits for ``--laps`` laps, then
cancels it. Prints one line per waypoint reached and the outcome; exits 0 when completed.
"""

from __future__ import annotations

import argparse
import logging
import sys

from hexapod.client import Console, MissionProgress, MissionResult, Robot

log = logging.getLogger("mission")

XY = tuple[float, float]


def _xy(text: str) -> XY:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"a waypoint is x,y in metres, not {text!r}") from None
    return x, y


def run_mission(
    robot: Robot,
    waypoints_xy_m: list[XY],
    loop: bool = False,
    laps: int = 1,
    timeout_s: float = 120.0,
) -> MissionResult:
    """Start the mission, log each waypoint as it is reached, and wait for the outcome (a
    looping mission: ``laps`` laps, then it is cancelled)."""
    handle = robot.mission(waypoints_xy_m, loop=loop)
    reported = 0

    def report(progress: MissionProgress) -> None:
        nonlocal reported
        if progress.waypoints_xy_m != handle.waypoints_xy_m:
            return  # the nav status from before this mission
        for k in progress.visited[reported:]:
            log.info("waypoint %d %s reached", k + 1, waypoints_xy_m[k])
        reported = len(progress.visited)

    result = handle.wait(timeout_s=timeout_s, laps=laps, on_progress=report)
    if loop:
        handle.cancel()
    log.info("mission %s: %s", result.outcome.value, result.reason)
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", help="the console server, e.g. http://127.0.0.1:8000")
    parser.add_argument("waypoints", nargs="+", type=_xy, help="x,y in metres (world frame)")
    parser.add_argument("--loop", action="store_true", help="start over after the last one")
    parser.add_argument("--laps", type=int, default=1, help="laps to wait for with --loop")
    parser.add_argument("--timeout", type=float, default=120.0, help="robot-clock seconds")
    parser.add_argument("--robot-id", default=None)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    with Console(args.url) as console:
        robot = console.robot(args.robot_id)
        result = run_mission(robot, args.waypoints, args.loop, args.laps, args.timeout)
    print(f"{result.outcome.value}: {result.reason}")
    return 0 if result.completed else 1


if __name__ == "__main__":
    sys.exit(main())
