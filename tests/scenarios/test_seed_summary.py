"""Seed lists, the summary over seeds (pass rate, worst values, controls) and its table."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import pytest

from hexapod.scenarios.registry import ControlRun, ScenarioResult, at_least, at_most
from hexapod.scenarios.seeds import flatten_numbers, format_markdown, parse_seeds, summarise


@pytest.mark.parametrize(
    ("text", "seeds"),
    [("0-3", (0, 1, 2, 3)), ("7", (7,)), ("0,2,5-6", (0, 2, 5, 6)), ("1-2,2", (1, 2))],
)
def test_parse_seeds(text: str, seeds: tuple[int, ...]) -> None:
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["", "a", "3-1", "1-", "-2", "0-19x"])
def test_parse_seeds_rejects(text: str) -> None:
    with pytest.raises(ValueError, match="seed"):
        parse_seeds(text)


def _run(seed: int, drift: float, ratio: float, control_ok: bool) -> dict[str, Any]:
    control = ControlRun("off", {}, (at_most("drift", 0.0 if control_ok else 1.0, 0.5, "m"),))
    result = ScenarioResult(
        "s",
        {"drift_m": drift, "nested": {"ratio": ratio, "label": "x"}, "xy": [1.0, 2.0]},
        (at_most("drift", drift, 0.5, "m"), at_least("ratio", ratio, 0.9, "")),
        (control,),
    )
    out = result.to_json()
    out["seed"] = seed
    return out


def test_summary_counts_passes_worst_values_and_failed_controls() -> None:
    runs = [_run(0, 0.1, 1.0, False), _run(1, 0.7, 0.95, False), _run(2, 0.2, 0.8, True)]
    s = summarise("s", runs)
    assert s.seeds == (0, 1, 2) and s.passed == 1  # seed 1 drifts, seed 2 ratio + control
    drift, ratio = s.criteria
    assert (drift.passed, drift.median, drift.worst) == (2, 0.2, 0.7)  # worst of ≤ is the max
    assert (ratio.passed, ratio.median, ratio.worst) == (2, 0.95, 0.8)  # worst of ≥ is the min
    assert (s.controls[0].failed, s.controls[0].runs) == (2, 3)
    assert s.metrics["nested.ratio"] == (0.8, 0.95, 1.0)
    assert "xy" not in s.metrics and "nested.label" not in s.metrics
    table = format_markdown([s])
    assert "### s: 1/3 seeds passed (33 %), seeds 0-2" in table
    assert "| drift | 2/3 | 0.2 | 0.7 | ≤ 0.5 |" in table
    assert "failed 2/3" in table and "PASSED on some seeds" in table


def test_flatten_names_list_entries_by_their_approach() -> None:
    flat = flatten_numbers({"runs": [{"approach": "forward", "dip": 0.01, "fell": False}]})
    assert flat == {"runs[forward].dip": 0.01, "runs[forward].fell": 0.0}


def test_cli_rejects_a_bad_seed_list() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hexapod", "scenario", "turn", "--seeds", "5-1"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert out.returncode == 2 and "end is before the start" in out.stderr


def test_jobs_go_seed_by_seed() -> None:
    from hexapod.scenarios.seeds import job_order

    assert job_order(["a", "b"], [0, 1]) == [("a", 0), ("b", 0), ("a", 1), ("b", 1)]


def test_resume_keeps_the_runs_done_and_runs_the_rest(monkeypatch: pytest.MonkeyPatch) -> None:
    """Runs read back from a --jsonl file are kept, not run again; the others run. Control: a
    kept run under the other sensors does not count (it is run)."""
    import hexapod.scenarios.seeds as seeds

    ran: list[tuple[str, int, bool]] = []

    def fake(job: tuple[str, int, bool]) -> dict[str, Any]:
        ran.append(job)
        return {**_run(job[1], 0.1, 1.0, False), "scenario": job[0], "ideal_sensors": job[2]}

    monkeypatch.setattr(seeds, "_run_one", fake)
    done = [
        {**_run(0, 0.7, 1.0, False), "scenario": "s", "ideal_sensors": False},
        {**_run(1, 0.1, 1.0, False), "scenario": "s", "ideal_sensors": True},
    ]
    grouped = seeds.run_seeds(["s"], [0, 1, 2], workers=1, done=done)
    assert ran == [("s", 1, False), ("s", 2, False)]
    assert [r["seed"] for r in grouped["s"]] == [0, 1, 2]
    assert grouped["s"][0]["metrics"]["drift_m"] == 0.7  # the kept run, not a new one


def test_read_jsonl_skips_a_line_cut_short(tmp_path: Any) -> None:
    from hexapod.scenarios.seeds import read_jsonl

    path = tmp_path / "runs.jsonl"
    path.write_text('{"scenario": "s", "seed": 0}\n{"scenario": "s", "se')
    assert read_jsonl(str(path)) == [{"scenario": "s", "seed": 0}]
    assert read_jsonl(str(tmp_path / "missing.jsonl")) == []


def test_cli_resume_needs_a_jsonl_file() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hexapod", "scenario", "turn,walk", "--seeds", "0", "--resume"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert out.returncode == 2 and "--resume needs --jsonl" in out.stderr
