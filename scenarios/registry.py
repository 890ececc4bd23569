"""Scenario registry: each scenario is a function ``run(options) -> ScenarioResult``.

A scenario module registers itself with :func:`scenario`; ``hexapod scenario NAME`` looks it
up here. Scenarios run robot-core with the simulator in-process, as fast as the machine
allows, and score the run against pass criteria that are printed with the metrics.

Every criterion is scored on the simulator's ground truth. Beside its own run a scenario names
one or more *control runs*: the same task with the behaviour under test switched off (or the
scene changed so that it must not trigger), scored by the same criteria. A scenario passes
only when its own criteria hold and every control fails them: a yardstick that a control
passes cannot tell the behaviour from its absence.
"""

from __future__ import annotations

import enum
import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Modules that define scenarios; imported on first lookup.
SCENARIO_MODULES: tuple[str, ...] = (
    "hexapod.scenarios.locomotion",
    "hexapod.scenarios.planning",
    "hexapod.scenarios.planning_random",
    "hexapod.scenarios.mapping",
    "hexapod.scenarios.terrain",
    "hexapod.scenarios.ransac",
    "hexapod.scenarios.blind_zone",
    "hexapod.scenarios.explore",
)


@dataclass(frozen=True)
class ScenarioOptions:
    seed: int = 0
    plot_path: Path | None = None
    ideal_sensors: bool = False
    """Exact simulated sensors; by default the IMU, depth camera, FSRs and servos are
    imperfect (``SimConfig.noise``)."""
    extra: dict[str, Any] = field(default_factory=dict)


class Sense(enum.Enum):
    """Which way a measured criterion is bounded: its worst value over seeds is the largest for
    ``AT_MOST`` and the smallest for ``AT_LEAST``."""

    AT_MOST = "at_most"
    AT_LEAST = "at_least"


@dataclass(frozen=True)
class Criterion:
    """One pass criterion: ``name`` holds when ``passed``; ``detail`` states measured vs limit.
    A measured criterion also carries its ``value``, ``limit`` and ``sense`` (for the seed
    table); a yes/no criterion leaves them ``None``."""

    name: str
    passed: bool
    detail: str
    value: float | None = None
    limit: float | None = None
    sense: Sense | None = None


def _criterion_json(c: Criterion) -> dict[str, Any]:
    out: dict[str, Any] = {"name": c.name, "passed": c.passed, "detail": c.detail}
    if c.sense is not None:
        out.update(value=c.value, limit=c.limit, sense=c.sense.value)
    return out


def _criteria_json(criteria: tuple[Criterion, ...]) -> list[dict[str, Any]]:
    return [_criterion_json(c) for c in criteria]


@dataclass(frozen=True)
class ControlRun:
    """A control run: the scenario's task with the behaviour under test absent, scored by the
    scenario's own criteria (``criteria``). ``passed`` means it met them all, which a control
    must not do."""

    name: str
    metrics: dict[str, Any]
    criteria: tuple[Criterion, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.criteria)

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "passed": self.passed,
            "metrics": self.metrics,
            "criteria": _criteria_json(self.criteria),
        }


@dataclass(frozen=True)
class ScenarioResult:
    name: str
    metrics: dict[str, Any]
    criteria: tuple[Criterion, ...]
    controls: tuple[ControlRun, ...] = ()

    @property
    def criteria_passed(self) -> bool:
        """The scenario's own criteria all hold."""
        return all(c.passed for c in self.criteria)

    @property
    def controls_failed(self) -> bool:
        """Every control run fails the criteria (true when there is no control)."""
        return not any(c.passed for c in self.controls)

    @property
    def passed(self) -> bool:
        return bool(self.criteria) and self.criteria_passed and self.controls_failed

    def failures(self) -> list[str]:
        """Why the scenario did not pass: failing criteria and controls that passed."""
        out = [f"{c.name}: {c.detail}" for c in self.criteria if not c.passed]
        out += [f"control {c.name!r} passed the criteria" for c in self.controls if c.passed]
        return out

    def to_json(self) -> dict[str, Any]:
        return {
            "scenario": self.name,
            "passed": self.passed,
            "metrics": self.metrics,
            "criteria": _criteria_json(self.criteria),
            "controls": [c.to_json() for c in self.controls],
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
    """``value ≤ limit``, with both in the detail (NaN fails)."""
    return Criterion(
        name,
        bool(value <= limit),
        f"{value:.4g} {unit} (limit ≤ {limit:.4g} {unit})",
        float(value),
        float(limit),
        Sense.AT_MOST,
    )


def at_least(name: str, value: float, limit: float, unit: str) -> Criterion:
    """``value ≥ limit``, with both in the detail (NaN fails)."""
    return Criterion(
        name,
        bool(value >= limit),
        f"{value:.4g} {unit} (limit ≥ {limit:.4g} {unit})",
        float(value),
        float(limit),
        Sense.AT_LEAST,
    )
