"""A scenario's recording gives back the metrics of its JSON (issue 16, item 4)."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from hexapod.recording.readback import stored_scenario_result, trail_metrics, truth_trail
from hexapod.recording.scenario import run_recorded
from hexapod.scenarios import harness
from hexapod.scenarios.registry import ScenarioOptions


def _args(path: Path) -> argparse.Namespace:
    return argparse.Namespace(
        record=str(path), foxglove=None, foxglove_host="127.0.0.1", split_mb=None,
        split_minutes=None,
    )  # fmt: skip


def test_turn_scenario_recording_gives_back_its_metrics(tmp_path: Path) -> None:
    path = tmp_path / "turn.mcap"
    result = run_recorded("turn", ScenarioOptions(seed=0), _args(path))
    assert harness.CORE_OBSERVERS == [], "the recorder stays attached after the run"
    stored = stored_scenario_result(path)
    assert stored == result.to_json()
    recomputed = trail_metrics(truth_trail(path, run=0))  # its own run; the control follows
    metrics = result.metrics
    assert round(recomputed["turned_deg"], 3) == metrics["turned_deg"]
    assert round(recomputed["position_drift_m"], 4) == metrics["position_drift_m"]
    assert round(recomputed["max_tilt_deg"], 3) == metrics["max_tilt_deg"]
    assert bool(recomputed["fallen"]) == metrics["fallen"]
    # The control run is in the file too, after the gap, with its own (failing) metrics.
    control = result.controls[0].metrics
    assert round(trail_metrics(truth_trail(path, run=1))["turned_deg"], 3) == control["turned_deg"]
    # Control: a different run's recording does not give these metrics.
    other = tmp_path / "walk.mcap"
    run_recorded("walk", ScenarioOptions(seed=0), _args(other))
    assert round(trail_metrics(truth_trail(other))["turned_deg"], 3) != metrics["turned_deg"]


def test_unknown_scenario_still_closes_the_file(tmp_path: Path) -> None:
    path = tmp_path / "x.mcap"
    with pytest.raises(KeyError, match="unknown scenario"):
        run_recorded("no-such-scenario", ScenarioOptions(), _args(path))
    assert harness.CORE_OBSERVERS == []
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        assert make_reader(f).get_summary() is not None
