"""Force-sensor and terrain tests (thesis 4.4), mode 2/4 and mode 6, on the PyBullet robot.

- ``fsr-stone``: mode 3 walking forward; the right front foot meets a 2 cm stone: the leg stops
  at the stone's height and the body stays level within 5°.
- ``fsr-step-down``: the ground is 1 cm lower ahead: legs extend (moving state 1), find the
  ground and walking goes on.
- ``fsr-table-edge``: on a 0.7 m table, mode 3 walks to the edge forward, sideways, backward and
  at two diagonals: every time it stops and backs off and nothing leaves the table top; the
  mode-1 control run without the sensors falls off.
- ``obstacle-stop``: mode 2 walks at a box, switches to mode 4 and stops short of it; the box is
  removed and it walks on.
- ``balance``: mode 6 on a platform that tilts to 10° (pitch, then roll) and on one rocking ±8°
  at 0.2 Hz: the body stays within 2° of level; the control run without balancing tilts with
  the platform.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from robot_core.config import RobotConfig
from robot_core.messages import Mode, ModeCommand, SimBoxCommand
from robot_core.rotations import tilt_rad
from robot_core.runtime.core import RobotCore
from scenarios.harness import Driver, Recorder, simulated_robot
from scenarios.registry import (
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)
from sim.scenes import Scene
from sim.terrain import rock_platform_scene, stone_scene, tilt_platform_scene

TABLE_HEIGHT_M = 0.7
WALK_SPEED = 0.08


def _min_link_z(core: RobotCore) -> float:
    aabbs = core.hardware.link_aabbs_m()  # type: ignore[attr-defined]
    return float(min(lo[2] for lo, _ in aabbs.values()))


# --- fsr-stone ------------------------------------------------------------------------------


def _rf_touchdown_xy(config: RobotConfig, step: int) -> tuple[float, float]:
    """Where RF lands (world xy) on its ``step``-th step walking forward in mode 3 on flat
    ground: the gait alone, no physics (the stance feet are world-fixed)."""
    from robot_core.gait import GaitParams, GaitRequest, Twist, gait_step, initial_state
    from robot_core.kinematics import BodyKinematics
    from robot_core.odometry import Pose2, body_motion_from_feet, integrate

    kin = BodyKinematics(config)
    params = GaitParams.from_config(config.gait, kin.neutral_feet)
    state = initial_state(params)
    pose = Pose2()
    landed = 0
    for _ in range(2000):
        prev = state
        state = gait_step(state, GaitRequest(Twist(WALK_SPEED), contacts=(True,) * 6), params)
        pose = integrate(pose, *body_motion_from_feet(prev.feet, state.feet, prev.stance))
        if prev.swing_tick[0] >= 0 and state.swing_tick[0] < 0:
            landed += 1
            if landed == step:
                x, y = state.feet[0, :2]
                c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
                return (pose.x_m + c * x - s * y, pose.y_m + s * x + c * y)
    raise RuntimeError("RF never landed")


@scenario("fsr-stone", "mode 3: a stone under a foot stops that leg at the stone's height")
def fsr_stone(options: ScenarioOptions) -> ScenarioResult:
    config = RobotConfig()
    x, y = _rf_touchdown_xy(config, 2)
    stone_h = 0.02
    scene = stone_scene("fsr-stone", (x - 0.004, y), (0.05, 0.05, stone_h))
    rec = Recorder()
    on_stone_foot_z: list[float] = []
    commanded_lift: list[float] = []
    with simulated_robot(scene, options.seed, config, ideal_sensors=options.ideal_sensors) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=int(Mode.SENSOR_TOUCH)))
        nominal_z = -config.stance.body_height_m
        for _ in range(round(6.0 / config.gait.period_s)):
            driver.drive(forward=WALK_SPEED)
            feet = core.hardware.foot_positions_m()  # type: ignore[attr-defined]
            rf = feet[0]
            on_top = abs(rf[0] - x) < 0.03 and abs(rf[1] - y) < 0.03
            if on_top and core.gait.swing_tick[0] < 0:
                on_stone_foot_z.append(float(rf[2]) - config.sim.foot_radius_m)
                commanded_lift.append(float(core.gait.feet[0, 2] - nominal_z))
        driver.for_seconds(0.5)
    tilt = rec.max_tilt_deg()
    stood = len(on_stone_foot_z) > 0
    stone_top = float(np.median(on_stone_foot_z)) if stood else math.nan
    lift = float(np.median(commanded_lift)) if stood else math.nan
    metrics = {
        "stone_height_m": stone_h,
        "stone_xy_m": (round(x, 3), round(y, 3)),
        "ticks_rf_on_stone": len(on_stone_foot_z),
        "rf_sole_height_on_stone_m": round(stone_top, 4),
        "rf_commanded_lift_m": round(lift, 4),
        "max_tilt_deg": round(tilt, 2),
        "collisions": sorted(rec.collisions),
    }
    criteria = (
        Criterion(
            "the right front foot stood on the stone", stood, f"{len(on_stone_foot_z)} ticks"
        ),
        at_most(
            "the leg stopped at the stone's height (±8 mm)", abs(stone_top - stone_h), 0.008, "m"
        ),
        at_least("the leg was stopped early (commanded ≥ 1 cm above nominal)", lift, 0.01, "m"),
        at_most("robot level within 5°", tilt, 5.0, "°"),
        Criterion(
            "no fall", not rec.fallen and not rec.collisions, f"contacts {sorted(rec.collisions)}"
        ),
    )
    return ScenarioResult("fsr-stone", metrics, criteria)


# --- fsr-step-down --------------------------------------------------------------------------


@scenario("fsr-step-down", "mode 3: the ground 1 cm lower ahead: legs extend, find it, walk on")
def fsr_step_down(options: ScenarioOptions) -> ScenarioResult:
    config = RobotConfig()
    rec = Recorder()
    extended = 0
    no_ground = 0
    with simulated_robot(
        "step-down", options.seed, config, ideal_sensors=options.ideal_sensors
    ) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=int(Mode.SENSOR_TOUCH)))
        start_x = core.state.pose_truth.x_m  # type: ignore[union-attr]
        for _ in range(round(10.0 / config.gait.period_s)):
            driver.drive(forward=WALK_SPEED)
            extended += int(
                np.count_nonzero((core.gait.swing_tick >= 0) & (core.gait.moving_state == 1))
            )
            no_ground += len(core.gait.no_ground)
        end = core.state
        feet_z = core.hardware.foot_positions_m()[:, 2] - config.sim.foot_radius_m  # type: ignore[attr-defined]
    moved = end.pose_truth.x_m - start_x  # type: ignore[union-attr]
    front_down = float(min(feet_z[0], feet_z[3]))
    metrics = {
        "walked_m": round(moved, 3),
        "ticks_in_moving_state_1": extended,
        "no_ground_events": no_ground,
        "front_feet_sole_height_m": round(front_down, 4),
        "max_tilt_deg": round(rec.max_tilt_deg(), 2),
        "mode_status": end.mode_status,
    }
    criteria = (
        Criterion("legs extended (moving state 1)", extended > 0, f"{extended} leg-ticks"),
        at_most("front feet found the lower ground (sole ≤ 3 mm above it)", front_down, 0.003, "m"),
        Criterion("no false edge", no_ground == 0, f"{no_ground} no-ground events"),
        at_least("walking went on past the step (≥ 0.5 m)", moved, 0.5, "m"),
        at_most("robot level within 5°", rec.max_tilt_deg(), 5.0, "°"),
    )
    return ScenarioResult("fsr-step-down", metrics, criteria)


# --- fsr-table-edge -------------------------------------------------------------------------


@dataclass(frozen=True)
class Approach:
    name: str
    forward: float
    sideways: float


APPROACHES = (
    Approach("forward", 1.0, 0.0),
    Approach("sideways", 0.0, 1.0),
    Approach("backward", -1.0, 0.0),
    Approach("diagonal front-left", 0.7071, 0.7071),
    Approach("diagonal back-right", -0.7071, -0.7071),
)


@dataclass(frozen=True)
class EdgeRun:
    approach: str
    sensing: bool
    stopped_at_edge: bool
    backed_off_m: float
    lowest_part_below_table_top_m: float
    fell: bool
    final_status: str


def _edge_run(approach: Approach, seed: int, sensing: bool, ideal_sensors: bool = False) -> EdgeRun:
    config = RobotConfig()
    rec = Recorder()
    speed = (approach.forward * WALK_SPEED, approach.sideways * WALK_SPEED)
    min_z = math.inf
    no_ground_at: tuple[float, float] | None = None
    with simulated_robot("table", seed, config, ideal_sensors=ideal_sensors) as core:
        driver = Driver(core, rec)
        mode = Mode.SENSOR_TOUCH if sensing else Mode.WALK
        core.submit(ModeCommand(mode=int(mode)))
        for _ in range(round(14.0 / config.gait.period_s)):
            state = driver.drive(forward=speed[0], sideways=speed[1])
            min_z = min(min_z, _min_link_z(core))
            if no_ground_at is None and "no ground" in state.mode_status:
                t = state.pose_truth
                no_ground_at = (t.x_m, t.y_m)  # type: ignore[union-attr]
            if min_z < TABLE_HEIGHT_M - 0.3:
                break  # fallen off
        end = core.state
    truth = end.pose_truth
    assert truth is not None
    backed = math.nan
    if no_ground_at is not None:
        d = np.array([truth.x_m - no_ground_at[0], truth.y_m - no_ground_at[1]])
        direction = np.array([approach.forward, approach.sideways])
        backed = float(-d @ direction / np.linalg.norm(direction))
    return EdgeRun(
        approach=approach.name,
        sensing=sensing,
        stopped_at_edge=no_ground_at is not None and "stopped" in end.mode_status,
        backed_off_m=round(backed, 3),
        lowest_part_below_table_top_m=round(TABLE_HEIGHT_M - min_z, 3),
        fell=bool(min_z < TABLE_HEIGHT_M - 0.1),
        final_status=end.mode_status,
    )


@scenario("fsr-table-edge", "mode 3 on a 0.7 m table, five approach directions; mode 1 falls")
def fsr_table_edge(options: ScenarioOptions) -> ScenarioResult:
    probe = RobotConfig().gait.probe_depth_m
    ideal = options.ideal_sensors
    runs = [_edge_run(a, options.seed, sensing=True, ideal_sensors=ideal) for a in APPROACHES]
    control = _edge_run(APPROACHES[0], options.seed, sensing=False, ideal_sensors=ideal)
    # A probing foot dips over the edge by at most the probe depth; nothing else goes lower.
    dip_limit = probe + 0.015
    criteria = []
    for r in runs:
        ok = r.stopped_at_edge and r.backed_off_m >= 0.01 and not r.fell
        dip = r.lowest_part_below_table_top_m
        criteria.append(
            Criterion(
                f"{r.approach}: stops, backs off, stays on the table",
                ok and dip <= dip_limit,
                f"stopped={r.stopped_at_edge}, backed {r.backed_off_m} m, lowest part "
                f"{dip:.3f} m below the top (limit {dip_limit:.3f} m)",
            )
        )
    criteria.append(
        Criterion(
            "control: mode 1 without sensors falls off",
            control.fell,
            f"lowest part {control.lowest_part_below_table_top_m} m below the top",
        )
    )
    metrics = {
        "runs": [dataclasses.asdict(r) for r in runs],
        "control": dataclasses.asdict(control),
        "table_height_m": TABLE_HEIGHT_M,
    }
    return ScenarioResult("fsr-table-edge", metrics, tuple(criteria))


# --- obstacle-stop ---------------------------------------------------------------------------


@scenario("obstacle-stop", "mode 2 stops before a box (mode 4), walks on when it is removed")
def obstacle_stop(options: ScenarioOptions) -> ScenarioResult:
    config = RobotConfig()
    rec = Recorder()
    modes_seen: list[int] = []
    with simulated_robot(
        "obstacle-box", options.seed, config, camera=True, ideal_sensors=options.ideal_sensors
    ) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=int(Mode.OBSTACLE_CHECK)))
        stopped_at = None
        for _ in range(round(25.0 / config.gait.period_s)):
            state = driver.idle()
            modes_seen.append(state.mode)
            if state.mode == int(Mode.OBSTACLE_STOP) and state.command.forward_m_s == 0.0:
                stopped_at = state.pose_truth
                break
        driver.for_seconds(1.0)
        held = core.state
        feet = core.hardware.foot_positions_m()  # type: ignore[attr-defined]
        gap = float(1.5 - 0.15 - (feet[:, 0].max() + config.sim.foot_radius_m))
        core.submit(SimBoxCommand(action="remove", name="obstacle"))
        t_removed = core.now_s
        resumed_at = None
        for _ in range(round(8.0 / config.gait.period_s)):
            state = driver.idle()
            modes_seen.append(state.mode)
            if (
                resumed_at is None
                and state.mode == int(Mode.OBSTACLE_CHECK)
                and state.command.forward_m_s > 0
            ):
                resumed_at = core.now_s
        end = core.state
    walked_after = (end.pose_truth.x_m - held.pose_truth.x_m) if stopped_at else 0.0  # type: ignore[union-attr]
    metrics = {
        "stopped": stopped_at is not None,
        "stop_x_m": round(stopped_at.x_m, 3) if stopped_at else None,
        "gap_front_foot_to_box_m": round(gap, 3),
        "held_mode": held.mode,
        "resumed_after_removal_s": round(resumed_at - t_removed, 2) if resumed_at else None,
        "walked_after_removal_m": round(walked_after, 3),
        "collisions": sorted(rec.collisions),
    }
    criteria = (
        Criterion(
            "mode 2 switched to mode 4 and stopped",
            stopped_at is not None and held.mode == 4,
            f"held mode {held.mode}, stopped={stopped_at is not None}",
        ),
        at_least("stopped short of the box (gap ≥ 0.1 m)", gap, 0.1, "m"),
        Criterion("no contact", not rec.collisions, f"contacts {sorted(rec.collisions) or 'none'}"),
        Criterion(
            "resumed in mode 2 after the box was removed",
            resumed_at is not None,
            f"after {metrics['resumed_after_removal_s']} s",
        ),
        at_least("walked on (≥ 0.2 m)", walked_after, 0.2, "m"),
    )
    return ScenarioResult("obstacle-stop", metrics, criteria)


# --- balance --------------------------------------------------------------------------------


def _balance_run(
    scene: Scene, seconds: float, seed: int, balancing: bool, ideal_sensors: bool = False
) -> dict[str, float]:
    config = RobotConfig()
    rec = Recorder()
    plate: list[float] = []
    with simulated_robot(scene, seed, config, ideal_sensors=ideal_sensors) as core:
        driver = Driver(core, rec)
        if balancing:
            core.submit(ModeCommand(mode=int(Mode.BALANCING)))
        for _ in range(round(seconds / config.gait.period_s)):
            driver.idle()
            assert core.frame is not None
            raw = core.frame.extras.get("platform_rpy_rad")
            rpy = np.asarray(raw, dtype=float) if raw is not None else np.zeros(3)
            plate.append(math.degrees(float(tilt_rad(rpy[0], rpy[1]))))
    tilt = rec.tilt_deg()
    return {
        "max_platform_tilt_deg": round(max(plate), 2),
        "max_body_tilt_deg": round(float(tilt.max()), 2),
        "rms_body_tilt_deg": round(float(np.sqrt(np.mean(tilt**2))), 2),
        "collisions": float(len(rec.collisions)),
    }


@scenario("balance", "mode 6 on a platform tilting to 10° and one rocking ±8°: body within 2°")
def balance(options: ScenarioOptions) -> ScenarioResult:
    scenes = {
        "tilt pitch 10°": (tilt_platform_scene("balance-pitch", 0.0, 10.0, 1.0, 3.0), 8.0),
        "tilt roll 10°": (tilt_platform_scene("balance-roll", 10.0, 0.0, 1.0, 3.0), 8.0),
        "rock ±8° at 0.2 Hz": (rock_platform_scene("balance-rock", 0.0, 8.0, 0.2), 12.0),
    }
    ideal = options.ideal_sensors
    results = {
        name: _balance_run(s, t, options.seed, True, ideal) for name, (s, t) in scenes.items()
    }
    control = _balance_run(scenes["tilt pitch 10°"][0], 8.0, options.seed, False, ideal)
    criteria = [
        Criterion(
            f"{name}: body within ±2° of level",
            r["max_body_tilt_deg"] <= 2.0
            and r["max_platform_tilt_deg"] >= 7.5
            and not r["collisions"],
            f"body ≤ {r['max_body_tilt_deg']}° while the platform reached "
            f"{r['max_platform_tilt_deg']}°",
        )
        for name, r in results.items()
    ]
    criteria.append(
        at_least(
            "control without balancing tilts with the platform",
            control["max_body_tilt_deg"],
            7.5,
            "°",
        )
    )
    return ScenarioResult("balance", {"runs": results, "control_mode_1": control}, tuple(criteria))
