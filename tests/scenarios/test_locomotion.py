"""The CLI reports a scenario (its passing on seeds is tests/scenarios/test_scenario_seeds.py)."""

from __future__ import annotations

import json
import subprocess
import sys

from hexapod.scenarios.registry import scenario_names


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
    assert [c["passed"] for c in report["controls"]] == [False]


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
