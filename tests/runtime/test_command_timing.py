"""Command timings: what the loop stamps, the JSON-lines file, the latency bench's breakdown."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pytest

from hexapod.benchmarks.latency import TeleopSample, breakdown
from robot_core.messages import ModeCommand, TeleopCommand
from robot_core.runtime.command_timing import CommandTiming, read_timings, write_timings
from robot_core.runtime.loop import ControlLoop
from tests.runtime.test_loop import StubCore


def test_the_loop_stamps_arrival_tick_start_and_end() -> None:
    core = StubCore(period_s=0.02)
    loop = ControlLoop(core, realtime=True)  # type: ignore[arg-type]
    stop = threading.Event()
    thread = threading.Thread(target=loop.run, args=(stop,))
    thread.start()
    try:
        before = time.time()
        loop.submit(TeleopCommand(forward_m_s=0.1, seq=41))
        loop.submit(ModeCommand(mode=2, seq=42))
        deadline = time.monotonic() + 5
        while len(loop.command_timings) < 2 and time.monotonic() < deadline:
            time.sleep(0.002)
    finally:
        stop.set()
        thread.join(5)
    teleop, mode = loop.command_timings
    assert (teleop.command, teleop.seq, mode.command, mode.seq) == (
        "TeleopCommand", 41, "ModeCommand", 42,
    )  # fmt: skip
    for t in (teleop, mode):
        assert before <= t.received_wall_s <= t.tick_started_wall_s
        assert t.tick_started_wall_s <= t.targets_sent_wall_s <= t.tick_done_wall_s
        assert t.state_seq == -1  # the stub's tick returns no state


def test_timings_round_trip_and_a_bad_line_is_named(tmp_path: Path) -> None:
    timing = CommandTiming("TeleopCommand", 7, 1.0, 1.01, 1.015, 1.02, 3)
    path = tmp_path / "t.jsonl"
    assert write_timings(path, [timing, timing]) == 2
    assert read_timings(path) == [timing, timing]
    assert timing.wait_s == pytest.approx(0.01) and timing.tick_s == pytest.approx(0.01)
    assert timing.to_targets_s == pytest.approx(0.005)
    assert timing.hardware_step_s == pytest.approx(0.005)
    path.write_text(path.read_text() + '{"seq": 1}\n')
    with pytest.raises(ValueError, match=r"t.jsonl:3: not a command timing"):
        read_timings(path)


def test_breakdown_joins_by_seq_and_splits_the_time() -> None:
    samples = [
        TeleopSample(sent_wall_s=10.0, command_seq=5, changed_wall_s=10.040, changed_state_seq=8),
        TeleopSample(sent_wall_s=20.0, command_seq=6, changed_wall_s=20.060, changed_state_seq=9),
        TeleopSample(sent_wall_s=30.0, command_seq=99, changed_wall_s=30.1, changed_state_seq=1),
    ]
    timings = [
        CommandTiming("TeleopCommand", 5, 10.010, 10.020, 10.022, 10.035, 8),
        CommandTiming("TeleopCommand", 6, 20.005, 20.030, 20.033, 20.045, 8),  # a tick later
        CommandTiming("ModeCommand", 99, 30.0, 30.0, 30.0, 30.0, 1),  # not a teleop: not joined
    ]
    out = breakdown(samples, timings)
    assert out["joined"] == 2
    assert out["changed_in_the_applying_tick"] == 1 and out["changed_ticks_later_max"] == 1
    assert out["to_robot_core"]["max_ms"] == pytest.approx(10.0)
    assert out["wait_for_tick"]["max_ms"] == pytest.approx(25.0)
    assert out["tick"]["median_ms"] == pytest.approx(15.0)
    assert out["tick_to_targets_sent"]["max_ms"] == pytest.approx(3.0)
    assert out["hardware_step"]["max_ms"] == pytest.approx(13.0)
    assert out["rest_to_targets_sent"]["max_ms"] == pytest.approx(33.0)
    assert out["tick_end_to_changed_state_published"]["max_ms"] == pytest.approx(15.0)
