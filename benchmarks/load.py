"""A bounded busy process that loads one CPU core while a benchmark measures (started and
stopped by the benchmark; it also ends by itself after ``max_s``, whatever happens)."""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Iterator
from contextlib import contextmanager


def _busy(until_monotonic_s: float) -> None:
    x = 0
    while time.monotonic() < until_monotonic_s:
        x += 1


@contextmanager
def busy_core(enabled: bool = True, max_s: float = 3600.0) -> Iterator[None]:
    """Load one core for the duration of the ``with`` block (no-op when not ``enabled``)."""
    if not enabled:
        yield
        return
    process = multiprocessing.get_context("spawn").Process(
        target=_busy, args=(time.monotonic() + max_s,), name="bench-load", daemon=True
    )
    process.start()
    try:
        yield
    finally:
        process.terminate()
        process.join(timeout=5.0)
