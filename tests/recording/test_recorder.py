"""The recorder's conversions, file splitting and the replay timeline (no processes)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from hexapod.recording import convert, topics
from hexapod.recording.readback import load_recording
from hexapod.recording.recorder import Recorder, split_path
from hexapod.recording.settings import RecordingSettings
from hexapod.recording.timeline import Timeline
from robot_core.config import RobotConfig
from robot_core.errors import ConfigError
from robot_core.mapping import OCCUPANCY_GRID, PLANNING_GRID, CellState
from robot_core.messages import ArrayBlob, DepthPreview, MapUpdate, ModeCommand, RobotState
from robot_core.perception.cloud import depth_to_points
from tests.recording.conftest import record_walk

CONFIG = RobotConfig()


def _decoded(message: object) -> object:
    """A Foxglove message object (write-only) decoded back through its protobuf schema."""
    from mcap.records import Schema

    schema = message.get_schema()  # type: ignore[attr-defined]
    record = Schema(id=1, name=schema.name, encoding=schema.encoding, data=bytes(schema.data))
    decoder = DecoderFactory().decoder_for("protobuf", record)
    assert decoder is not None
    return decoder(message.encode())  # type: ignore[attr-defined]


def test_grid_cells_land_where_the_map_says() -> None:
    occupancy = np.full(OCCUPANCY_GRID.shape, CellState.UNKNOWN, dtype=np.uint8)
    occupancy[250, 120] = CellState.OCCUPIED  # ix = 250 (x), iy = 120 (y)
    update = MapUpdate(
        robot_id="r", version=1, occupancy=ArrayBlob.from_array(occupancy, compress=True),
        occupancy_resolution_m=OCCUPANCY_GRID.resolution_m,
        planning=ArrayBlob.from_array(np.zeros(PLANNING_GRID.shape, np.uint8)),
        planning_resolution_m=PLANNING_GRID.resolution_m,
    )  # fmt: skip
    grid, planning = (_decoded(g) for g in convert.map_grids(update, 0))
    data = np.frombuffer(grid.data, np.uint8).reshape(400, 400)  # rows = y
    row, col = np.argwhere(data == CellState.OCCUPIED)[0]
    x = grid.pose.position.x + (col + 0.5) * grid.cell_size.x
    y = grid.pose.position.y + (row + 0.5) * grid.cell_size.y
    np.testing.assert_allclose((x, y), OCCUPANCY_GRID.cell_to_world(np.array([[250, 120]]))[0])
    assert planning.column_count == 200 and planning.cell_size.x == pytest.approx(0.1)


def _preview(depth_m: np.ndarray) -> DepthPreview:
    cam = CONFIG.perception.camera
    lo, hi = cam.min_range_m, cam.max_range_m
    codes = np.where(depth_m > 0, 1 + np.round(254 * (depth_m - lo) / (hi - lo)), 0)
    return DepthPreview(robot_id="r", image=ArrayBlob.from_array(codes.astype(np.uint8)),
                        min_range_m=lo, max_range_m=hi)  # fmt: skip


def test_depth_image_calibration_and_cloud_agree() -> None:
    cam = CONFIG.perception.camera
    depth = np.linspace(0.9, 3.4, 60 * 80, dtype=np.float32).reshape(60, 80)
    depth[0, :10] = 0.0  # no return
    image, calibration, cloud = (_decoded(m) for m in convert.depth_image(_preview(depth), cam, 5))
    assert (image.encoding, image.width, image.height, image.step) == ("32FC1", 80, 60, 320)
    back = np.frombuffer(image.data, "<f4").reshape(60, 80)
    step = (cam.max_range_m - cam.min_range_m) / 254
    assert np.abs(back - depth).max() <= step / 2 + 1e-6
    assert (back[0, :10] == 0).all()
    fx, cx = calibration.K[0], calibration.K[2]
    assert fx == pytest.approx(cam.intrinsics.fx_px / 4) and cx == pytest.approx(40.0)
    points = np.frombuffer(cloud.data, "<f4").reshape(-1, 3)
    k = convert.preview_intrinsics(cam, 60, 80)
    expected = depth_to_points(back, k, decimation=convert.CLOUD_DECIMATION)
    np.testing.assert_allclose(points, expected, atol=1e-5)


def test_bus_json_rounds_floats_and_decodes_back() -> None:
    import msgspec

    message = ModeCommand(mode=3, stamp_s=1.23456789123)
    back = msgspec.json.decode(convert.bus_json(message), type=ModeCommand)
    assert back.mode == 3 and back.stamp_s == 1.234567  # cut, not rounded


def test_recorder_needs_a_sink_and_takes_only_bus_messages(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="file, a live server"):
        Recorder(CONFIG)
    with Recorder(CONFIG, tmp_path / "x.mcap") as recorder, pytest.raises(TypeError):
        recorder.record(ModeCommand(mode=1), 0)  # type: ignore[arg-type]


def test_settings_are_validated() -> None:
    with pytest.raises(ConfigError, match="compression"):
        RecordingSettings(compression="gzip")
    with pytest.raises(ConfigError, match="chunk_size_kb"):
        RecordingSettings(chunk_size_kb=1)


def test_long_runs_split_into_finished_files(tmp_path: Path) -> None:
    base = tmp_path / "long.mcap"
    settings = RecordingSettings(split_minutes=1.0 / 60.0)  # a new file every second
    recorder = Recorder(CONFIG, base, settings, urdf="<robot name='r'/>")
    recording = load_recording(record_walk(tmp_path / "source.mcap", seconds=3.0))
    with recorder:
        for t, message in zip(recording.times_ns, recording.messages, strict=True):
            recorder.record(message, t)
    assert recorder.files[:2] == [base, split_path(base, 1)]
    assert len(recorder.files) >= 3
    total = 0
    for path in recorder.files:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            assert summary is not None, f"{path} not finished"
            assert [a.name for a in summary.attachment_indexes] == [topics.URDF_ATTACHMENT]
            total += sum(1 for _ in reader.iter_messages(topics=[topics.BUS[RobotState]]))
    assert total == sum(isinstance(m, RobotState) for m in recording.messages)


def test_feet_mode_and_truth_channels(walk_recording: Path) -> None:
    with open(walk_recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        feet = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=[topics.FEET])]
        mode = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=[topics.MODE])]
        joints = next(d for *_, d in reader.iter_decoded_messages(topics=[topics.JOINTS]))
    assert len(feet[-1]["fsr_voltage_v"]) == 6 and len(feet[-1]["moving_state"]) == 6
    assert any(not all(f["contact"]) for f in feet), "a walk lifts feet"
    assert mode[-1]["button"] == "L6" and mode[-1]["title"] == "Normal walking"
    assert [j.name for j in joints.joints][:3] == ["RF_coxa", "RF_femur", "RF_tibia"]


def test_timeline_plays_pauses_seeks_and_loops() -> None:
    t = Timeline(10.0, speed=2.0)
    step = t.advance(1.0)
    assert (step.start_s, step.end_s, t.position_s) == (0.0, 2.0, 2.0)
    t.pause()
    assert t.advance(1.0).end_s == 2.0
    assert t.seek(20.0) == 10.0 and t.seek(-1.0) == 0.0
    t.play()
    t.seek(9.0)
    end = t.advance(1.0)
    assert end.end_s == 10.0 and not t.playing  # stops at the end without loop
    looping = Timeline(10.0, loop=True)
    looping.seek(9.5)
    wrapped = looping.advance(1.0)
    assert wrapped.wrapped and looping.position_s == pytest.approx(0.5)
    with pytest.raises(ValueError, match="speed"):
        t.set_speed(0.0)
    with pytest.raises(ValueError, match="duration"):
        Timeline(float("nan"))
