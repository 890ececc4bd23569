"""robot-core's tick timing, logged once a period as one machine-readable line.

The control loop keeps the wall time of every tick (tick + publishing); once every
:data:`LOOP_STATS_PERIOD_S` the bus node logs the window's figures with :func:`format_line`,
and a reader of the log (``hexapod soak``) gets them back with :func:`parse_line`: the format
is defined here only.

    loop stats: ticks=2400 median_ms=3.10 p99_ms=9.20 max_ms=15.04 overruns=0
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["LOOP_STATS_PERIOD_S", "LoopStats", "format_line", "parse_line", "summarise"]

LOOP_STATS_PERIOD_S = 60.0
"""How often robot-core logs its tick timing (s)."""

_PREFIX = "loop stats:"
_PATTERN = re.compile(
    r"loop stats: ticks=(?P<ticks>\d+) median_ms=(?P<median>[\d.]+) p99_ms=(?P<p99>[\d.]+) "
    r"max_ms=(?P<max>[\d.]+) overruns=(?P<overruns>\d+)"
)


@dataclass(frozen=True)
class LoopStats:
    """The tick durations of one window: count, median, 99th percentile, max (s), and the
    ticks in it that ended after the next deadline."""

    ticks: int
    median_s: float
    p99_s: float
    max_s: float
    overruns: int


def summarise(durations_s: Sequence[float], overruns: int) -> LoopStats | None:
    """The figures of a window of tick durations; None for an empty window."""
    if not durations_s:
        return None
    ordered = sorted(durations_s)
    n = len(ordered)
    p99 = ordered[min(n - 1, round(0.99 * (n - 1)))]
    return LoopStats(n, ordered[n // 2], p99, ordered[-1], overruns)


def format_line(stats: LoopStats) -> str:
    return (
        f"{_PREFIX} ticks={stats.ticks} median_ms={1e3 * stats.median_s:.2f} "
        f"p99_ms={1e3 * stats.p99_s:.2f} max_ms={1e3 * stats.max_s:.2f} "
        f"overruns={stats.overruns}"
    )


def parse_line(line: str) -> LoopStats | None:
    """The stats in a log line written with :func:`format_line`; None for any other line."""
    if _PREFIX not in line:
        return None
    match = _PATTERN.search(line)
    if match is None:
        return None
    return LoopStats(
        ticks=int(match["ticks"]),
        median_s=float(match["median"]) / 1e3,
        p99_s=float(match["p99"]) / 1e3,
        max_s=float(match["max"]) / 1e3,
        overruns=int(match["overruns"]),
    )
