"""Reading recordings back: the bus messages (for replay), the truth trail (for metrics).

A finished file is read through its summary; a file whose writer was killed (no footer) is
read record by record up to the chunk that was being written when it died.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
from mcap.exceptions import McapError
from mcap.records import Channel
from mcap.records import Message as McapMessage
from mcap.stream_reader import StreamReader

from hexapod.recording import topics
from hexapod.recording.in_process import RUN_GAP_NS
from robot_core.messages import Message, RobotState
from robot_core.rotations import tilt_rad

log = logging.getLogger(__name__)


def iter_records(path: Path, wanted: set[str] | None = None) -> Iterator[tuple[str, McapMessage]]:
    """(topic, message) of every readable message in file order; stops quietly at a truncated
    chunk (the file of a killed writer)."""
    channels: dict[int, Channel] = {}
    with open(path, "rb") as f:
        reader = StreamReader(f, skip_magic=False)
        try:
            for record in reader.records:
                if isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, McapMessage):
                    channel = channels.get(record.channel_id)
                    if channel is not None and (wanted is None or channel.topic in wanted):
                        yield channel.topic, record
        except (McapError, EOFError, ValueError) as exc:
            log.info("%s ends in an unfinished chunk (%s): read up to it", path, exc)


@dataclass(frozen=True)
class Recording:
    """The bus messages of a recording, in log-time order, with their log times (ns)."""

    path: Path
    times_ns: tuple[int, ...]
    messages: tuple[Message, ...]
    robot_id: str

    @property
    def start_ns(self) -> int:
        return self.times_ns[0]

    @property
    def duration_s(self) -> float:
        return (self.times_ns[-1] - self.times_ns[0]) / 1e9


def load_recording(path: Path) -> Recording:
    """Every ``/bus/...`` message of ``path``; ValueError when it holds no robot state."""
    decoders = {topic: msgspec.json.Decoder(kind) for topic, kind in topics.BUS_TYPES.items()}
    items: list[tuple[int, int, Message]] = []
    for n, (topic, record) in enumerate(iter_records(path, set(decoders))):
        try:
            items.append((record.log_time, n, decoders[topic].decode(record.data)))
        except msgspec.DecodeError as exc:
            raise ValueError(f"{path}: bad {topic} message: {exc}") from exc
    items.sort(key=lambda item: (item[0], item[1]))
    states = [m for _, _, m in items if isinstance(m, RobotState)]
    if not states:
        raise ValueError(f"{path} holds no robot state (/bus/state): not a hexapod recording")
    return Recording(
        path,
        tuple(t for t, _, _ in items),
        tuple(m for _, _, m in items),
        states[0].robot_id,
    )


def truth_trail(path: Path, run: int | None = None) -> dict[str, np.ndarray]:
    """The simulator's truth per recorded state: arrays ``t_s`` and ``x_m`` … ``yaw_rad``
    (from ``/truth/state``), plus ``fallen`` and the set of ``collisions``.

    A scenario's file holds its own run(s) first, then each control run, every further run
    starting :data:`~hexapod.recording.in_process.RUN_GAP_NS` after the last: ``run=k`` keeps
    the k-th of them (0: the scenario's own first run); ``None`` keeps the whole file."""
    rows: list[dict[str, Any]] = []
    times: list[int] = []
    index, last_ns = 0, None
    for _, record in iter_records(path, {topics.TRUTH}):
        if last_ns is not None and record.log_time - last_ns >= RUN_GAP_NS // 2:
            index += 1
        last_ns = record.log_time
        if run is None or index == run:
            rows.append(json.loads(record.data))
            times.append(record.log_time)
        elif index > run:
            break
    keys = ("x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad")
    out = {k: np.array([r[k] for r in rows], dtype=float) for k in keys}
    out["t_s"] = (np.array(times, dtype=float) - (times[0] if times else 0)) / 1e9
    out["fallen"] = np.array([r["fallen"] for r in rows], dtype=bool)
    return out


def trail_metrics(trail: dict[str, np.ndarray]) -> dict[str, float]:
    """What the scenarios score on the truth trail, recomputed from a recording."""
    xy = np.stack([trail["x_m"], trail["y_m"]], axis=1)
    if len(xy) == 0:
        raise ValueError("the recording has no truth trail (/truth/state)")
    yaw = np.unwrap(trail["yaw_rad"])
    tilt = np.degrees(tilt_rad(trail["roll_rad"], trail["pitch_rad"]))
    return {
        "walked_length_m": float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))),
        "position_drift_m": float(np.linalg.norm(xy[-1] - xy[0])),
        "turned_deg": math.degrees(float(yaw[-1] - yaw[0])),
        "max_tilt_deg": float(tilt.max()),
        "final_x_m": float(xy[-1, 0]),
        "final_y_m": float(xy[-1, 1]),
        "sim_seconds": float(trail["t_s"][-1]),
        "fallen": float(trail["fallen"].any()),
    }


def stored_scenario_result(path: Path) -> dict[str, Any] | None:
    """The scenario's JSON result stored in the file (``hexapod scenario --record``), if any."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        for metadata in make_reader(f).iter_metadata():
            if metadata.name == "scenario":
                result: dict[str, Any] = json.loads(metadata.metadata["result"])
                return result
    return None
