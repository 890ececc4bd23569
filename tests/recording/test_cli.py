"""The recording options of the commands, and files finished when a worker fails."""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from hexapod import launcher
from hexapod.cli import build_parser
from hexapod.recording import __main__ as recording
from hexapod.recording.alongside import (
    check_recording_arguments,
    recorder_endpoints,
    run_core_recorded,
)
from robot_core.bus.session import Endpoints
from tests.processes import free_port


def _finished(path: Path) -> bool:
    with open(path, "rb") as f:
        return make_reader(f).get_summary() is not None


def test_record_options_on_demo_core_and_scenario() -> None:
    parser = build_parser()
    for argv in (["demo"], ["core"], ["scenario", "walk"]):
        args = parser.parse_args([*argv, "--record", "x.mcap", "--foxglove"])
        assert args.record == "x.mcap" and args.foxglove == 8765
    args = parser.parse_args(["demo", "--record", "run.mcap", "--zenoh-port", "7999"])
    command = launcher.recorder_command(args)
    assert command is not None
    assert command[1:5] == ["-m", "hexapod.recording", "--connect", "tcp/127.0.0.1:7999"]
    assert command[-2:] == ["--record", "run.mcap"]
    assert launcher.recorder_command(parser.parse_args(["demo"])) is None


def test_bad_record_paths_are_refused_with_the_reason(tmp_path: Path) -> None:
    def check(path: str) -> str | None:
        return check_recording_arguments(argparse.Namespace(record=path))

    assert check(str(tmp_path / "ok.mcap")) is None
    assert "needs a .mcap file name" in (check(str(tmp_path / "run.txt")) or "")
    assert "does not exist" in (check(str(tmp_path / "nope" / "run.mcap")) or "")


def test_recorder_connects_where_robot_core_listens() -> None:
    core = Endpoints(listen=("tcp/0.0.0.0:7447",))
    assert recorder_endpoints(core).connect == ("tcp/127.0.0.1:7447",)
    router = Endpoints(connect=("tcp/10.0.0.2:7447",))
    assert recorder_endpoints(router).connect == ("tcp/10.0.0.2:7447",)


def test_an_exception_in_robot_core_still_finishes_the_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from robot_core.bus import node

    path = tmp_path / "crash.mcap"

    def crashing_loop(_args: argparse.Namespace) -> int:
        deadline = time.monotonic() + 20
        while not path.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        raise RuntimeError("the control loop failed")

    monkeypatch.setattr(node, "run", crashing_loop)
    args = build_parser().parse_args(
        ["core", "--record", str(path), "--listen", f"tcp/127.0.0.1:{free_port()}"]
    )
    with pytest.raises(RuntimeError, match="control loop failed"):
        run_core_recorded(args)
    assert _finished(path)


def test_a_failing_recorder_stops_and_finishes_the_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The writer thread fails on the first message: the recorder ends with status 1 and the
    file is finished."""
    from robot_core import codec, keys
    from robot_core.bus.session import open_session
    from robot_core.messages import Event

    def failing_record(self: object, message: object, log_time_ns: int) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr("hexapod.recording.recorder.Recorder.record", failing_record)
    port = free_port()
    path = tmp_path / "fail.mcap"
    args = argparse.ArgumentParser()
    recording.add_arguments(args)
    parsed = args.parse_args(["--record", str(path), "--listen", f"tcp/127.0.0.1:{port}"])
    stop = threading.Event()
    codes: list[int] = []
    thread = threading.Thread(target=lambda: codes.append(recording.run(parsed, stop)))
    thread.start()
    session = open_session(Endpoints(connect=(f"tcp/127.0.0.1:{port}",)))
    try:
        deadline = time.monotonic() + 20
        while thread.is_alive() and time.monotonic() < deadline:
            event = Event(robot_id="hexapod", kind="mode", text="x")
            session.put(keys.events("hexapod"), codec.encode(event))
            thread.join(0.1)
    finally:
        stop.set()
        thread.join(10)
        session.close()
    assert codes == [1]
    assert _finished(path)
