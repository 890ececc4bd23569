"""``hexapod core --record``: real robot-core processes recorded over the bus, read back with
the mcap reader — channels and schemas, rates, transforms, SIGTERM and SIGKILL survival."""

from __future__ import annotations

import json
import signal
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from hexapod.recording import topics
from hexapod.recording.frames import link_frames
from hexapod.recording.readback import iter_records, load_recording
from robot_core.messages import DepthPreview, Event, RobotState
from tests.processes import free_port, spawn, wait_for

pytestmark = pytest.mark.processes

RUN_S = 8.0

FOXGLOVE_SCHEMAS = {
    topics.TF: "foxglove.FrameTransforms",
    topics.JOINTS: "foxglove.JointStates",
    topics.OCCUPANCY: "foxglove.Grid",
    topics.PLANNING: "foxglove.Grid",
    topics.DEPTH: "foxglove.RawImage",
    topics.CALIBRATION: "foxglove.CameraCalibration",
    topics.CLOUD: "foxglove.PointCloud",
    topics.NAV_SCENE: "foxglove.SceneUpdate",
    topics.WORLD_SCENE: "foxglove.SceneUpdate",
    topics.EVENTS: "foxglove.Log",
    topics.TRUTH_POSE: "foxglove.PoseInFrame",
}
JSON_SCHEMAS = {
    topics.FEET: "hexapod.Feet",
    topics.MODE: "hexapod.Mode",
    topics.NAV_STATUS: "hexapod.NavStatus",
    topics.TRUTH: "hexapod.Truth",
    topics.ROBOT_DESCRIPTION: "std_msgs/String",
    **{topic: f"hexapod.bus.{kind.__name__}" for kind, topic in topics.BUS.items()},
}


def _record(tmp: Path, name: str, sig: int, run_s: float = RUN_S) -> tuple[Path, int, int]:
    """Run ``hexapod core --record`` until ``run_s`` s of state were recorded, then ``sig``."""
    out = tmp / f"{name}.mcap"
    proc = spawn(
        name,
        ["-m", "hexapod", "core", "--listen", f"tcp/127.0.0.1:{free_port()}", "--record",
         str(out), "--scene", "room"],
        tmp,
    )  # fmt: skip
    try:
        wait_for(lambda: "recording to" in proc.log() or not proc.alive(), 60, "the recorder")
        assert proc.alive(), proc.log()
        # Recording starts once the first state arrives; then let it run.
        wait_for(lambda: "robot-core hexapod running" in proc.log(), 60, "robot-core to run")
        time.sleep(run_s)  # the run's length is the point here, not a wait for a condition
        signalled_ns = time.time_ns()
        code = proc.stop(sig, timeout_s=20)
    except BaseException:
        print(proc.log())
        proc.stop(signal.SIGKILL)
        raise
    return out, code, signalled_ns


@pytest.fixture(scope="module")
def terminated(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, int, str]]:
    tmp = tmp_path_factory.mktemp("rec")
    out, code, _ = _record(tmp, "term", signal.SIGTERM)
    yield out, code, "\n".join(p.read_text() for p in tmp.glob("term-*.log"))


def test_sigterm_finishes_the_file(terminated: tuple[Path, int, str]) -> None:
    path, code, log = terminated
    assert code == 0, log
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None, "no summary: the file was not finished"
    assert summary.statistics is not None and summary.statistics.message_count > 300
    assert [a.name for a in summary.attachment_indexes] == [topics.URDF_ATTACHMENT]


def test_channels_and_schemas(terminated: tuple[Path, int, str]) -> None:
    path, _, _ = terminated
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    found = {
        ch.topic: (ch.message_encoding, summary.schemas[ch.schema_id].encoding,
                   summary.schemas[ch.schema_id].name)
        for ch in summary.channels.values()
    }  # fmt: skip
    for topic, name in FOXGLOVE_SCHEMAS.items():
        assert found.get(topic) == ("protobuf", "protobuf", name), topic
    for topic, name in JSON_SCHEMAS.items():
        if topic == topics.BUS[Event] and topic not in found:
            continue  # a channel appears with its first message: this run had no event
        assert found.get(topic) == ("json", "jsonschema", name), topic
    counts = summary.statistics.channel_message_counts  # type: ignore[union-attr]
    by_topic = {summary.channels[cid].topic: n for cid, n in counts.items()}
    for topic in (topics.TF, topics.DEPTH, topics.OCCUPANCY, topics.CLOUD, topics.TRUTH):
        assert by_topic.get(topic, 0) > 0, f"nothing on {topic}"


def _rate_hz(times_s: list[float]) -> float:
    assert len(times_s) > 10, f"only {len(times_s)} messages"
    return (len(times_s) - 1) / (times_s[-1] - times_s[0])


def _bus_stamps(path: Path, kind: type) -> list[float]:
    """The robot-core stamps (simulation time) of the recorded ``kind`` messages."""
    return [m.stamp_s for m in load_recording(path).messages if isinstance(m, kind)]


def test_counts_match_the_rates(terminated: tuple[Path, int, str]) -> None:
    """Rates in robot-core's own clock (simulation time): on a loaded machine the real-time
    loop skips deadlines (its log says how many), and the recording must still hold every
    state it published — 40 Hz of simulation time with no tick missing — and every depth
    frame (10 Hz)."""
    path, _, _ = terminated
    recording = load_recording(path)
    states = [m for m in recording.messages if isinstance(m, RobotState)]
    ticks = [s.tick for s in states]
    assert ticks == list(range(ticks[0], ticks[0] + len(ticks))), "a state is missing"
    state_hz = _rate_hz([s.stamp_s for s in states])
    assert abs(state_hz - 40.0) <= 0.05 * 40.0, f"state at {state_hz:.2f} Hz"
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    counts = {
        summary.channels[cid].topic: n
        for cid, n in summary.statistics.channel_message_counts.items()
    }
    assert counts[topics.TF] == counts[topics.JOINTS] == counts[topics.BUS[RobotState]]
    depth_hz = _rate_hz(_bus_stamps(path, DepthPreview))
    assert abs(depth_hz - 10.0) <= 0.1 * 10.0, f"depth at {depth_hz:.2f} Hz"
    assert counts[topics.DEPTH] == counts[topics.BUS[DepthPreview]]
    wall_s = (recording.times_ns[-1] - recording.times_ns[0]) / 1e9  # the map limit's clock
    assert counts[topics.OCCUPANCY] <= wall_s * 1.0 + 2, "maps above the 1 Hz setting"
    wall_hz = _rate_hz(
        [
            t / 1e9
            for t, m in zip(recording.times_ns, recording.messages, strict=True)
            if isinstance(m, RobotState)
        ]
    )
    print(f"state: {state_hz:.2f} Hz simulation time, {wall_hz:.2f} Hz wall clock")


def test_transforms_for_every_link(terminated: tuple[Path, int, str]) -> None:
    path, _, _ = terminated
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for n, (_, _, _, decoded) in enumerate(reader.iter_decoded_messages(topics=[topics.TF])):
            children = {t.child_frame_id: t.parent_frame_id for t in decoded.transforms}
            if n == 50:
                break
    assert set(link_frames()) <= set(children), set(link_frames()) - set(children)
    assert children["odom"] == "world" and children["body"] == "odom"
    assert children["RF_femur"] == "RF_coxa" and children["LR_foot"] == "LR_tibia"
    assert len(link_frames()) == 1 + 6 * 4


def test_sigkill_loses_at_most_the_last_chunk(tmp_path: Path) -> None:
    path, code, killed_ns = _record(tmp_path, "kill", signal.SIGKILL, run_s=5.0)
    assert code == -signal.SIGKILL
    # No footer and an unfinished chunk: the seeking reader gives up on the file …
    with pytest.raises((McapError, EOFError, ValueError)), open(path, "rb") as f:
        for _ in make_reader(f).iter_messages():
            pass
    # … but every chunk before the one being written reads, without a gap: what is lost is
    # the last chunk's worth (256 kB uncompressed ≈ 0.5 s at 40 Hz; more on a slow machine).
    recording = load_recording(path)
    states = [m for m in recording.messages if isinstance(m, RobotState)]
    ticks = [s.tick for s in states]
    assert ticks == list(range(ticks[0], ticks[0] + len(ticks))), "a readable state is missing"
    assert recording.duration_s >= 2.0, f"only {recording.duration_s:.2f} s readable"
    lost_s = (killed_ns - recording.times_ns[-1]) / 1e9
    assert lost_s <= 3.0, f"the last {lost_s:.2f} s before the kill are lost"
    counts = Counter(topic for topic, _ in iter_records(path))
    assert abs(counts[topics.TF] - len(states)) <= 1
    json.loads(next(r for _, r in iter_records(path, {topics.TRUTH})).data)
    print(f"SIGKILL: {recording.duration_s:.2f} s readable, {lost_s:.2f} s lost")
