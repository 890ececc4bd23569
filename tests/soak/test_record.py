"""The soak's bookkeeping: the log reader, the per-minute records and the verdict."""

from __future__ import annotations

from pathlib import Path

from hexapod.soak.record import LogReader, MinuteRecord, ProcessFigures, judge
from robot_core.runtime.loop_stats import LoopStats, format_line


def _minute(minute: int, rss_mb: float, **kw: int) -> MinuteRecord:
    fields = {"errors": 0, "log_errors": 0, "restarts": 0, **kw}
    return MinuteRecord(
        minute=minute, elapsed_s=60.0 * minute,
        processes={"server": ProcessFigures(1, rss_mb, 30, 20)},
        tick_p99_ms=5.0, tick_max_ms=9.0, overruns=0, ws_lag_p50_ms=2.0, ws_lag_p99_ms=9.0,
        ws_lag_max_ms=12.0, ws_states=2400, ws_connects=3, requests=100, refused=4,
        reloads=1, **fields,
    )  # fmt: skip


def test_the_reader_finds_errors_and_stats_in_appended_lines_only(tmp_path: Path) -> None:
    path = tmp_path / "demo.log"
    path.write_text("x INFO a: started\nx WARNING server: stalled 0.3 s\n")
    reader = LogReader(path)
    first = reader.scan()
    assert first.error_lines == [] and first.loop_stats == []  # a warning is not an error
    stats = LoopStats(2400, 0.003, 0.009, 0.015, 0)
    with open(path, "a") as f:
        f.write(f"x INFO __main__: {format_line(stats)}\n")
        f.write("x ERROR server.api: boom\nTraceback (most recent call last):\n  File")
    second = reader.scan()
    assert len(second.error_lines) == 2
    assert [s.ticks for s in second.loop_stats] == [2400]
    assert reader.scan().error_lines == []  # read once; the unfinished line waits
    with open(path, "a") as f:
        f.write(' "x.py", line 1\n')
    assert reader.scan().error_lines == []


def test_a_clean_soak_passes_and_each_kind_of_failure_fails_it() -> None:
    clean = [_minute(m, 100.0) for m in range(1, 13)]
    assert judge(clean).passed
    assert judge(clean).rss_goal_met is True
    for kind in ("errors", "log_errors", "restarts"):
        broken = [*clean[:-1], _minute(12, 100.0, **{kind: 1})]
        assert not judge(broken).passed, kind


def test_rss_growth_is_measured_after_the_settling_minutes() -> None:
    # growing in the first ten minutes does not count; growing 10 % after does
    early_growth = [_minute(m, 50.0 + 5 * m if m < 10 else 100.0) for m in range(1, 15)]
    assert judge(early_growth).rss_goal_met is True
    leak = [_minute(m, 100.0 if m <= 10 else 100.0 + 2 * (m - 10)) for m in range(1, 16)]
    verdict = judge(leak)
    assert verdict.rss_goal_met is False
    assert verdict.rss_growth["server"] is not None
    assert abs(verdict.rss_growth["server"] - 0.10) < 1e-9
    assert judge(clean_short := [_minute(1, 100.0)]).rss_goal_met is None, clean_short


def test_children_and_their_sum_are_found_in_proc() -> None:
    """The soak's "robot-core workers": this test's own child processes, found by their parent
    pid and summed; a process with no children has none (the control)."""
    import os
    import subprocess
    import sys

    from hexapod.soak.procstats import children, sample, sample_all

    # Each child says when it is up: sampled while the interpreter is still starting, the two
    # differ (5.0 MB for both against 3.6 MB for the first, once in a full-suite run).
    code = "import time; print('up', flush=True); time.sleep(30)"
    kids = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE) for _ in "ab"]
    try:
        for k in kids:
            assert k.stdout is not None and k.stdout.readline() == b"up\n"
        found = children(os.getpid())
        assert {k.pid for k in kids} <= set(found)
        total = sample_all([k.pid for k in kids])
        assert total is not None
        assert total.rss_bytes > 1.5 * sample(kids[0].pid).rss_bytes  # two alike: ≈ twice one
        assert total.threads >= 2 and total.open_fds >= 6
        assert children(kids[0].pid) == []
    finally:
        for k in kids:
            k.kill()
            k.wait()
            if k.stdout is not None:
                k.stdout.close()
    assert sample_all([k.pid for k in kids]) is None
