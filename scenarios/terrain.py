"""Force-sensor and terrain tests (thesis 4.4), mode 2/4 and mode 6, on the PyBullet robot.

Scored on the simulator's ground truth (true pose, true contact forces); each scenario's
control runs the same task without the behaviour and must fail the same criteria.

- ``fsr-stone``: mode 3 walks forward until the right front foot stands on a 5 × 5 × 2 cm
  stone, then stands: all six feet carry load and the body stays level within 1°. Control:
  mode 1 (the stone lifts one corner and unloads other feet).
- ``fsr-step-down``: the ground is 1 cm lower ahead: the stance feet past the edge touch the
  lower floor, walking goes on level; on the flat floor mode 3 extends no leg. Control: mode 1.
- ``fsr-table-edge``: on a 0.7 m table, mode 3 walks to the edge forward, sideways, backward and
  at two diagonals: every time it stops and backs off and nothing leaves the table top.
  Control: mode 1 walking forward (falls off).
- ``obstacle-stop``: mode 2 walks at a box, switches to mode 4 and comes to rest within 0.15 m
  of the configured stop distance; the box is removed and it walks on. Control: mode 1 at the
  same speed (walks into the box).
- ``balance``: mode 6 on a platform that tilts to 10° (pitch, then roll) and on one rocking ±8°
  at 0.2 Hz: the body stays within 2° of level. Control: mode 1 on the pitch platform.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from hexapod.scenarios.harness import Driver, Recorder, base_config, simulated_robot
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    Sense,
    at_least,
    at_most,
    scenario,
)
from hexapod.sim.scenes import Scene
from hexapod.sim.terrain import (
    FRONT_FEET_X_M,
    obstacle_box_scene,
    rock_platform_scene,
    step_down_scene,
    stone_scene,
    tilt_platform_scene,
)
from robot_core.config import RobotConfig
from robot_core.messages import Mode, ModeCommand, RobotState, SimBoxCommand
from robot_core.rotations import tilt_rad
from robot_core.runtime.core import RobotCore

TABLE_HEIGHT_M = 0.7
WALK_SPEED = 0.08
STEP_EDGE_AHEAD_M = 0.10
"""The ``step-down`` scene's edge, ahead of the standing front feet."""
OBSTACLE_DISTANCE_M = 1.5
OBSTACLE_SIDE_M = 0.3
"""The ``step-down`` scene's edge, ahead of the standing front feet."""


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


STONE_SIZE_M = (0.05, 0.05, 0.02)
"""The scenario's stone: 5 × 5 × 2 cm, centred 4 mm behind RF's 2nd touchdown at WALK_SPEED."""
LEVEL_DEG = 1.0
"""Body tilt limit on the stone and the step. A 2 cm stone under one foot tilts a body that does
not adapt by ≈ 3° (measured in mode 1: 2.3–3.0°), a 1 cm step by ≈ 1.3°; mode 3 exists to
keep it level, so the limit is a third of the stone's uncompensated tilt."""
LOAD_THRESHOLD_N = 0.2
"""A foot carries load when its true contact force reaches the FSR's actuation force."""
STEP_LOADED_SHARE = 0.95
"""Share of stance leg-ticks past the step's edge in which the foot carries load (on the flat
floor the gait's own load transfer gives 0.96)."""


def _stone_run(
    config: RobotConfig, seed: int, mode: Mode
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    x, y = _rf_touchdown_xy(config, 2)
    scene = stone_scene("fsr-stone", (x - 0.004, y), STONE_SIZE_M)
    stone_h = STONE_SIZE_M[2]
    rec = Recorder()
    on_stone_foot_z: list[float] = []
    commanded_lift: list[float] = []
    with simulated_robot(scene, seed, config) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=int(mode)))
        nominal_z = -config.stance.body_height_m
        for _ in range(round(6.0 / config.gait.period_s)):
            driver.drive(forward=WALK_SPEED)
            feet = core.hardware.foot_positions_m()  # type: ignore[attr-defined]
            rf = feet[0]
            on_top = abs(rf[0] - x) < 0.03 and abs(rf[1] - y) < 0.03
            if on_top and core.gait.swing_tick[0] < 0:
                on_stone_foot_z.append(float(rf[2]) - config.sim.foot_radius_m)
                commanded_lift.append(float(core.gait.feet[0, 2] - nominal_z))
            if len(on_stone_foot_z) >= 4:
                break  # RF stands on the stone: stop there and stand
        # Stand with RF on the stone; score the true loads and tilt of the last 0.5 s.
        forces = []
        for _ in range(round(1.5 / config.gait.period_s)):
            driver.idle()
            assert core.frame is not None
            forces.append(core.frame.foot_force_n.copy())
        rf_end = core.hardware.foot_positions_m()[0]  # type: ignore[attr-defined]
    last = round(0.5 / config.gait.period_s)
    load = np.mean(np.array(forces)[-last:], axis=0)
    standing_tilt = float(rec.tilt_deg()[-last:].max())
    tilt = rec.max_tilt_deg()
    sole_end = float(rf_end[2]) - config.sim.foot_radius_m
    stood = len(on_stone_foot_z) > 0 and abs(sole_end - stone_h) < 0.008
    lift = float(np.median(commanded_lift)) if commanded_lift else math.nan
    metrics: dict[str, object] = {
        "stone_size_m": STONE_SIZE_M,
        "stone_xy_m": (round(x - 0.004, 3), round(y, 3)),
        "ticks_rf_on_stone_walking": len(on_stone_foot_z),
        "rf_sole_height_standing_m": round(float(rf_end[2]) - config.sim.foot_radius_m, 4),
        "rf_commanded_lift_m": round(lift, 4),
        "foot_loads_standing_n": [round(float(f), 2) for f in load],
        "min_foot_load_standing_n": round(float(load.min()), 3),
        "standing_tilt_deg": round(standing_tilt, 3),
        "max_tilt_deg": round(tilt, 3),
        "collisions": sorted(rec.collisions),
    }
    criteria = (
        Criterion(
            "the right front foot stands on the stone (true sole height within 8 mm of its top)",
            stood,
            f"sole {metrics['rf_sole_height_standing_m']} m, stone top {stone_h} m",
        ),
        at_least(
            f"all six feet carry load standing on it (true force ≥ {LOAD_THRESHOLD_N} N)",
            float(load.min()),
            LOAD_THRESHOLD_N,
            "N",
        ),
        at_most(f"body level within {LEVEL_DEG:g}° throughout", tilt, LEVEL_DEG, "°"),
        Criterion(
            "no fall", not rec.fallen and not rec.collisions, f"contacts {sorted(rec.collisions)}"
        ),
    )
    return metrics, criteria


@scenario("fsr-stone", "mode 3: a stone under a foot stops that leg at the stone's height")
def fsr_stone(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    metrics, criteria = _stone_run(config, options.seed, Mode.SENSOR_TOUCH)
    control = ControlRun(
        "mode 1 (no force sensing) onto the stone",
        *_stone_run(config, options.seed, Mode.WALK),
    )
    return ScenarioResult("fsr-stone", metrics, criteria, (control,))


# --- fsr-step-down --------------------------------------------------------------------------


def _step_run(config: RobotConfig, seed: int, mode: Mode, scene: Scene | str) -> dict[str, object]:
    rec = Recorder()
    extended = 0
    no_ground = 0
    beyond = loaded = 0
    edge_x = FRONT_FEET_X_M + STEP_EDGE_AHEAD_M
    with simulated_robot(scene, seed, config) as core:
        driver = Driver(core, rec)
        core.submit(ModeCommand(mode=int(mode)))
        start_x = core.state.pose_truth.x_m  # type: ignore[union-attr]
        for _ in range(round(10.0 / config.gait.period_s)):
            driver.drive(forward=WALK_SPEED)
            extended += int(
                np.count_nonzero((core.gait.swing_tick >= 0) & (core.gait.moving_state == 1))
            )
            no_ground += len(core.gait.no_ground)
            assert core.frame is not None
            feet = core.hardware.foot_positions_m()  # type: ignore[attr-defined]
            past = (core.gait.swing_tick < 0) & (feet[:, 0] > edge_x + 0.02)
            beyond += int(past.sum())
            loaded += int((past & (core.frame.foot_force_n >= LOAD_THRESHOLD_N)).sum())
        end = core.state
        feet_z = core.hardware.foot_positions_m()[:, 2] - config.sim.foot_radius_m  # type: ignore[attr-defined]
    moved = end.pose_truth.x_m - start_x  # type: ignore[union-attr]
    return {
        "walked_m": round(moved, 3),
        "ticks_in_moving_state_1": extended,
        "no_ground_events": no_ground,
        "stance_leg_ticks_past_edge": beyond,
        "loaded_share_past_edge": round(loaded / beyond, 4) if beyond else math.nan,
        "front_feet_sole_height_m": round(float(min(feet_z[0], feet_z[3])), 4),
        "max_tilt_deg": round(rec.max_tilt_deg(), 3),
        "mode_status": end.mode_status,
    }


def _step_criteria(m: dict[str, object]) -> tuple[Criterion, ...]:
    share = float(m["loaded_share_past_edge"])  # type: ignore[arg-type]
    return (
        at_least(
            f"stance feet past the edge touch the lower floor (true force ≥ {LOAD_THRESHOLD_N} N "
            f"in ≥ {100 * STEP_LOADED_SHARE:g} % of leg-ticks)",
            100 * share if math.isfinite(share) else 0.0,
            100 * STEP_LOADED_SHARE,
            "%",
        ),
        at_most(
            "front feet on the lower ground at the end (sole ≤ 3 mm above it)",
            float(m["front_feet_sole_height_m"]),  # type: ignore[arg-type]
            0.003,
            "m",
        ),
        Criterion(
            "no false edge",
            m["no_ground_events"] == 0,
            f"{m['no_ground_events']} no-ground events",
        ),
        at_least("walking went on past the step (≥ 0.5 m)", float(m["walked_m"]), 0.5, "m"),  # type: ignore[arg-type]
        at_most(
            f"body level within {LEVEL_DEG:g}°",
            float(m["max_tilt_deg"]),  # type: ignore[arg-type]
            LEVEL_DEG,
            "°",
        ),
    )


@scenario("fsr-step-down", "mode 3: the ground 1 cm lower ahead: legs extend, find it, walk on")
def fsr_step_down(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    step = step_down_scene(edge_ahead_m=STEP_EDGE_AHEAD_M)
    metrics = _step_run(config, options.seed, Mode.SENSOR_TOUCH, step)
    flat = _step_run(config, options.seed, Mode.SENSOR_TOUCH, "empty")
    metrics["flat_floor_ticks_in_moving_state_1"] = flat["ticks_in_moving_state_1"]
    criteria = (
        *_step_criteria(metrics),
        Criterion(
            "on the flat floor (no step) mode 3 extends no leg",
            flat["ticks_in_moving_state_1"] == 0,
            f"{flat['ticks_in_moving_state_1']} leg-ticks in moving state 1 on the flat floor",
        ),
    )
    control_m = _step_run(config, options.seed, Mode.WALK, step)
    control = ControlRun(
        "mode 1 (no force sensing) on the step", control_m, _step_criteria(control_m)
    )
    return ScenarioResult("fsr-step-down", metrics, criteria, (control,))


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


def _edge_run(config: RobotConfig, approach: Approach, seed: int, sensing: bool) -> EdgeRun:
    rec = Recorder()
    speed = (approach.forward * WALK_SPEED, approach.sideways * WALK_SPEED)
    min_z = math.inf
    no_ground_at: tuple[float, float] | None = None
    with simulated_robot("table", seed, config) as core:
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


def _edge_criterion(r: EdgeRun, dip_limit_m: float) -> Criterion:
    ok = r.stopped_at_edge and r.backed_off_m >= 0.01 and not r.fell
    dip = r.lowest_part_below_table_top_m
    return Criterion(
        f"{r.approach}: stops, backs off, stays on the table",
        ok and dip <= dip_limit_m,
        f"stopped={r.stopped_at_edge}, backed {r.backed_off_m} m, lowest part "
        f"{dip:.3f} m below the top (limit {dip_limit_m:.3f} m)",
    )


@scenario("fsr-table-edge", "mode 3 on a 0.7 m table, five approach directions; mode 1 falls")
def fsr_table_edge(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    probe = config.gait.probe_depth_m
    runs = [_edge_run(config, a, options.seed, sensing=True) for a in APPROACHES]
    control = _edge_run(config, APPROACHES[0], options.seed, sensing=False)
    # A probing foot dips over the edge by at most the probe depth; nothing else goes lower.
    dip_limit = probe + 0.015
    criteria = tuple(_edge_criterion(r, dip_limit) for r in runs)
    metrics = {
        "runs": [dataclasses.asdict(r) for r in runs],
        "table_height_m": TABLE_HEIGHT_M,
    }
    controls = (
        ControlRun(
            "mode 1 (no force sensing) walking forward to the edge",
            dataclasses.asdict(control),
            (_edge_criterion(control, dip_limit),),
        ),
    )
    return ScenarioResult("fsr-table-edge", metrics, criteria, controls)


# --- obstacle-stop ---------------------------------------------------------------------------


OBSTACLE_STOP_TOLERANCE_M = 0.15
"""The robot comes to rest this close to the configured stop distance (corridor length)."""


def _obstacle_run(
    config: RobotConfig, seed: int, watching: bool
) -> tuple[dict[str, object], tuple[Criterion, ...]]:
    """Mode 2 (``watching``) or, as the control, mode 1 teleop at mode 2's speed, towards the
    box; then the box is removed."""
    scene = obstacle_box_scene(distance_m=OBSTACLE_DISTANCE_M, side_m=OBSTACLE_SIDE_M)
    near_face_x = OBSTACLE_DISTANCE_M - OBSTACLE_SIDE_M / 2
    stop_distance = config.obstacle_check.corridor.distance_m
    speed = config.obstacle_check.speed_m_s
    rec = Recorder()
    with simulated_robot(scene, seed, config, camera=watching) as core:
        driver = Driver(core, rec)

        def tick() -> RobotState:
            return driver.idle() if watching else driver.drive(forward=speed)

        if watching:
            core.submit(ModeCommand(mode=int(Mode.OBSTACLE_CHECK)))
        stopped_at = None
        for _ in range(round(25.0 / config.gait.period_s)):
            state = tick()
            if state.mode == int(Mode.OBSTACLE_STOP) and state.command.forward_m_s == 0.0:
                stopped_at = state.pose_truth
                break
            if rec.collisions:
                break  # walked into the box
        driver.for_seconds(1.0)
        held = core.state
        feet = core.hardware.foot_positions_m()  # type: ignore[attr-defined]
        gap = float(near_face_x - (feet[:, 0].max() + config.sim.foot_radius_m))
        core.submit(SimBoxCommand(action="remove", name="obstacle"))
        t_removed = core.now_s
        resumed_at = None
        for _ in range(round(8.0 / config.gait.period_s)):
            state = tick()
            if (
                resumed_at is None
                and state.mode == int(Mode.OBSTACLE_CHECK)
                and state.command.forward_m_s > 0
            ):
                resumed_at = core.now_s
        end = core.state
    assert held.pose_truth is not None and end.pose_truth is not None
    rest_distance = near_face_x - held.pose_truth.x_m
    walked_after = (end.pose_truth.x_m - held.pose_truth.x_m) if stopped_at else 0.0
    metrics: dict[str, object] = {
        "stopped": stopped_at is not None,
        "rest_x_m": round(held.pose_truth.x_m, 3),
        "configured_stop_distance_m": stop_distance,
        "body_centre_to_box_at_rest_m": round(rest_distance, 3),
        "gap_front_foot_to_box_m": round(gap, 3),
        "held_mode": held.mode,
        "resumed_after_removal_s": round(resumed_at - t_removed, 2) if resumed_at else None,
        "walked_after_removal_m": round(walked_after, 3),
        "collisions": sorted(rec.collisions),
    }
    criteria = (
        Criterion(
            "mode 2 switched to mode 4 and stopped",
            stopped_at is not None and held.mode == int(Mode.OBSTACLE_STOP),
            f"held mode {held.mode}, stopped={stopped_at is not None}",
        ),
        at_most(
            f"came to rest within {OBSTACLE_STOP_TOLERANCE_M} m of the configured stop distance "
            f"({stop_distance} m, body centre to the box's near face)",
            abs(rest_distance - stop_distance),
            OBSTACLE_STOP_TOLERANCE_M,
            "m",
        ),
        Criterion("no contact", not rec.collisions, f"contacts {sorted(rec.collisions) or 'none'}"),
        Criterion(
            "resumed in mode 2 after the box was removed",
            resumed_at is not None,
            f"after {metrics['resumed_after_removal_s']} s",
        ),
        at_least("walked on (≥ 0.2 m)", walked_after, 0.2, "m"),
    )
    return metrics, criteria


@scenario("obstacle-stop", "mode 2 stops before a box (mode 4), walks on when it is removed")
def obstacle_stop(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    metrics, criteria = _obstacle_run(config, options.seed, watching=True)
    control = ControlRun(
        "mode 1 at mode 2's speed into the box (no obstacle check)",
        *_obstacle_run(config, options.seed, watching=False),
    )
    return ScenarioResult("obstacle-stop", metrics, criteria, (control,))


# --- balance --------------------------------------------------------------------------------


def _balance_run(
    config: RobotConfig, scene: Scene, seconds: float, seed: int, balancing: bool
) -> dict[str, float]:
    rec = Recorder()
    plate: list[float] = []
    with simulated_robot(scene, seed, config) as core:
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


BALANCE_LIMIT_DEG = 2.0


def _balance_criterion(name: str, r: dict[str, float], platform_min_deg: float) -> Criterion:
    return Criterion(
        f"{name}: body within ±{BALANCE_LIMIT_DEG:g}° of level",
        r["max_body_tilt_deg"] <= BALANCE_LIMIT_DEG
        and r["max_platform_tilt_deg"] >= platform_min_deg
        and not r["collisions"],
        f"body ≤ {r['max_body_tilt_deg']}° while the platform reached "
        f"{r['max_platform_tilt_deg']}° (≥ {platform_min_deg}° needed)",
        r["max_body_tilt_deg"],
        BALANCE_LIMIT_DEG,
        Sense.AT_MOST,
    )


@scenario("balance", "mode 6 on a platform tilting to 10° and one rocking ±8°: body within 2°")
def balance(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    scenes = {
        "tilt pitch 10°": (tilt_platform_scene("balance-pitch", 0.0, 10.0, 1.0, 3.0), 8.0, 9.5),
        "tilt roll 10°": (tilt_platform_scene("balance-roll", 10.0, 0.0, 1.0, 3.0), 8.0, 9.5),
        "rock ±8° at 0.2 Hz": (rock_platform_scene("balance-rock", 0.0, 8.0, 0.2), 12.0, 7.5),
    }
    results = {
        name: _balance_run(config, s, t, options.seed, True) for name, (s, t, _) in scenes.items()
    }
    criteria = tuple(
        _balance_criterion(name, results[name], reach) for name, (_, _, reach) in scenes.items()
    )
    pitch, seconds, reach = scenes["tilt pitch 10°"]
    control = _balance_run(config, pitch, seconds, options.seed, False)
    controls = (
        ControlRun(
            "mode 1 (no balancing) on the pitch platform",
            control,
            (_balance_criterion("tilt pitch 10°", control, reach),),
        ),
    )
    return ScenarioResult("balance", {"runs": results}, criteria, controls)
