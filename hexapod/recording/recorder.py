"""The recorder: bus messages in, Foxglove channels out — to MCAP files and/or a live server.

:class:`Recorder` is fed the messages robot-core publishes (``RobotState``, ``Event``,
``MapUpdate``, ``NavStatus``, ``DepthPreview``, ``SceneInfo``) with the log time each gets.
It does not care where they come from: :mod:`hexapod.recording.bus_source` subscribes to
them over Zenoh (a demo, ``hexapod core``, a real robot), :mod:`hexapod.recording.in_process`
builds them from a scenario's RobotCore. Its channels live in one Foxglove ``Context``, so
an MCAP writer and the live WebSocket server (``--foxglove``) see the same data.

Files: chunked MCAP (zstd), the URDF attached and on ``/robot_description``; cut into
``NAME-001.mcap``, ``NAME-002.mcap``, … by size or log time. :meth:`Recorder.close` finishes
the file (footer, summary); call it in ``finally``.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import foxglove
from foxglove import Channel, Context
from foxglove.channels import (
    CameraCalibrationChannel,
    FrameTransformsChannel,
    GridChannel,
    JointStatesChannel,
    LogChannel,
    PointCloudChannel,
    PoseInFrameChannel,
    RawImageChannel,
    SceneUpdateChannel,
)
from foxglove.mcap import MCAPCompression, MCAPWriteOptions, MCAPWriter
from foxglove.messages import Log, LogLevel

from hexapod.recording import convert, topics
from hexapod.recording.settings import RecordingSettings
from robot_core.config import RobotConfig
from robot_core.messages import (
    DepthPreview,
    Event,
    MapUpdate,
    Message,
    NavStatus,
    RobotState,
    SceneInfo,
)

log = logging.getLogger(__name__)

_COMPRESSION = {"zstd": MCAPCompression.Zstd, "lz4": MCAPCompression.Lz4, "none": None}
_SIZE_CHECK_EVERY = 200
DESCRIPTION_EVERY_NS = 10_000_000_000
"""With a live server, the URDF goes out again every 10 s."""


@dataclass(frozen=True)
class LiveServer:
    """Where the Foxglove WebSocket server listens (loopback unless asked otherwise)."""

    port: int = 8765
    host: str = "127.0.0.1"


def split_path(path: Path, index: int) -> Path:
    """The ``index``-th file of a recording: ``run.mcap``, ``run-001.mcap``, ``run-002.mcap``."""
    return path if index == 0 else path.with_name(f"{path.stem}-{index:03d}{path.suffix}")


class Recorder:
    def __init__(
        self,
        config: RobotConfig,
        path: Path | None = None,
        settings: RecordingSettings | None = None,
        live: LiveServer | None = None,
        urdf: str | None = None,
        metadata: dict[str, str] | None = None,
    ) -> None:
        if path is None and live is None:
            raise ValueError("a recorder needs a file, a live server, or both")
        self.config = config
        self.settings = settings or RecordingSettings()
        self.path = path
        self.urdf = urdf
        self.metadata = {"robot_id": config.robot_id, **(metadata or {})}
        self.files: list[Path] = []
        self.counts: dict[str, int] = {}
        self._lock = threading.Lock()
        self.context = Context()
        ctx = self.context
        self._tf = FrameTransformsChannel(topics.TF, context=ctx)
        self._joints = JointStatesChannel(topics.JOINTS, context=ctx)
        self._occupancy = GridChannel(topics.OCCUPANCY, context=ctx)
        self._planning = GridChannel(topics.PLANNING, context=ctx)
        self._depth = RawImageChannel(topics.DEPTH, context=ctx)
        self._calibration = CameraCalibrationChannel(topics.CALIBRATION, context=ctx)
        self._cloud = PointCloudChannel(topics.CLOUD, context=ctx)
        self._nav_scene = SceneUpdateChannel(topics.NAV_SCENE, context=ctx)
        self._world_scene = SceneUpdateChannel(topics.WORLD_SCENE, context=ctx)
        self._events = LogChannel(topics.EVENTS, context=ctx)
        self._truth_pose = PoseInFrameChannel(topics.TRUTH_POSE, context=ctx)
        self._feet = Channel(topics.FEET, schema=topics.FEET_SCHEMA, context=ctx)
        self._mode = Channel(topics.MODE, schema=topics.MODE_SCHEMA, context=ctx)
        self._nav = Channel(topics.NAV_STATUS, schema=topics.NAV_SCHEMA, context=ctx)
        self._truth = Channel(topics.TRUTH, schema=topics.TRUTH_SCHEMA, context=ctx)
        self._description = Channel(
            topics.ROBOT_DESCRIPTION, schema=topics.DESCRIPTION_SCHEMA, context=ctx
        )
        self._bus = {
            kind: Channel(topic, schema=topics.bus_schema(kind), context=ctx)
            for kind, topic in topics.BUS.items()
        }
        self._description_at_ns = -(10**18)
        self._map_at_ns = -(10**18)
        self._cloud_at_ns = -(10**18)
        self._scene: SceneInfo | None = None
        self._map: MapUpdate | None = None
        self._file_index = 0
        self._file_started_ns: int | None = None
        self._since_size_check = 0
        self._writer: MCAPWriter | None = None
        self._server: Any = None
        self.closed = False
        if path is not None:
            self._open_file(time.time_ns())
        if live is not None:
            self._server = foxglove.start_server(
                name=f"hexapod {config.robot_id}", host=live.host, port=live.port, context=ctx
            )
            log.info("Foxglove server on ws://%s:%d  (%s)", live.host, self._server.port,
                     self._server.app_url())  # fmt: skip

    # --- files ----------------------------------------------------------------------------

    @property
    def live_port(self) -> int | None:
        return int(self._server.port) if self._server is not None else None

    def _open_file(self, now_ns: int) -> None:
        assert self.path is not None
        target = split_path(self.path, self._file_index)
        options = MCAPWriteOptions(
            compression=_COMPRESSION[self.settings.compression],
            compression_level=self.settings.compression_level,
            chunk_size=self.settings.chunk_size_kb * 1024,
        )
        self._writer = foxglove.open_mcap(
            target, allow_overwrite=True, context=self.context, writer_options=options
        )
        self._writer.write_metadata(
            "hexapod", {**self.metadata, "file_index": str(self._file_index)}
        )
        if self.urdf is not None:
            data = self.urdf.encode()
            self._writer.attach(
                log_time=now_ns, create_time=now_ns, name=topics.URDF_ATTACHMENT,
                media_type=topics.URDF_MEDIA_TYPE, data=data,
            )  # fmt: skip
            self._description.log({"data": self.urdf}, log_time=now_ns)
        self._events.log(
            Log(timestamp=convert.timestamp(now_ns), level=LogLevel.Info, name="recorder",
                message=f"recording {target.name} ({self.metadata.get('source', '')})"),
            log_time=now_ns,
        )  # fmt: skip
        self._file_started_ns = None
        self.files.append(target)
        log.info("recording to %s", target)

    def _maybe_split(self, log_time_ns: int) -> None:
        if self._writer is None or self.path is None:
            return
        if self._file_started_ns is None:
            self._file_started_ns = log_time_ns
        self._since_size_check += 1
        too_long = log_time_ns - self._file_started_ns >= self.settings.split_minutes * 60e9
        too_big = False
        if self._since_size_check >= _SIZE_CHECK_EVERY:
            self._since_size_check = 0
            current = self.files[-1]
            too_big = (
                current.exists() and current.stat().st_size >= self.settings.split_size_mb * 1e6
            )
        if too_long or too_big:
            self._writer.close()
            self._file_index += 1
            self._open_file(log_time_ns)
            self._file_started_ns = log_time_ns

    # --- messages -------------------------------------------------------------------------

    def record(self, message: Message, log_time_ns: int) -> None:
        """Put one bus message on its channels, stamped ``log_time_ns``."""
        with self._lock:
            if self.closed:
                return
            self._maybe_split(log_time_ns)
            if (
                self._server is not None
                and self.urdf is not None
                and log_time_ns - self._description_at_ns >= DESCRIPTION_EVERY_NS
            ):
                # Live clients connect at any time and the server keeps no history.
                self._description_at_ns = log_time_ns
                self._description.log({"data": self.urdf}, log_time=log_time_ns)
            kind = type(message)
            bus = self._bus.get(kind)
            if bus is None:
                raise TypeError(f"the recorder takes bus messages, not {kind.__name__}")
            self.counts[kind.__name__] = self.counts.get(kind.__name__, 0) + 1
            if not isinstance(message, MapUpdate):  # maps: at map_hz, below
                bus.log(convert.bus_json(message), log_time=log_time_ns)
            if isinstance(message, RobotState):
                self._state(message, log_time_ns)
            elif isinstance(message, Event):
                self._events.log(convert.event_log(message, log_time_ns), log_time=log_time_ns)
            elif isinstance(message, MapUpdate):
                self._map_update(message, log_time_ns)
            elif isinstance(message, NavStatus):
                self._nav.log(convert.nav_json(message), log_time=log_time_ns)
                self._nav_scene.log(convert.nav_scene(message, log_time_ns), log_time=log_time_ns)
            elif isinstance(message, DepthPreview):
                self._depth_preview(message, log_time_ns)
            elif isinstance(message, SceneInfo):
                self._scene = message
                scene = convert.world_scene(message, self._map, log_time_ns)
                self._world_scene.log(scene, log_time=log_time_ns)

    def _state(self, state: RobotState, t: int) -> None:
        self._tf.log(convert.state_transforms(state, self.config, t), log_time=t)
        self._joints.log(convert.joint_states(state, t), log_time=t)
        self._feet.log(convert.feet_json(state), log_time=t)
        self._mode.log(convert.mode_json(state), log_time=t)
        truth = convert.truth_json(state)
        if truth is not None:
            self._truth.log(truth, log_time=t)
            pose = convert.truth_pose(state, t)
            if pose is not None:
                self._truth_pose.log(pose, log_time=t)

    def _map_update(self, update: MapUpdate, t: int) -> None:
        floor_changed = self._map is None or (
            self._map.floor_normal,
            self._map.floor_offset_m,
        ) != (update.floor_normal, update.floor_offset_m)
        self._map = update
        if t - self._map_at_ns >= 1e9 / self.settings.map_hz:
            self._map_at_ns = t
            self._bus[MapUpdate].log(convert.bus_json(update), log_time=t)
            occupancy, planning = convert.map_grids(update, t)
            self._occupancy.log(occupancy, log_time=t)
            self._planning.log(planning, log_time=t)
            if floor_changed:
                scene = convert.world_scene(self._scene, update, t)
                self._world_scene.log(scene, log_time=t)

    def _depth_preview(self, preview: DepthPreview, t: int) -> None:
        image, calibration, cloud = convert.depth_image(preview, self.config.perception.camera, t)
        self._depth.log(image, log_time=t)
        self._calibration.log(calibration, log_time=t)
        if t - self._cloud_at_ns >= 1e9 / self.settings.cloud_hz:
            self._cloud_at_ns = t
            self._cloud.log(cloud, log_time=t)

    def set_config(self, config: RobotConfig) -> None:
        """The robot's config from now on (geometry for the transforms, the camera model): a
        scenario may run a core with its own."""
        with self._lock:
            self.config = config

    def write_metadata(self, name: str, values: dict[str, str]) -> None:
        """A metadata record in the current file (e.g. the scenario's result)."""
        with self._lock:
            if self._writer is not None:
                self._writer.write_metadata(name, values)

    # --- end ------------------------------------------------------------------------------

    def close(self) -> None:
        """Finish the file (footer, summary) and stop the live server; idempotent."""
        with self._lock:
            if self.closed:
                return
            self.closed = True
            if self._writer is not None:
                self._writer.close()
                self._writer = None
            if self._server is not None:
                self._server.stop()
                self._server = None
        if self.files:
            log.info("recording finished: %s (%s)", ", ".join(map(str, self.files)),
                     ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items())))  # fmt: skip

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
