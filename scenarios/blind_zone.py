"""``blind-zone`` (issue 14): a box dropped 0.5 m ahead of the walking robot, inside the
camera's 0.8 m near limit, in mode 5; scored on the simulator's truth.

The room scene (its walls give the scan matcher structure); the goal is 1.5 m away across
open floor, on truly free floor as ``planning-random`` draws its goals (≥ 0.6 m from every
wall and box). Once the robot has walked ``DROP_AFTER_M`` (truth) a box is dropped
``DROP_AHEAD_M`` ahead of it, on its way: the camera never sees it before the legs touch it.
The criteria, all on truth:

* no bump is reported before the box is there;
* the robot stops (a "bump" event) within ``STOP_WITHIN_S`` of the first contact and its body
  moved at most ``STOP_WITHIN_M`` from where the contact began — or stops before touching
  it (robot-core notices the blanked view ahead: docs/localisation.md);
* it backs off: within ``BACK_OFF_WITHIN_S`` of the bump the body moves at least
  ``BACK_OFF_MIN_M`` backwards, along the heading it had at the bump (a robot that turns away
  and walks round without stepping back does not pass; nor does one that walks on);
* it goes round and reaches the goal (truth within ``REACH_M``) within the timeout;
* "goal reached" is never reported while the truth is more than ``REACH_M`` from the goal.

The own run uses the default configuration (bump detection and scan matching on: see
docs/localisation.md). Control: the same run with ``localisation.enabled = false`` — issue 14
off as a whole: no scan matching and no bump detection, the pose is odometry alone. Nothing
notices the body standing still while the feet walk, and the estimate walks on to the goal.
It must fail.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import pybullet as p

from hexapod.scenarios.harness import Driver, Recorder, base_config, simulated_robot
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_most,
    scenario,
)
from hexapod.sim.scenes import block
from robot_core.config import RobotConfig
from robot_core.messages import GoalCommand, ModeCommand, SimBoxCommand
from robot_core.navigation import NavState
from robot_core.runtime.core import RobotCore

GOAL_XY_M = (1.4, -0.6)
"""0.6 m from the room's front wall. At (1.6, -0.6), 0.4 m from it, 4 of 20 seeds said "goal
reached" with the truth 0.18 m away. Seed 3 taken apart: the goal's cell lay within the
planner's 0.28 m margin of the wall as mapped, and the robot stopped, as designed, at the
nearest free cell ("stopped 0.16 m from the goal: the goal is inside the margin of an
obstacle"), its own pose 0.03 m from the truth."""
DROP_AFTER_M = 0.35
DROP_AHEAD_M = 0.5
BOX_SIZE_M = (0.3, 0.3, 0.2)
STOP_WITHIN_S = 1.0
STOP_WITHIN_M = 0.05
BACK_OFF_MIN_M = 0.10
"""Two thirds of robot-core's configured step back (``recovery.back_off_m`` = 0.15 m): the
step is walked on odometry, and truth may fall short of it, but not by more than a third
(seeds 0-2 on 2026-12-25: 0.154-0.178 m backwards)."""
BACK_OFF_WITHIN_S = 6.0
"""The step back is 0.15 m at 0.05 m/s, 3 s, after the stop."""
REACH_M = 0.15
TIMEOUT_S = 75.0


@dataclass
class BlindRun:
    """What one run did, in truth."""

    contact_s: float | None = None
    contact_xy: tuple[float, float] | None = None
    bump_s: float | None = None
    bump_xy: tuple[float, float] | None = None
    bump_yaw_rad: float = 0.0
    backed_off_m: float = 0.0
    """The most the body moved backwards (truth, along its heading at the bump) within
    ``BACK_OFF_WITHIN_S`` of the bump."""
    reached_s: float | None = None
    reached_detail: str = ""
    """What the navigator said when it reached the goal."""
    end_error_m: float = math.inf
    false_reached: list[float] = field(default_factory=list)
    """Truth distances to the goal at ticks the navigator said "goal reached" beyond REACH_M."""
    box_xy: tuple[float, float] | None = None
    drop_s: float | None = None
    bumps_before_drop: int = 0
    events: list[str] = field(default_factory=list)


def _truth(core: RobotCore) -> tuple[float, float, float]:
    t = core.state.pose_truth
    assert t is not None
    return (t.x_m, t.y_m, t.yaw_rad)


def _touching(core: RobotCore, name: str) -> bool:
    hw = core.hardware
    world = getattr(hw, "world", None)
    if world is None or name not in world.box_names():
        return False
    cid, robot = hw.client_id, hw.robot_id  # type: ignore[attr-defined]
    return bool(p.getContactPoints(bodyA=robot, bodyB=world.body_id(name), physicsClientId=cid))


def run_blind_zone(config: RobotConfig, seed: int) -> BlindRun:
    run = BlindRun()
    rec = Recorder()
    with simulated_robot("room", seed, config=config, camera=True) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=5))
        for _ in range(8):
            driver.idle()
        core.submit(GoalCommand(x_m=GOAL_XY_M[0], y_m=GOAL_XY_M[1]))
        x0, y0, _ = _truth(core)
        for _ in range(round(TIMEOUT_S / core.config.gait.period_s)):
            driver.idle()
            now = core.now_s
            x, y, yaw = _truth(core)
            for event in core.drain_events():
                run.events.append(f"{event.stamp_s:.2f} {event.kind}: {event.text}")
                if event.kind != "bump":
                    continue
                if run.box_xy is None:
                    run.bumps_before_drop += 1
                elif run.bump_s is None:
                    run.bump_s, run.bump_xy, run.bump_yaw_rad = now, (x, y), yaw
            if run.box_xy is None and math.hypot(x - x0, y - y0) >= DROP_AFTER_M:
                bx, by = x + DROP_AHEAD_M * math.cos(yaw), y + DROP_AHEAD_M * math.sin(yaw)
                box = block("blind", bx, by, BOX_SIZE_M, yaw)
                core.submit(
                    SimBoxCommand(
                        action="add", name=box.name, center_m=box.center_m, size_m=box.size_m
                    )
                )
                run.box_xy = (bx, by)
                run.drop_s = now
            if run.contact_s is None and run.box_xy is not None and _touching(core, "blind"):
                run.contact_s, run.contact_xy = now, (x, y)
            stepping_back = run.bump_s is not None and now - run.bump_s <= BACK_OFF_WITHIN_S
            if stepping_back and run.bump_xy is not None:
                run.backed_off_m = max(
                    run.backed_off_m, backward_m(run.bump_xy, run.bump_yaw_rad, (x, y))
                )
            error = math.hypot(x - GOAL_XY_M[0], y - GOAL_XY_M[1])
            if core.navigator.state is NavState.GOAL_REACHED:
                if error > REACH_M:
                    run.false_reached.append(error)
                run.reached_s = now
                run.reached_detail = core.navigator.detail
                run.end_error_m = error
                break
        run.end_error_m = math.hypot(x - GOAL_XY_M[0], y - GOAL_XY_M[1])
    return run


def backward_m(
    from_xy: tuple[float, float], heading_rad: float, to_xy: tuple[float, float]
) -> float:
    """How far ``to_xy`` lies behind ``from_xy`` for a body heading ``heading_rad`` (negative
    when it lies ahead); motion sideways counts nothing."""
    dx, dy = to_xy[0] - from_xy[0], to_xy[1] - from_xy[1]
    return -(dx * math.cos(heading_rad) + dy * math.sin(heading_rad))


def score(run: BlindRun) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    """Stopping *before* the touch (the blanked view) counts as a stop 0 s and 0 m after it."""
    delay = pushed = math.inf
    if run.bump_s is not None and run.bump_xy is not None:
        touched_first = run.contact_s is not None and run.contact_s <= run.bump_s
        if touched_first and run.contact_s is not None and run.contact_xy is not None:
            delay = run.bump_s - run.contact_s
            pushed = math.dist(run.bump_xy, run.contact_xy)
        else:
            delay = pushed = 0.0
    metrics: dict[str, object] = {
        "box_xy_m": run.box_xy,
        "drop_s": run.drop_s,
        "contact_s": run.contact_s,
        "bumps_before_drop": run.bumps_before_drop,
        "bump_s": run.bump_s,
        "stop_delay_s": round(delay, 3) if math.isfinite(delay) else None,
        "pushed_after_contact_m": round(pushed, 3) if math.isfinite(pushed) else None,
        "backed_off_m": round(run.backed_off_m, 3),
        "reached_s": run.reached_s,
        "reached_detail": run.reached_detail,
        "end_truth_error_m": round(run.end_error_m, 3),
        "false_goal_reached_truth_m": [round(e, 3) for e in run.false_reached[:3]],
        "events": run.events[-12:],
    }
    criteria = (
        Criterion(
            "no bump reported before the box was there",
            run.bumps_before_drop == 0,
            f"{run.bumps_before_drop} bump(s) before the drop",
        ),
        at_most(
            "stopped (bump event) within 1 s of contact, or before it", delay, STOP_WITHIN_S, "s"
        ),
        at_most("body moved ≤ 5 cm after contact before stopping", pushed, STOP_WITHIN_M, "m"),
        Criterion(
            f"backed off within {BACK_OFF_WITHIN_S:.0f} s of the bump",
            run.bump_s is not None and run.backed_off_m >= BACK_OFF_MIN_M,
            f"{run.backed_off_m:.3f} m backwards (limit ≥ {BACK_OFF_MIN_M} m)"
            if run.bump_s is not None
            else "no bump",
        ),
        at_most("reached the goal (truth)", run.end_error_m, REACH_M, "m"),
        Criterion(
            '"goal reached" never said with the truth > 0.15 m away',
            not run.false_reached,
            f"said at truth {[round(e, 2) for e in run.false_reached[:3]]} m",
        ),
    )
    return metrics, criteria


@scenario(
    "blind-zone",
    "mode 5: a box dropped 0.5 m ahead (inside the camera's blind zone): stop, back off, "
    "go round, reach the goal; control: localisation off",
)
def blind_zone(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    metrics, criteria = score(run_blind_zone(config, options.seed))
    off = dataclasses.replace(
        config, localisation=dataclasses.replace(config.localisation, enabled=False)
    )
    c_metrics, c_criteria = score(run_blind_zone(off, options.seed))
    return ScenarioResult(
        "blind-zone",
        metrics,
        criteria,
        (ControlRun("localisation off (odometry alone)", c_metrics, c_criteria),),
    )
