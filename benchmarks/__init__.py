"""Benchmarks that print measured numbers. Each module has ``run(quick: bool) -> dict``.

``hexapod bench`` runs them all (or ``--only NAME``); targets are printed beside the
measurements, never asserted in tests (the machines are shared and noisy).
"""

from __future__ import annotations

import importlib
from typing import Any

BENCHMARKS: dict[str, str] = {
    "control": "hexapod.benchmarks.control",
    "planning": "hexapod.benchmarks.planning",
    "mapping": "hexapod.benchmarks.mapping",
    "localisation": "hexapod.benchmarks.localisation",
    "latency": "hexapod.benchmarks.latency",
    "servo-bus": "hexapod.benchmarks.servo_bus",
    "recording": "hexapod.benchmarks.recording",
    "realtime": "hexapod.benchmarks.realtime",
    "plan-replay": "hexapod.benchmarks.plan_replay",
    "fleet": "hexapod.benchmarks.fleet",
    "shared-world": "hexapod.benchmarks.shared_world",
}


def available() -> list[str]:
    found = []
    for name, module in BENCHMARKS.items():
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            continue
        found.append(name)
    return found


def run(name: str, quick: bool = False, minutes: float | None = None) -> dict[str, Any]:
    """Run one benchmark; ``minutes`` (per run) only for those that take it (realtime)."""
    module = importlib.import_module(BENCHMARKS[name])
    if minutes is None:
        result: dict[str, Any] = module.run(quick)
    elif getattr(module, "ACCEPTS_MINUTES", False):
        result = module.run(quick, minutes=minutes)
    else:
        raise ValueError(f"benchmark {name!r} has no --minutes option")
    return result
