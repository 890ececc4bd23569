"""robot-core's periodic ``loop stats`` line: written and read back by one module."""

from __future__ import annotations

import logging

import pytest

from robot_core.runtime.loop_stats import LoopStats, format_line, parse_line, summarise


def test_summary_of_a_window() -> None:
    durations = [0.001] * 98 + [0.020, 0.050]
    stats = summarise(durations, overruns=2)
    assert stats == LoopStats(100, 0.001, 0.020, 0.050, 2)
    assert summarise([], 0) is None


def test_a_line_reads_back_and_other_lines_do_not() -> None:
    stats = LoopStats(2400, 0.0031, 0.0092, 0.01504, 3)
    line = "2026-12-15 07:53:51,601 INFO __main__: " + format_line(stats)
    back = parse_line(line)
    assert back is not None
    assert back.ticks == 2400 and back.overruns == 3
    assert back.p99_s == pytest.approx(0.0092) and back.max_s == pytest.approx(0.01504)
    # the shutdown summary and unrelated lines are not stats
    assert parse_line("loop: 925 ticks, tick+publish median 27.6 ms, p99 612.7 ms") is None
    assert parse_line("loop stats: garbled") is None


def test_the_node_logs_the_window_once_a_period(caplog: pytest.LogCaptureFixture) -> None:
    from robot_core.bus.node import periodic_loop_stats

    class Loop:
        def __init__(self) -> None:
            self.taken = 0

        def take_window(self) -> tuple[list[float], int]:
            self.taken += 1
            return [0.002, 0.004], 1

    seen: list[int] = []
    loop = Loop()
    caplog.set_level(logging.INFO)
    every_tick = periodic_loop_stats(loop, lambda s, e: seen.append(1), period_s=0.0)  # type: ignore[arg-type]
    every_tick(None, [])  # type: ignore[arg-type]
    never = periodic_loop_stats(loop, lambda s, e: seen.append(1), period_s=3600.0)  # type: ignore[arg-type]
    never(None, [])  # type: ignore[arg-type]
    assert seen == [1, 1]
    assert loop.taken == 1  # the hour-long period has not come round: no line
    lines = [r.getMessage() for r in caplog.records if parse_line(r.getMessage())]
    assert len(lines) == 1 and "overruns=1" in lines[0]
