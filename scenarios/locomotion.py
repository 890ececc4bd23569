"""Locomotion scenarios: walk straight at full speed, turn 90° in place.

- ``walk``: 20 s at full forward speed on the flat floor. Controls: the two regressions
  docs/architecture.md documents, as config overrides — the tripod without its double support
  (``gait.double_support_s = 0``) and stiff simulated servos (``sim.position_gain = 0.25``,
  ``sim.velocity_gain = 1.0``); both slip the stance feet and walk ≈ 15 % short.
- ``turn``: 90° in place, closing the loop on odometry. Control: the same turn with the
  odometry's heading from the stance feet instead of the gyro on stiff servos, whose feet slip
  while they turn: the odometry then believes a turn the body did not make.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hexapod.scenarios.harness import Driver, Recorder, base_config, simulated_robot
from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)
from robot_core.config import RobotConfig

WALK_SECONDS = 20.0
TURN_ANGLE_RAD = math.pi / 2
TURN_TIMEOUT_S = 15.0

WALK_DISTANCE_RATIO = 0.95
"""The walked distance against the commanded one (speed × time)."""
WALK_DRIFT_SHARE = 0.03
WALK_ODOMETRY_SHARE = 0.03
LEVEL_TILT_DEG = 2.0
"""Walking and turning on a flat floor keep the body this level."""
TURN_TOLERANCE_DEG = 3.0
TURN_DRIFT_M = 0.02
"""Turning in place moves the body centre at most this far."""

STIFF_POSITION_GAIN = 0.25
STIFF_VELOCITY_GAIN = 1.0


def no_double_support(config: RobotConfig) -> RobotConfig:
    """The documented regression: tripod swings follow each other with no all-feet-down time."""
    return dataclasses.replace(config, gait=dataclasses.replace(config.gait, double_support_s=0.0))


def stiff_gains(config: RobotConfig) -> RobotConfig:
    """The documented regression: stiff simulated servos, whose stance legs fight and slip."""
    sim = dataclasses.replace(
        config.sim, position_gain=STIFF_POSITION_GAIN, velocity_gain=STIFF_VELOCITY_GAIN
    )
    return dataclasses.replace(config, sim=sim)


def feet_heading(config: RobotConfig) -> RobotConfig:
    """Odometry's heading from the stance feet instead of the gyro."""
    odometry = dataclasses.replace(config.odometry, heading_source="feet")
    return dataclasses.replace(config, odometry=odometry)


def _no_fall(rec: Recorder) -> Criterion:
    ok = not rec.fallen and not rec.collisions
    return Criterion(
        "no fall", ok, f"fallen={rec.fallen}, non-foot contacts={sorted(rec.collisions)}"
    )


def _walk_run(config: RobotConfig, seed: int) -> tuple[dict[str, Any], tuple[Criterion, ...]]:
    speed = config.gait.max_forward_m_s
    rec = Recorder()
    with simulated_robot("empty", seed, config) as core:
        rec.add(core.state)
        driver = Driver(core, rec)
        driver.for_seconds(WALK_SECONDS, forward=speed)
        driver.for_seconds(1.0)  # stop and stand
    truth = np.array(rec.truth_xyz)
    moved = truth[-1, :2] - truth[0, :2]
    commanded = speed * WALK_SECONDS
    distance = float(moved[0])
    lateral = float(abs(moved[1]))
    odom_error = float(np.linalg.norm(np.array(rec.odom_xy_yaw[-1][:2]) - moved))
    tilt = rec.max_tilt_deg()
    ref = max(distance, 1e-9)
    metrics = {
        "commanded_distance_m": commanded,
        "distance_m": round(distance, 4),
        "distance_ratio": round(distance / commanded, 4),
        "lateral_drift_m": round(lateral, 4),
        "lateral_drift_share": round(lateral / ref, 4),
        "odometry_error_m": round(odom_error, 4),
        "odometry_error_share": round(odom_error / ref, 4),
        "max_tilt_deg": round(tilt, 3),
        "non_foot_contacts": sorted(rec.collisions),
        "fallen": rec.fallen,
        "sim_seconds": round(rec.t_s[-1] - rec.t_s[0], 3),
    }
    criteria = (
        at_least(
            f"distance ≥ {WALK_DISTANCE_RATIO} × commanded",
            distance / commanded,
            WALK_DISTANCE_RATIO,
            "×",
        ),
        at_most(f"max body tilt ≤ {LEVEL_TILT_DEG:g}°", tilt, LEVEL_TILT_DEG, "°"),
        at_most(
            f"lateral drift ≤ {100 * WALK_DRIFT_SHARE:g} % of distance",
            100 * lateral / ref,
            100 * WALK_DRIFT_SHARE,
            "%",
        ),
        at_most(
            f"odometry error ≤ {100 * WALK_ODOMETRY_SHARE:g} % of distance",
            100 * odom_error / ref,
            100 * WALK_ODOMETRY_SHARE,
            "%",
        ),
        _no_fall(rec),
    )
    return metrics, criteria


@scenario("walk", "full forward speed for 20 s on flat floor: distance, tilt, drift, odometry")
def walk(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    metrics, criteria = _walk_run(config, options.seed)
    controls = tuple(
        ControlRun(name, *_walk_run(override(config), options.seed))
        for name, override in (
            ("no double support (gait.double_support_s = 0)", no_double_support),
            (
                f"stiff servo gains (sim.position_gain = {STIFF_POSITION_GAIN}, "
                f"velocity_gain = {STIFF_VELOCITY_GAIN})",
                stiff_gains,
            ),
        )
    )
    return ScenarioResult("walk", metrics, criteria, controls)


def _turn_run(config: RobotConfig, seed: int) -> tuple[dict[str, Any], tuple[Criterion, ...]]:
    rate = config.gait.max_yaw_rate_rad_s
    rec = Recorder()
    with simulated_robot("empty", seed, config) as core:
        rec.add(core.state)
        driver = Driver(core, rec)
        # Turn at full rate until odometry says 90°, easing off over the last few degrees.
        ticks = driver.turn_by(
            TURN_ANGLE_RAD, rate, config.gait.max_yaw_accel_rad_s2, 0.002, TURN_TIMEOUT_S
        )
        driver.for_seconds(1.0)  # stop and stand
    truth = np.array(rec.truth_xyz)
    yaw = np.unwrap(np.array(rec.truth_rpy)[:, 2])
    turned = float(yaw[-1] - yaw[0])
    drift = float(np.linalg.norm(truth[-1, :2] - truth[0, :2]))
    error_deg = math.degrees(turned - TURN_ANGLE_RAD)
    metrics = {
        "commanded_deg": 90.0,
        "turned_deg": round(math.degrees(turned), 3),
        "odometry_deg": round(math.degrees(rec.odom_xy_yaw[-1][2]), 3),
        "heading_error_deg": round(error_deg, 3),
        "position_drift_m": round(drift, 4),
        "max_tilt_deg": round(rec.max_tilt_deg(), 3),
        "turn_seconds": round(ticks * config.gait.period_s, 3),
        "fallen": rec.fallen,
    }
    criteria = (
        at_most(
            f"true heading within ±{TURN_TOLERANCE_DEG:g}° of 90°",
            abs(error_deg),
            TURN_TOLERANCE_DEG,
            "°",
        ),
        at_most(f"position drift ≤ {100 * TURN_DRIFT_M:g} cm", drift, TURN_DRIFT_M, "m"),
        at_most(f"max body tilt ≤ {LEVEL_TILT_DEG:g}°", rec.max_tilt_deg(), LEVEL_TILT_DEG, "°"),
        _no_fall(rec),
    )
    return metrics, criteria


@scenario("turn", "turn 90° in place on odometry: final heading and position drift")
def turn(options: ScenarioOptions) -> ScenarioResult:
    config = base_config(options)
    metrics, criteria = _turn_run(config, options.seed)
    control = ControlRun(
        "heading from the feet on stiff servos (odometry.heading_source = feet, stiff gains)",
        *_turn_run(feet_heading(stiff_gains(config)), options.seed),
    )
    return ScenarioResult("turn", metrics, criteria, (control,))
