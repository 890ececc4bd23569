"""The thesis's floor-fit experiment (4.1): RANSAC and RANSOP on three scenes, 100 runs each.

Scenes (thesis 4.1): 1 a wall and the floor; 2 a few objects, a fair amount of floor visible;
3 cluttered, little floor, obstacles close to the robot. Each is built in its own PyBullet
DIRECT client (:class:`sim.world.SimWorld`: the floor plane and static boxes) and rendered
once by :class:`sim.camera.DepthCamera` on an invisible fixed body standing level at the
stance height (camera at ``CameraConfig``'s mount). The depth image (320×240, decimated 5× to
64×48; the thesis had 240×240 → 48×48) becomes a cloud in the level frame, where the true
floor is ``z = 0``. Each algorithm then runs ``runs`` times with its own RNG seed on that cloud:
RANSAC (Table 4.2, four planes), RANSOP with 45 (Table 4.1) and 1000 sample sets.

A run succeeds when its plane's normal is within 2° of the true floor's and its offset within
2 cm (the thesis does not state its criterion). Each scene is run twice: with the thesis's
conditions (V-REP's perfect cloud: exact depth, returns from 0.05 m) and with our robot's
camera (ASUS Xtion range 0.8–3.5 m, the blind near field of thesis 2.3/5.1). Pass criteria
apply to the first; the second is reported beside it.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pybullet as p

from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioOptions,
    ScenarioResult,
    at_least,
    scenario,
)
from hexapod.sim.camera import DepthCamera
from hexapod.sim.scenes import WALL, Box, Scene, block
from hexapod.sim.world import SimWorld
from robot_core.config import RobotConfig
from robot_core.perception import (
    BodyPose,
    CameraConfig,
    NoFloor,
    Plane,
    PlaneFit,
    RansacConfig,
    RansopConfig,
    depth_to_points,
    fit_floor_ransac,
    fit_floor_ransop,
    fit_plane_lsq,
    sample_success_probability,
)

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

RUNS = 100
DECIMATION = 5
MAX_ANGLE_DEG = 2.0
MAX_OFFSET_M = 0.02
NEAR_ANGLE_DEG = 10.0
NEAR_OFFSET_M = 0.10
"""A failed run within these of the floor is a *near miss* (the mapping gate's limits)."""
THESIS_MIN_RANGE_M = 0.05
"""V-REP's perfect cloud (thesis 4.1): returns from the near clipping plane on."""
FLOOR_BAND_M = 0.005
"""A point this close to ``z = 0`` counts as a floor point for the floor share."""

TRUE_FLOOR = Plane.horizontal(0.0)


def _wall(name: str, x_m: float, width_m: float = 6.0, height_m: float = 1.0) -> Box:
    return Box(name, (x_m + 0.05, 0.0, height_m / 2.0), (0.1, width_m, height_m), color=WALL)


SCENES: dict[int, Scene] = {
    1: Scene(
        "ransac_test1",
        boxes=(_wall("wall", 2.5),),
        description="a wall 2.5 m ahead and the floor",
    ),
    2: Scene(
        "ransac_test2",
        boxes=(
            _wall("wall", 3.0),
            block("box_a", 1.3, 0.35, (0.3, 0.3, 0.3)),
            block("box_b", 1.8, -0.55, (0.4, 0.3, 0.4), math.radians(20.0)),
            block("box_c", 2.4, 0.8, (0.3, 0.5, 0.25)),
        ),
        description="three boxes 1.3-2.4 m ahead, a wall at 3 m; a fair share of floor",
    ),
    3: Scene(
        "ransac_test3",
        boxes=(
            _wall("wall", 2.0),
            block("near_left", 0.5, 0.3, (0.2, 0.3, 0.35)),
            block("near_right", 0.55, -0.3, (0.25, 0.3, 0.3), math.radians(-15.0)),
            block("box_a", 0.9, 0.0, (0.25, 0.3, 0.3)),
            block("box_b", 1.1, -0.55, (0.35, 0.3, 0.5)),
            block("box_c", 1.3, 0.7, (0.4, 0.4, 0.6), math.radians(30.0)),
            block("box_d", 1.6, -0.1, (0.3, 0.5, 0.4)),
        ),
        description="six boxes from 0.5 m on and a wall at 2 m; little floor, obstacles close",
    ),
}

#: The table's columns: key, label.
ALGORITHMS: tuple[tuple[str, str], ...] = (
    ("ransac", "RANSAC"),
    ("ransop45", "RANSOP-45"),
    ("ransop1000", "RANSOP-1000"),
)

RANSOP_SETS = {"ransop45": 45, "ransop1000": 1000}


@dataclass(frozen=True)
class ThesisCell:
    """What thesis 4.1 says about one cell: a success rate (%) if it gives one, and words."""

    success_pct: float | None
    says: str


#: Transcribed from thesis 4.1 ("Algorithm Performance"). Execution times are only in
#: Figure 4.5, a plot whose values the text does not give.
THESIS: dict[tuple[int, str], ThesisCell] = {
    (1, "ransac"): ThesisCell(100.0, "100 %"),
    (1, "ransop45"): ThesisCell(100.0, "100 % (98 % with 30 sample sets)"),
    (1, "ransop1000"): ThesisCell(None, "not run"),
    (2, "ransac"): ThesisCell(100.0, "100 %"),
    (2, "ransop45"): ThesisCell(96.0, "96 %, failures 'really close' to the floor"),
    (2, "ransop1000"): ThesisCell(None, "not run"),
    (3, "ransac"): ThesisCell(None, "no rate; 2 planes often missed the floor, 4 fixed it"),
    (3, "ransop45"): ThesisCell(72.0, "72 %"),
    (3, "ransop1000"): ThesisCell(99.0, "99 %"),
}
THESIS_TIMES = (
    "Figure 4.5 (a plot; the text gives no values; not on the target hardware); "
    "5.1: RANSOP's execution time is lower than RANSAC's"
)

CONDITIONS: dict[str, str] = {
    "thesis_conditions": "exact depth, returns 0.05-3.5 m (V-REP's perfect cloud)",
    "robot_camera": "exact depth, Xtion range 0.8-3.5 m (blind near field)",
}


# -- scenes and clouds --------------------------------------------------------------------------


def render_scene(scene: Scene, camera: CameraConfig, body_height_m: float) -> FloatArray:
    """One depth frame (H, W) of ``scene`` from a level body at the origin, ``body_height_m`` up."""
    cid = p.connect(p.DIRECT)
    try:
        SimWorld(cid, scene, floor_friction=1.0).build()
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=-1,
            basePosition=(0.0, 0.0, body_height_m),
            physicsClientId=cid,
        )
        depth = DepthCamera(cid, body, camera).render()
    finally:
        p.disconnect(cid)
    return np.asarray(depth, dtype=np.float64)


def level_cloud(
    depth_m: FloatArray,
    camera: CameraConfig,
    body_height_m: float,
    decimation: int,
    attitude_rp_rad: tuple[float, float] = (0.0, 0.0),
) -> FloatArray:
    """The decimated cloud (N, 3) in the level frame robot-core believes in, as the mapping
    pipeline builds it: through the configured mount, the configured stance height and the
    estimated attitude (roll, pitch) ``attitude_rp_rad``."""
    pts = depth_to_points(depth_m, camera.intrinsics, decimation, camera.max_range_m)
    pose = BodyPose(z_m=body_height_m, roll_rad=attitude_rp_rad[0], pitch_rad=attitude_rp_rad[1])
    T_level_camera = pose.T_level_body() @ camera.T_body_camera()
    return T_level_camera.apply(pts)


def true_floor_in_estimated_level(
    body_height_m: float, attitude_rp_rad: tuple[float, float]
) -> Plane:
    """The true floor (the body stands level at ``body_height_m``) seen in the level frame of
    an attitude estimate (roll, pitch): tilted by the estimate's error."""
    T = BodyPose(
        z_m=body_height_m, roll_rad=attitude_rp_rad[0], pitch_rad=attitude_rp_rad[1]
    ).T_level_body()
    # true level → body (level, height h): p_body = p − h·z; body → estimated level: T.
    t = T.t - T.R @ np.array([0.0, 0.0, body_height_m])
    return TRUE_FLOOR.transformed(T.R, t)


ATTITUDE_SETTLE_S = 2.0
"""How long the robot stands before its attitude estimate is read for the RANSOP prior."""


def estimated_attitude_error(seed: int, ideal_sensors: bool = False) -> tuple[float, float]:
    """(roll, pitch) error (rad) of robot-core's own attitude estimate, on the simulated robot
    standing on the flat floor for ``ATTITUDE_SETTLE_S``: estimate minus truth."""
    from hexapod.scenarios.harness import simulated_robot

    config = RobotConfig()
    with simulated_robot("empty", seed, config, ideal_sensors=ideal_sensors) as core:
        for _ in range(round(ATTITUDE_SETTLE_S / config.gait.period_s)):
            core.tick()
        roll, pitch, _ = core.attitude.rpy_rad
        truth = core.state.pose_truth
    assert truth is not None
    return roll - truth.roll_rad, pitch - truth.pitch_rad


# -- one cell -----------------------------------------------------------------------------------

FitFn = Callable[[FloatArray, np.random.Generator], PlaneFit | NoFloor]


ROBOT_PRIOR = Plane.horizontal(0.0)
"""RANSOP's prior as robot-core's mapping pipeline gives it: the floor z = 0 of the level frame
it believes in (configured mount and stance height, estimated attitude) — not the true plane."""


def fit_function(key: str) -> FitFn:
    """The floor fit of one table column, with the project's default parameters."""
    if key == "ransac":
        ransac_cfg = RansacConfig()
        return lambda pts, rng: fit_floor_ransac(pts, ransac_cfg, rng)
    ransop_cfg = RansopConfig(sample_sets=RANSOP_SETS[key])
    return lambda pts, rng: fit_floor_ransop(pts, ROBOT_PRIOR, ransop_cfg, rng)


def least_squares_fit(points: FloatArray, rng: np.random.Generator) -> PlaneFit | NoFloor:
    """The control's fit: one least-squares plane through every point (no robust estimation)."""
    del rng
    if points.shape[0] < 3:
        return NoFloor("fewer than 3 points")
    plane = fit_plane_lsq(points, np.array([0.0, 0.0, 1.0]))
    return PlaneFit(plane, points.shape[0], points.shape[0], "ransac")


def plane_error(plane: Plane, truth: Plane = TRUE_FLOOR) -> tuple[float, float]:
    """(angle between the normals in degrees, |offset difference| in metres)."""
    sign = 1.0 if float(plane.normal @ truth.normal) >= 0.0 else -1.0
    return math.degrees(plane.angle_to(truth)), abs(sign * plane.offset_m - truth.offset_m)


def is_success(angle_deg: float, offset_m: float) -> bool:
    """The success definition: normal within 2° and offset within 2 cm of the true floor."""
    return angle_deg <= MAX_ANGLE_DEG and offset_m <= MAX_OFFSET_M


@dataclass(frozen=True)
class CellResult:
    """``runs`` fits of one algorithm on one cloud."""

    successes: int
    near_misses: int
    wrong_planes: int
    no_floor: int
    times_ms: tuple[float, ...]
    angles_deg: tuple[float, ...]
    first_plane: Plane | None

    @property
    def runs(self) -> int:
        return len(self.times_ms)

    def to_json(self) -> dict[str, Any]:
        t = np.asarray(self.times_ms)
        return {
            "success_pct": round(100.0 * self.successes / self.runs, 1),
            "median_ms": round(float(np.median(t)), 3),
            "p95_ms": round(float(np.percentile(t, 95)), 3),
            "near_misses": self.near_misses,
            "wrong_planes": self.wrong_planes,
            "no_floor": self.no_floor,
            "median_angle_deg": (
                round(float(np.median(self.angles_deg)), 3) if self.angles_deg else None
            ),
        }


def run_cell(
    points: FloatArray,
    fit: FitFn,
    runs: int,
    seed: tuple[int, ...],
    truth: Plane = TRUE_FLOOR,
) -> CellResult:
    """``runs`` timed fits, run ``k`` with ``np.random.default_rng((*seed, k))``."""
    fit(points, np.random.default_rng((*seed, runs)))  # warm-up, untimed
    ok = near = wrong = none = 0
    times: list[float] = []
    angles: list[float] = []
    first: Plane | None = None
    for k in range(runs):
        rng = np.random.default_rng((*seed, k))
        t0 = time.perf_counter()
        result = fit(points, rng)
        times.append((time.perf_counter() - t0) * 1e3)
        if isinstance(result, NoFloor):
            none += 1
            continue
        if first is None:
            first = result.plane
        angle, offset = plane_error(result.plane, truth)
        angles.append(angle)
        if is_success(angle, offset):
            ok += 1
        elif angle <= NEAR_ANGLE_DEG and offset <= NEAR_OFFSET_M:
            near += 1
        else:
            wrong += 1
    return CellResult(ok, near, wrong, none, tuple(times), tuple(angles), first)


# -- the table ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class SceneCloud:
    """One scene's cloud under one camera condition."""

    scene_id: int
    points: FloatArray
    truth: Plane = TRUE_FLOOR
    """The true floor in the cloud's frame."""

    @property
    def floor_share(self) -> float:
        """Fraction of the cloud on the true floor: Eq. 2.4's ``p``."""
        if self.points.shape[0] == 0:
            return 0.0
        return float(np.mean(np.abs(self.truth.signed_distance(self.points)) < FLOOR_BAND_M))


def table_rows(
    clouds: list[SceneCloud],
    runs: int,
    seed: int,
    condition_index: int,
    fit_for: Callable[[str], FitFn] = fit_function,
) -> tuple[list[dict[str, Any]], dict[tuple[int, str], CellResult]]:
    """JSON rows (one per scene) of the table, and the raw cells."""
    rows: list[dict[str, Any]] = []
    raw: dict[tuple[int, str], CellResult] = {}
    for cloud in clouds:
        cells: dict[str, Any] = {}
        for a_index, (key, _) in enumerate(ALGORITHMS):
            cell = run_cell(
                cloud.points,
                fit_for(key),
                runs,
                (seed, condition_index, cloud.scene_id, a_index),
                cloud.truth,
            )
            raw[(cloud.scene_id, key)] = cell
            out = cell.to_json()
            if key in RANSOP_SETS and cloud.points.shape[0] >= 3:
                # Eq. 2.5 on the fit sample: at least one all-floor triple among the sample sets.
                eq25 = sample_success_probability(cloud.floor_share, RANSOP_SETS[key])
                out["eq_2_5_pct"] = round(100.0 * eq25, 1)
            thesis = THESIS[(cloud.scene_id, key)]
            out["thesis_success_pct"] = thesis.success_pct
            out["thesis_says"] = thesis.says
            cells[key] = out
        rows.append(
            {
                "scene": cloud.scene_id,
                "description": SCENES[cloud.scene_id].description,
                "points": int(cloud.points.shape[0]),
                "floor_share": round(cloud.floor_share, 3),
                "cells": cells,
            }
        )
    return rows, raw


def format_table(tables: dict[str, list[dict[str, Any]]], runs: int) -> str:
    """The plain-text table: scenes down, algorithms across, ours beside the thesis's."""
    width = 28
    lines = [
        f"success = normal within {MAX_ANGLE_DEG:g}° and offset within {100 * MAX_OFFSET_M:g} cm "
        f"of the true floor; {runs} runs a cell; cell = our success, our median time "
        "[the thesis's success]",
    ]
    for name, rows in tables.items():
        lines.append("")
        lines.append(f"{name}: {CONDITIONS[name]}")
        lines.append("scene  floor  " + "".join(f"{label:<{width}s}" for _, label in ALGORITHMS))
        for row in rows:
            cells = []
            for key, _ in ALGORITHMS:
                c = row["cells"][key]
                thesis = c["thesis_success_pct"]
                t = f"{thesis:.0f} %" if thesis is not None else "-"
                cells.append(
                    f"{c['success_pct']:5.1f} % {c['median_ms']:6.2f} ms [{t}]".ljust(width)
                )
            lines.append(f"{row['scene']:<5d}  {row['floor_share']:.2f}   " + "".join(cells))
    lines.append("")
    lines.append(f"thesis times: {THESIS_TIMES}")
    return "\n".join("    " + line if line else "" for line in ["", *lines])


# -- the figure ---------------------------------------------------------------------------------


def plot_clouds(
    path: Path,
    clouds: dict[str, list[SceneCloud]],
    planes: dict[tuple[str, int, str], Plane | None],
) -> None:
    """Side views (x forward, z up) of every cloud with the first fitted floor of each algorithm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(clouds)
    n_scenes = len(SCENES)
    fig, axes = plt.subplots(
        len(names), n_scenes, figsize=(5 * n_scenes, 3.6 * len(names)), squeeze=False
    )
    colors = {"ransac": "tab:red", "ransop45": "tab:orange", "ransop1000": "tab:green"}
    for r, name in enumerate(names):
        for c, cloud in enumerate(clouds[name]):
            ax = axes[r][c]
            pts = cloud.points
            floor = np.abs(cloud.truth.signed_distance(pts)) < FLOOR_BAND_M
            ax.scatter(pts[~floor, 0], pts[~floor, 2], s=2, c="0.45", label="obstacles")
            ax.scatter(pts[floor, 0], pts[floor, 2], s=2, c="tab:blue", label="true floor")
            xs = np.array([0.0, 3.6])
            for key, label in ALGORITHMS:
                plane = planes.get((name, cloud.scene_id, key))
                if plane is None or abs(plane.normal[2]) < 1e-3:
                    continue
                # The fitted plane's height along y = 0.
                zs = -(plane.normal[0] * xs + plane.offset_m) / plane.normal[2]
                ax.plot(xs, zs, color=colors[key], lw=1.2, label=f"{label} (run 0)")
            ax.set_xlim(0.0, 3.6)
            ax.set_ylim(-0.2, 1.1)
            ax.set_title(f"scene {cloud.scene_id}, {name}: floor share {cloud.floor_share:.2f}")
            ax.set_xlabel("x (m, level frame)")
            ax.set_ylabel("z (m)")
    axes[0][0].legend(loc="upper left", fontsize=7, markerscale=4)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- the scenario -------------------------------------------------------------------------------

NOTE = (
    "Success: the fitted normal within 2° of the true floor's and the offset within 2 cm "
    "(the thesis does not state its criterion). Cloud: our 320×240 depth decimated 5× to 64×48 "
    "(the thesis: 240×240 → 48×48), each fit on at most 2304 random points (48×48). Each scene "
    "is rendered once (PyBullet TinyRenderer, exact depth, body level at stance height); each "
    "cell is `runs` fits with different RNG seeds; times are wall-clock per fit on this machine "
    "(median). Fits run raw (no plausibility gate). The cloud goes into the level frame "
    "robot-core believes in: the configured camera mount and stance height and robot-core's "
    "own attitude estimate (read off the simulated robot standing on the flat floor for 2 s), "
    "so RANSOP's prior (z = 0 of that frame, as the mapping pipeline gives it) is tilted by "
    "the estimate's error; success is judged against the true floor in that frame. "
    "'thesis_conditions' is V-REP's perfect cloud (returns from 0.05 m); 'robot_camera' is our "
    "Xtion's 0.8-3.5 m range, which hides the near floor."
)

THESIS_CONDITIONS = (
    "Assumed thesis conditions (4.1): V-REP's perfect cloud, i.e. exact depth with returns "
    "from 0.05 m to 3.5 m; 240×240 decimated 5× (ours: 320×240 → 64×48, fits on ≤ 2304 "
    "points); the robot standing level at stance height; Table 4.1's RANSOP (45 sample sets "
    "of 3 points, 50 validation points) and Table 4.2's RANSAC (40 points, 10 iterations, "
    "0.05 m threshold, 20 nearby; four planes as 4.1 Test 3 settled on); 100 runs a cell. The "
    "thesis does not say how it judged success, how it built its three scenes (we built ours "
    "from its words: a wall; a few objects with a fair amount of floor; clutter close to the "
    "robot with little floor), nor what prior RANSOP used."
)


def wilson_lower_pct(successes: float, runs: int, z: float = 1.96) -> float:
    """The lower end (%) of the 95 % Wilson interval of a success rate measured in ``runs``
    trials: the lowest true rate the thesis's ``successes``/``runs`` is compatible with."""
    p_hat = successes / runs
    denom = 1 + z * z / runs
    centre = p_hat + z * z / (2 * runs)
    spread = z * math.sqrt(p_hat * (1 - p_hat) / runs + z * z / (4 * runs * runs))
    return 100.0 * (centre - spread) / denom


THESIS_RUNS = 100
RANSAC_SCENE_3_PCT = 90.0
"""The thesis gives no rate for RANSAC on scene 3, only that four planes 'corrected' it."""


def cell_limit(scene_id: int, key: str) -> tuple[float, str]:
    """The success rate (%) a cell must reach, and where the figure comes from."""
    thesis = THESIS[(scene_id, key)].success_pct
    if thesis is not None:
        bound = wilson_lower_pct(thesis * THESIS_RUNS / 100.0, THESIS_RUNS)
        return bound, f"thesis {thesis:g} % of 100 runs (95 % lower bound {bound:.1f} %)"
    if key == "ransop1000":
        base = THESIS[(scene_id, "ransop45")].success_pct
        assert base is not None
        bound = wilson_lower_pct(base * THESIS_RUNS / 100.0, THESIS_RUNS)
        return bound, (
            f"not run by the thesis; at least RANSOP-45's {base:g} % (lower bound {bound:.1f} %): "
            "more sample sets cannot do worse"
        )
    return RANSAC_SCENE_3_PCT, "thesis: no rate, four planes 'corrected' it (read as ≥ 90 %)"


def cell_criteria(raw: dict[tuple[int, str], CellResult]) -> tuple[Criterion, ...]:
    """One criterion per (scene, algorithm) cell under the thesis conditions."""
    out = []
    for sid in SCENES:
        for key, label in ALGORITHMS:
            cell = raw[(sid, key)]
            limit, source = cell_limit(sid, key)
            out.append(
                at_least(
                    f"{label} on scene {sid}: success ≥ {limit:.1f} % ({source})",
                    100.0 * cell.successes / cell.runs,
                    limit,
                    "%",
                )
            )
    return tuple(out)


@scenario("ransac", "thesis 4.1: RANSAC vs RANSOP-45/-1000 on three scenes, success % and ms")
def ransac(options: ScenarioOptions) -> ScenarioResult:
    """The table of thesis 4.1, ours beside the thesis's; options.extra["runs"] (default 100)."""
    runs = int(options.extra.get("runs", RUNS))
    if runs < 1:
        raise ValueError("runs must be >= 1")
    t_start = time.perf_counter()
    body_height_m = RobotConfig().stance.body_height_m
    attitude = estimated_attitude_error(options.seed, options.ideal_sensors)
    truth = true_floor_in_estimated_level(body_height_m, attitude)
    robot_camera = CameraConfig()
    cameras = {
        "thesis_conditions": dataclasses.replace(robot_camera, min_range_m=THESIS_MIN_RANGE_M),
        "robot_camera": robot_camera,
    }
    clouds: dict[str, list[SceneCloud]] = {}
    for name, camera in cameras.items():
        clouds[name] = [
            SceneCloud(
                sid,
                level_cloud(
                    render_scene(scene, camera, body_height_m),
                    camera,
                    body_height_m,
                    DECIMATION,
                    attitude,
                ),
                truth,
            )
            for sid, scene in SCENES.items()
        ]
    tables: dict[str, list[dict[str, Any]]] = {}
    raw: dict[str, dict[tuple[int, str], CellResult]] = {}
    for index, name in enumerate(cameras):
        tables[name], raw[name] = table_rows(clouds[name], runs, options.seed, index)
    elapsed = time.perf_counter() - t_start

    if options.plot_path is not None:
        planes = {
            (name, sid, key): cell.first_plane
            for name, cells in raw.items()
            for (sid, key), cell in cells.items()
        }
        plot_clouds(options.plot_path, clouds, planes)

    metrics: dict[str, Any] = {
        "note": NOTE,
        "thesis_conditions_assumed": THESIS_CONDITIONS,
        "runs_per_cell": runs,
        "success_definition": {"max_angle_deg": MAX_ANGLE_DEG, "max_offset_m": MAX_OFFSET_M},
        "attitude_estimate_error_deg": [round(math.degrees(a), 4) for a in attitude],
        "failure_kinds": (
            f"near_misses: within {NEAR_ANGLE_DEG:.0f}° and {NEAR_OFFSET_M:.2f} m (the mapping "
            "gate would keep them); wrong_planes: beyond that (a wall, a box top, a tilted mix); "
            "no_floor: the fit returned none"
        ),
        "cloud": {
            "image_px": [robot_camera.width_px, robot_camera.height_px],
            "decimation": DECIMATION,
            "max_fit_points": RansopConfig().max_fit_points,
            "body_height_m": body_height_m,
        },
        "conditions": CONDITIONS,
        "thesis_times": THESIS_TIMES,
        "tables": tables,
        "table_text": format_table(tables, runs),
        "elapsed_s": round(elapsed, 2),
    }
    criteria = cell_criteria(raw["thesis_conditions"])
    # Control: no robust estimation, one least-squares plane through the whole cloud.
    _, lsq_raw = table_rows(
        clouds["thesis_conditions"], 1, options.seed, 0, lambda key: least_squares_fit
    )
    control = ControlRun(
        "least-squares plane through every point (no robust fit) in every cell",
        {
            "success_pct": {
                f"scene {sid}": 100.0 * lsq_raw[(sid, "ransac")].successes for sid in SCENES
            }
        },
        cell_criteria(lsq_raw),
    )
    log.info("ransac scenario: %d runs a cell in %.1f s", runs, elapsed)
    return ScenarioResult("ransac", metrics, criteria, (control,))
