"""The ransac scenario (thesis 4.1): table shape, success definition, scenes, and its verdict."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hexapod.scenarios import ransac as rs
from hexapod.scenarios.registry import ScenarioOptions, ScenarioResult, run_scenario, scenario_names
from robot_core.perception import Plane


@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[ScenarioResult, Path]:
    plot = tmp_path_factory.mktemp("ransac") / "clouds.png"
    result = run_scenario("ransac", ScenarioOptions(seed=0, plot_path=plot, extra={"runs": 10}))
    return result, plot


def _cell(result: ScenarioResult, condition: str, scene: int, key: str) -> dict[str, Any]:
    row = next(r for r in result.metrics["tables"][condition] if r["scene"] == scene)
    cell: dict[str, Any] = row["cells"][key]
    return cell


def test_registered() -> None:
    assert "ransac" in scenario_names()


def test_table_has_every_cell_with_ours_and_the_thesis(
    short_run: tuple[ScenarioResult, Path],
) -> None:
    result, _ = short_run
    m = result.metrics
    assert m["runs_per_cell"] == 10
    assert set(m["tables"]) == {"thesis_conditions", "robot_camera"}
    for rows in m["tables"].values():
        assert [r["scene"] for r in rows] == [1, 2, 3]
        for row in rows:
            assert set(row["cells"]) == {"ransac", "ransop45", "ransop1000"}
            assert row["points"] > 0
            for key, cell in row["cells"].items():
                assert 0.0 <= cell["success_pct"] <= 100.0
                assert cell["median_ms"] > 0.0
                failures = cell["near_misses"] + cell["wrong_planes"] + cell["no_floor"]
                assert round(cell["success_pct"] / 10) + failures == 10
                assert cell["thesis_says"]
                assert cell["thesis_success_pct"] == rs.THESIS[(row["scene"], key)].success_pct
    # The thesis's figures, transcribed from 4.1.
    assert _cell(result, "thesis_conditions", 3, "ransop45")["thesis_success_pct"] == 72.0
    assert _cell(result, "thesis_conditions", 3, "ransop1000")["thesis_success_pct"] == 99.0
    assert _cell(result, "robot_camera", 2, "ransop45")["thesis_success_pct"] == 96.0
    assert _cell(result, "robot_camera", 1, "ransac")["thesis_success_pct"] == 100.0


def test_output_states_the_success_definition_and_decimation(
    short_run: tuple[ScenarioResult, Path],
) -> None:
    m = short_run[0].metrics
    assert m["success_definition"] == {"max_angle_deg": 2.0, "max_offset_m": 0.02}
    assert "2°" in m["note"] and "2 cm" in m["note"] and "decimated 5×" in m["note"]
    assert m["cloud"]["decimation"] == 5
    text = m["table_text"]
    assert "within 2° and offset within 2 cm" in text
    for label in ("RANSAC", "RANSOP-45", "RANSOP-1000", "thesis_conditions", "robot_camera"):
        assert label in text
    assert "Figure 4.5" in text


def test_ransop_1000_finds_the_floor_of_scene_1(short_run: tuple[ScenarioResult, Path]) -> None:
    assert _cell(short_run[0], "thesis_conditions", 1, "ransop1000")["success_pct"] >= 90.0


def test_plot_is_written(short_run: tuple[ScenarioResult, Path]) -> None:
    plot = short_run[1]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scenes_show_less_floor_from_1_to_3(short_run: tuple[ScenarioResult, Path]) -> None:
    for rows in short_run[0].metrics["tables"].values():
        shares = [r["floor_share"] for r in rows]
        assert 0.0 < shares[2] < shares[0]
        assert shares[1] < shares[0]
    ideal = [r["floor_share"] for r in short_run[0].metrics["tables"]["thesis_conditions"]]
    assert ideal[2] < ideal[1]


def test_blind_near_field_hides_floor() -> None:
    """The Xtion's 0.8 m minimum range removes the near floor: fewer points, less floor."""
    cam = rs.CameraConfig()
    ideal = rs.dataclasses.replace(cam, min_range_m=rs.THESIS_MIN_RANGE_M)
    h = 0.09
    near = rs.level_cloud(rs.render_scene(rs.SCENES[1], ideal, h), ideal, h, rs.DECIMATION)
    far = rs.level_cloud(rs.render_scene(rs.SCENES[1], cam, h), cam, h, rs.DECIMATION)
    assert far.shape[0] < near.shape[0] <= 64 * 48
    floor = np.abs(near[:, 2]) < rs.FLOOR_BAND_M
    assert np.abs(near[floor, 2]).max() < 1e-3  # rendered depth is exact on the floor
    assert rs.SceneCloud(1, far).floor_share < rs.SceneCloud(1, near).floor_share


@pytest.mark.parametrize(
    ("tilt_deg", "offset_m", "ok"),
    [(0.0, 0.0, True), (1.9, 0.019, True), (2.1, 0.0, False), (0.0, 0.021, False)],
)
def test_success_definition(tilt_deg: float, offset_m: float, ok: bool) -> None:
    a = math.radians(tilt_deg)
    for sign in (1.0, -1.0):  # a normal pointing down describes the same plane
        plane = Plane(sign * np.array([math.sin(a), 0.0, math.cos(a)]), sign * -offset_m)
        angle, offset = rs.plane_error(plane)
        assert angle == pytest.approx(tilt_deg, abs=1e-9)
        assert offset == pytest.approx(offset_m, abs=1e-12)
        assert rs.is_success(angle, offset) is ok


def test_every_cell_is_judged_and_the_control_fails_them(
    short_run: tuple[ScenarioResult, Path],
) -> None:
    result = short_run[0]
    assert len(result.criteria) == len(rs.SCENES) * len(rs.ALGORITHMS)
    assert all(c.sense is not None and c.limit is not None for c in result.criteria)
    (control,) = result.controls
    assert not control.passed and len(control.criteria) == len(result.criteria)


@pytest.mark.parametrize(
    ("scene", "key", "limit"),
    [(1, "ransac", 96.3), (2, "ransop45", 90.2), (3, "ransop45", 62.5), (3, "ransop1000", 94.6)],
)
def test_cell_limits_are_the_thesis_rates_lower_bounds(scene: int, key: str, limit: float) -> None:
    assert rs.cell_limit(scene, key)[0] == pytest.approx(limit, abs=0.05)


def test_ransop_prior_is_not_the_true_plane_under_an_attitude_error() -> None:
    """The cloud goes through the estimated attitude: with a 1° pitch error the true floor, in
    the frame the fit works in, is 1° off the prior (the control: no error, no offset)."""
    tilted = rs.true_floor_in_estimated_level(0.09, (0.0, math.radians(1.0)))
    assert math.degrees(tilted.angle_to(rs.ROBOT_PRIOR)) == pytest.approx(1.0, abs=1e-6)
    level = rs.true_floor_in_estimated_level(0.09, (0.0, 0.0))
    assert level.angle_to(rs.ROBOT_PRIOR) == pytest.approx(0.0, abs=1e-9)
    assert level.offset_m == pytest.approx(0.0, abs=1e-12)
