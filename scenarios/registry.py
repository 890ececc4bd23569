"""Scenario registry: each scenario is a function ``run(options) -> ScenarioResult``.

A scenario module registers itself with :func:`scenario`; ``hexapod scenario NAME`` looks it
up here. Scenarios run robot-core with the simulator in-process, as fast as the machine
allows, and score the run against pass criteria that are printed with the metrics.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Modules that define scenarios; imported on first lookup.
SCENARIO_MODULES: tuple[str, ...] = (
    "scenarios.locomotion",
    "scenarios.planning",
    "scenarios.planning_random",
    "scenarios.mapping",
    "scenarios.terrain",
    "scenarios.ransac",
)


@dataclass(frozen=True)
class ScenarioOptions:
    seed: int = 0
    plot_path: Path | None = None
    ideal_sensors: bool = False
    """Exact simulated sensors; by default the IMU, depth camera, FSRs and servos are
    imperfect (``SimConfig.noise``)."""
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Criterion:
    """One pass criterion: ``name`` holds when ``passed``; ``detail`` states measured vs limit."""

    name: str
    passed: bool
    detail: str


@dataclass(frozen=True)
class ScenarioResult:
    name: str
    metrics: dict[str, Any]
    criteria: tuple[Criterion, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.criteria)

    def to_json(self) -> dict[str, Any]:
        return {
            "scenario": self.name,
            "passed": self.passed,
            "metrics": self.metrics,
            "criteria": [
                {"name": c.name, "passed": c.passed, "detail": c.detail} for c in self.criteria
            ],
        }


ScenarioFn = Callable[[ScenarioOptions], ScenarioResult]
_REGISTRY: dict[str, tuple[ScenarioFn, str]] = {}


def scenario(name: str, summary: str) -> Callable[[ScenarioFn], ScenarioFn]:
    """Register ``fn`` as scenario ``name``."""

    def register(fn: ScenarioFn) -> ScenarioFn:
        if name in _REGISTRY:
            raise ValueError(f"scenario {name!r} registered twice")
        _REGISTRY[name] = (fn, summary)
        return fn

    return register


def _load_all() -> None:
    for module in SCENARIO_MODULES:
        importlib.import_module(module)


def scenario_names() -> dict[str, str]:
    """Name → one-line summary of every scenario."""
    _load_all()
    return {name: summary for name, (_, summary) in sorted(_REGISTRY.items())}


def run_scenario(name: str, options: ScenarioOptions) -> ScenarioResult:
    _load_all()
    if name not in _REGISTRY:
        known = ", ".join(sorted(_REGISTRY))
        raise KeyError(f"unknown scenario {name!r}; known: {known}")
    return _REGISTRY[name][0](options)


def at_most(name: str, value: float, limit: float, unit: str) -> Criterion:
    """``value ≤ limit``, with both in the detail."""
    return Criterion(name, bool(value <= limit), f"{value:.4g} {unit} (limit ≤ {limit:.4g} {unit})")


def at_least(name: str, value: float, limit: float, unit: str) -> Criterion:
    """``value ≥ limit``, with both in the detail."""
    return Criterion(name, bool(value >= limit), f"{value:.4g} {unit} (limit ≥ {limit:.4g} {unit})")
