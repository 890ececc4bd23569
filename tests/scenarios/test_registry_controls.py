"""A scenario passes only when its own criteria hold and every control run fails them."""

from __future__ import annotations

import math

from hexapod.scenarios.registry import (
    ControlRun,
    Criterion,
    ScenarioResult,
    Sense,
    at_least,
    at_most,
)

OK = Criterion("ok", True, "")
BAD = Criterion("bad", False, "")


def test_passes_with_criteria_held_and_every_control_failing() -> None:
    result = ScenarioResult("s", {}, (OK,), (ControlRun("off", {}, (OK, BAD)),))
    assert result.passed and result.failures() == []


def test_a_control_that_meets_the_criteria_fails_the_scenario() -> None:
    result = ScenarioResult("s", {}, (OK,), (ControlRun("off", {}, (OK,)),))
    assert not result.passed
    assert result.criteria_passed and not result.controls_failed
    assert result.failures() == ["control 'off' passed the criteria"]


def test_a_failing_criterion_fails_the_scenario_and_no_criteria_cannot_pass() -> None:
    assert not ScenarioResult("s", {}, (OK, BAD)).passed
    assert not ScenarioResult("s", {}, ()).passed


def test_json_carries_controls_and_measured_values() -> None:
    control = ControlRun("off", {"x": 1.0}, (at_most("x ≤ 0.5", 1.0, 0.5, "m"),))
    out = ScenarioResult("s", {}, (at_least("y ≥ 2", 3.0, 2.0, "m"),), (control,)).to_json()
    assert out["passed"] is True
    assert out["criteria"][0] | {"detail": ""} == {
        "name": "y ≥ 2",
        "passed": True,
        "detail": "",
        "value": 3.0,
        "limit": 2.0,
        "sense": "at_least",
    }
    assert out["controls"] == [
        {
            "name": "off",
            "passed": False,
            "metrics": {"x": 1.0},
            "criteria": [
                {
                    "name": "x ≤ 0.5",
                    "passed": False,
                    "detail": "1 m (limit ≤ 0.5 m)",
                    "value": 1.0,
                    "limit": 0.5,
                    "sense": "at_most",
                }
            ],
        }
    ]


def test_nan_fails_both_senses() -> None:
    assert not at_most("n", math.nan, 1.0, "").passed
    assert not at_least("n", math.nan, 1.0, "").passed
    assert at_most("n", 1.0, 1.0, "").sense is Sense.AT_MOST
