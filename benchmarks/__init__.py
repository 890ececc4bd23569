"""Benchmarks that print measured numbers. Each module has ``run(quick: bool) -> dict``.

``hexapod bench`` runs them all (or ``--only NAME``); targets are printed beside the
measurements, never asserted in tests (the machines are shared and noisy).
"""

from __future__ import annotations

import importlib
from typing import Any

BENCHMARKS: dict[str, str] = {
    "control": "benchmarks.control",
    "planning": "benchmarks.planning",
    "mapping": "benchmarks.mapping",
    "latency": "benchmarks.latency",
    "servo-bus": "benchmarks.servo_bus",
    "recording": "benchmarks.recording",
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


def run(name: str, quick: bool = False) -> dict[str, Any]:
    result: dict[str, Any] = importlib.import_module(BENCHMARKS[name]).run(quick)
    return result
