"""Locomotion scenarios: walk straight at full speed, turn 90° in place."""

from __future__ import annotations

import math

import numpy as np

from robot_core.config import RobotConfig
from scenarios.harness import Driver, Recorder, simulated_robot
from scenarios.registry import (
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    at_most,
    scenario,
)

WALK_SECONDS = 20.0
TURN_ANGLE_RAD = math.pi / 2
TURN_TIMEOUT_S = 15.0


def _no_fall(rec: Recorder) -> Criterion:
    ok = not rec.fallen and not rec.collisions
    return Criterion(
        "no fall", ok, f"fallen={rec.fallen}, non-foot contacts={sorted(rec.collisions)}"
    )


@scenario("walk", "full forward speed for 20 s on flat floor: distance, tilt, drift, odometry")
def walk(options: ScenarioOptions) -> ScenarioResult:
    config = RobotConfig()
    speed = config.gait.max_forward_m_s
    rec = Recorder()
    with simulated_robot(
        "empty", options.seed, config, ideal_sensors=options.ideal_sensors
    ) as core:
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
    metrics = {
        "commanded_distance_m": commanded,
        "distance_m": round(distance, 4),
        "distance_ratio": round(distance / commanded, 4),
        "lateral_drift_m": round(lateral, 4),
        "odometry_error_m": round(odom_error, 4),
        "max_tilt_deg": round(tilt, 3),
        "non_foot_contacts": sorted(rec.collisions),
        "fallen": rec.fallen,
        "sim_seconds": round(rec.t_s[-1] - rec.t_s[0], 3),
    }
    criteria = (
        at_least("distance ≥ 0.8 × commanded", distance, 0.8 * commanded, "m"),
        at_most("max body tilt ≤ 5°", tilt, 5.0, "°"),
        at_most("lateral drift ≤ 10 % of distance", lateral, 0.1 * max(distance, 1e-9), "m"),
        at_most("odometry error ≤ 10 % of distance", odom_error, 0.1 * max(distance, 1e-9), "m"),
        _no_fall(rec),
    )
    return ScenarioResult("walk", metrics, criteria)


@scenario("turn", "turn 90° in place on odometry: final heading and position drift")
def turn(options: ScenarioOptions) -> ScenarioResult:
    config = RobotConfig()
    rate = config.gait.max_yaw_rate_rad_s
    rec = Recorder()
    with simulated_robot(
        "empty", options.seed, config, ideal_sensors=options.ideal_sensors
    ) as core:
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
        at_most("heading within ±10° of 90°", abs(error_deg), 10.0, "°"),
        at_most("position drift ≤ 5 cm", drift, 0.05, "m"),
        _no_fall(rec),
    )
    return ScenarioResult("turn", metrics, criteria)
