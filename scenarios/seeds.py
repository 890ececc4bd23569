"""Scenarios over many seeds: run them in parallel processes, summarise, print the table.

``hexapod scenario NAME --seeds 0-19`` and ``hexapod scenario all --seeds 0-4 --markdown`` use
this. Each (scenario, seed) run is one job in a process pool of up to the core count (every
run builds its own PyBullet client, so runs share nothing), seed by seed; ``--jsonl FILE
--resume`` keeps the runs a stopped run wrote and runs only the rest. The summary of a
scenario over its seeds is: the pass rate; for every criterion how many seeds met it and the
median and worst (largest for ``≤``, smallest for ``≥``) measured value; for every control how
many seeds it failed on (it must fail on all of them).
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import math
import multiprocessing
import os
import re
import signal
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hexapod.scenarios.registry import ScenarioOptions, Sense, run_scenario

_RANGE = re.compile(r"^(\d+)(?:-(\d+))?$")
_PR_SET_PDEATHSIG = 1


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"0-19"``, ``"3"`` or ``"0,2,5-7"`` → the seeds, in order, without repeats."""
    seeds: list[int] = []
    for part in text.split(","):
        m = _RANGE.match(part.strip())
        if m is None:
            raise ValueError(f"bad seed list {text!r}: {part!r} is not N or N-M (e.g. 0-19)")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise ValueError(f"bad seed range {part!r} in {text!r}: the end is before the start")
        seeds.extend(s for s in range(lo, hi + 1) if s not in seeds)
    return tuple(seeds)


def _run_one(job: tuple[str, int, bool]) -> dict[str, Any]:
    name, seed, ideal = job
    t0 = time.perf_counter()
    out = run_scenario(name, ScenarioOptions(seed=seed, ideal_sensors=ideal)).to_json()
    out["seed"] = seed
    out["ideal_sensors"] = ideal
    out["wall_s"] = round(time.perf_counter() - t0, 2)
    return out


def _lower_priority(niceness: int) -> None:
    """A pool worker's initializer: die with the process that started it, and with
    ``niceness`` > 0 run at that lower priority, so that the scheduler gives the cores to any
    other process that wants them first.

    With Linux's autogroup scheduling (``/proc/sys/kernel/sched_autogroup_enabled``) a nice
    value counts only against the processes of the same session: the worker's own niceness
    would leave its session's share of the cores as large as that of any other session (a
    robot-core started by a test in a session of its own). So the worker starts a session of
    its own and lowers that session's autogroup too."""
    if sys.platform == "linux":
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if niceness <= 0:
        return
    os.nice(niceness)
    if sys.platform == "linux":
        os.setsid()
        with contextlib.suppress(OSError):
            Path("/proc/self/autogroup").write_text(f"{niceness}\n")


def job_order(names: Sequence[str], seeds: Sequence[int]) -> list[tuple[str, int]]:
    """The (scenario, seed) jobs seed by seed — every scenario on the first seed, then on the
    next — so that a run stopped early has the same seeds of every scenario; within a seed
    in the order given (put the slow ones first: the pool then ends on short jobs)."""
    return [(n, s) for s in seeds for n in names]


def read_jsonl(path: str) -> list[dict[str, Any]]:
    """The runs a ``--jsonl`` file holds (a last line cut short by a kill is skipped)."""
    runs: list[dict[str, Any]] = []
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                try:
                    runs.append(json.loads(line))
                except json.JSONDecodeError:
                    continue
    except FileNotFoundError:
        pass
    return runs


def run_seeds(
    names: Sequence[str],
    seeds: Sequence[int],
    workers: int | None = None,
    ideal_sensors: bool = False,
    on_result: Callable[[dict[str, Any]], None] | None = None,
    done: Sequence[dict[str, Any]] = (),
) -> dict[str, list[dict[str, Any]]]:
    """Run every scenario of ``names`` on every seed; name → the runs' JSON, in seed order.
    ``workers`` defaults to the core count; 1 runs in this process. Runs in ``done`` (read
    back from a ``--jsonl`` file, same sensors) are kept and not run again."""
    return run_jobs(job_order(names, seeds), workers, ideal_sensors, on_result, done)


def run_jobs(
    jobs: Sequence[tuple[str, int]],
    workers: int | None = None,
    ideal_sensors: bool = False,
    on_result: Callable[[dict[str, Any]], None] | None = None,
    done: Sequence[dict[str, Any]] = (),
    niceness: int = 0,
) -> dict[str, list[dict[str, Any]]]:
    """Run these (scenario, seed) jobs, handed to the workers in the order given; scenario →
    its runs' JSON, in seed order (as :func:`run_seeds`, for jobs that are not a full
    scenarios × seeds product). ``niceness`` > 0 runs the workers (always processes then) at
    that lower priority, on the cores' idle time: the results do not depend on it, since a
    scenario runs on simulated time."""
    names = list(dict.fromkeys(n for n, _ in jobs))
    wanted = set(jobs)
    kept = {
        (r["scenario"], int(r["seed"])): r
        for r in done
        if (r.get("scenario"), int(r["seed"])) in wanted
        and bool(r.get("ideal_sensors", False)) == ideal_sensors
    }
    todo = [(n, s, ideal_sensors) for n, s in jobs if (n, s) not in kept]
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(todo)))
    results: list[dict[str, Any]] = list(kept.values())
    if n_workers == 1 and niceness <= 0:
        for job in todo:
            results.append(_run_one(job))
            if on_result is not None:
                on_result(results[-1])
    else:
        # The workers live for the whole run (each imports the simulator once) and take the
        # next job as they finish one.
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(
            n_workers, mp_context=ctx, initializer=_lower_priority, initargs=(niceness,)
        ) as pool:
            for future in as_completed([pool.submit(_run_one, job) for job in todo]):
                out = future.result()
                results.append(out)
                if on_result is not None:
                    on_result(out)
    grouped: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    for out in sorted(results, key=lambda r: int(r["seed"])):
        grouped[out["scenario"]].append(out)
    return grouped


@dataclass(frozen=True)
class CriterionSummary:
    name: str
    passed: int
    runs: int
    median: float | None
    worst: float | None
    limit: float | None
    sense: str | None


@dataclass(frozen=True)
class ControlSummary:
    name: str
    failed: int
    runs: int


@dataclass(frozen=True)
class SeedSummary:
    scenario: str
    seeds: tuple[int, ...]
    passed: int
    criteria: tuple[CriterionSummary, ...]
    controls: tuple[ControlSummary, ...]
    metrics: dict[str, tuple[float, float, float]]
    """Every numeric metric (flattened, dotted keys): (min, median, max) over the seeds."""
    wall_s: float | None = None
    """Median wall-clock time of one seed's run, controls included (s)."""

    @property
    def pass_rate(self) -> float:
        return self.passed / len(self.seeds) if self.seeds else math.nan

    def to_json(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "seeds": list(self.seeds),
            "passed": self.passed,
            "pass_rate": round(self.pass_rate, 4),
            "criteria": [c.__dict__ for c in self.criteria],
            "controls": [c.__dict__ for c in self.controls],
            "metrics_min_median_max": {k: list(v) for k, v in self.metrics.items()},
            "median_wall_s": self.wall_s,
        }


def flatten_numbers(value: Any, prefix: str = "") -> dict[str, float]:
    """The numeric leaves of a metrics tree (dicts and lists of dicts), dotted keys; booleans
    count as 0/1, strings and lists of plain numbers (coordinates) are left out."""
    out: dict[str, float] = {}
    if isinstance(value, bool):
        out[prefix] = float(value)
    elif isinstance(value, int | float):
        if math.isfinite(float(value)):
            out[prefix] = float(value)
    elif isinstance(value, dict):
        for k, v in value.items():
            out.update(flatten_numbers(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(value, list | tuple) and value and isinstance(value[0], dict):
        for i, v in enumerate(value):
            label = v.get("approach", v.get("name", i)) if isinstance(v, dict) else i
            out.update(flatten_numbers(v, f"{prefix}[{label}]"))
    return out


def _worst(values: list[float], sense: str | None) -> float | None:
    if not values or sense is None:
        return None
    return max(values) if sense == Sense.AT_MOST.value else min(values)


def summarise(scenario: str, runs: Sequence[dict[str, Any]]) -> SeedSummary:
    """Pass rate, criteria, controls and metric spreads of one scenario's seed runs."""
    criteria: list[CriterionSummary] = []
    names = [c["name"] for c in runs[0]["criteria"]] if runs else []
    for i, name in enumerate(names):
        cs = [r["criteria"][i] for r in runs if i < len(r["criteria"])]
        values = [float(c["value"]) for c in cs if c.get("value") is not None]
        finite = [v for v in values if math.isfinite(v)]
        sense = cs[0].get("sense")
        worst = _worst(values, sense)
        criteria.append(
            CriterionSummary(
                name=name,
                passed=sum(bool(c["passed"]) for c in cs),
                runs=len(cs),
                median=float(np.median(finite)) if finite else None,
                worst=worst,
                limit=cs[0].get("limit"),
                sense=sense,
            )
        )
    controls: list[ControlSummary] = []
    for i, c in enumerate(runs[0]["controls"] if runs else []):
        ran = [r["controls"][i] for r in runs if i < len(r["controls"])]
        controls.append(ControlSummary(c["name"], sum(not x["passed"] for x in ran), len(ran)))
    spread: dict[str, list[float]] = {}
    for r in runs:
        for k, v in flatten_numbers(r["metrics"]).items():
            spread.setdefault(k, []).append(v)
    metrics = {
        k: (min(v), float(np.median(v)), max(v)) for k, v in spread.items() if len(v) == len(runs)
    }
    walls = [float(r["wall_s"]) for r in runs if "wall_s" in r]
    return SeedSummary(
        scenario=scenario,
        seeds=tuple(int(r["seed"]) for r in runs),
        passed=sum(bool(r["passed"]) for r in runs),
        criteria=tuple(criteria),
        controls=tuple(controls),
        metrics=metrics,
        wall_s=float(np.median(walls)) if walls else None,
    )


def _fmt(x: float | None) -> str:
    if x is None:
        return "–"
    if not math.isfinite(x):
        return str(x)
    return f"{x:.4g}"


def format_text(summary: SeedSummary) -> str:
    """The summary as plain text, for the terminal."""
    n = len(summary.seeds)
    lines = [
        f"scenario {summary.scenario}: passed on {summary.passed}/{n} seeds "
        f"({100 * summary.pass_rate:.0f} %), seeds {_seed_text(summary.seeds)}"
    ]
    for c in summary.criteria:
        bound = f"{'≤' if c.sense == Sense.AT_MOST.value else '≥'} {_fmt(c.limit)}"
        measured = f"median {_fmt(c.median)}, worst {_fmt(c.worst)} ({bound})" if c.sense else ""
        lines.append(f"  [{c.passed}/{c.runs}] {c.name} {measured}".rstrip())
    for k in summary.controls:
        lines.append(f"  control {k.name}: failed the criteria on {k.failed}/{k.runs} seeds")
    lines.append("  metrics (min / median / max):")
    for key, (lo, med, hi) in summary.metrics.items():
        lines.append(f"    {key}: {_fmt(lo)} / {_fmt(med)} / {_fmt(hi)}")
    return "\n".join(lines)


def _seed_text(seeds: Sequence[int]) -> str:
    if len(seeds) == 1:
        return str(seeds[0])
    if seeds and list(seeds) == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(str(s) for s in seeds)


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def format_markdown(summaries: Sequence[SeedSummary]) -> str:
    """One table per scenario: its criteria with pass count, median, worst and limit, then its
    controls with the number of seeds each failed on."""
    lines: list[str] = []
    for s in summaries:
        n = len(s.seeds)
        wall = f"; {s.wall_s:.0f} s a seed" if s.wall_s is not None else ""
        lines.append(
            f"### {s.scenario}: {s.passed}/{n} seeds passed ({100 * s.pass_rate:.0f} %), "
            f"seeds {_seed_text(s.seeds)}{wall}"
        )
        lines.append("")
        lines.append("| criterion | seeds met | median | worst | limit |")
        lines.append("|---|---|---|---|---|")
        for c in s.criteria:
            bound = f"{'≤' if c.sense == Sense.AT_MOST.value else '≥'} {_fmt(c.limit)}"
            lines.append(
                f"| {_md(c.name)} | {c.passed}/{c.runs} | {_fmt(c.median)} | {_fmt(c.worst)} "
                f"| {bound if c.sense else 'yes/no'} |"
            )
        for k in s.controls:
            verdict = "fails on every seed" if k.failed == k.runs else "PASSED on some seeds"
            lines.append(
                f"| control **{_md(k.name)}** must fail | failed {k.failed}/{k.runs} "
                f"| | | {verdict} |"
            )
        lines.append("")
    return "\n".join(lines)
