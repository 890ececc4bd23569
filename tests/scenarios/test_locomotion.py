"""The walk and turn scenarios pass on the real PyBullet physics, and the CLI reports them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from scenarios.registry import ScenarioOptions, run_scenario, scenario_names


@pytest.mark.parametrize("name", ["walk", "turn"])
def test_scenario_passes(name: str) -> None:
    result = run_scenario(name, ScenarioOptions(seed=0))
    failed = [f"{c.name}: {c.detail}" for c in result.criteria if not c.passed]
    assert result.passed, failed


def test_cli_prints_json_with_passed_and_exit_code() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hexapod", "scenario", "turn", "--json", "--seed", "3"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    report = json.loads(out.stdout)
    assert report["scenario"] == "turn"
    assert report["passed"] is True and out.returncode == 0
    assert {"turned_deg", "position_drift_m"} <= set(report["metrics"])


def test_unknown_scenario_exits_2() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hexapod", "scenario", "nope"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert out.returncode == 2 and "unknown scenario" in out.stderr
    assert "walk" in scenario_names()
