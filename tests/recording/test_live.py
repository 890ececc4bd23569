"""``--foxglove``: the recorder's channels served live over the Foxglove WebSocket protocol."""

from __future__ import annotations

import asyncio
import json

import pytest
import websockets

from hexapod.recording import topics
from hexapod.recording.recorder import LiveServer, Recorder
from robot_core.config import RobotConfig
from robot_core.messages import Event


async def _advertised(port: int, wanted: set[str], timeout_s: float = 10.0) -> set[str]:
    """Topics the server advertises to a client speaking ``foxglove.sdk.v1``."""
    seen: set[str] = set()
    async with websockets.connect(
        f"ws://127.0.0.1:{port}",
        subprotocols=["foxglove.sdk.v1"],  # type: ignore[list-item]
    ) as ws:
        async with asyncio.timeout(timeout_s):
            while not wanted <= seen:
                frame = await ws.recv()
                if isinstance(frame, str):
                    message = json.loads(frame)
                    if message.get("op") == "advertise":
                        seen |= {ch["topic"] for ch in message["channels"]}
    return seen


def test_live_server_advertises_the_recording_channels() -> None:
    with Recorder(RobotConfig(), live=LiveServer(port=0)) as recorder:
        port = recorder.live_port
        assert port is not None and port > 0
        recorder.record(Event(robot_id="hexapod", kind="mode", text="mode 1"), 1)
        wanted = {topics.TF, topics.DEPTH, topics.OCCUPANCY, topics.EVENTS, topics.FEET}
        seen = asyncio.run(_advertised(port, wanted))
    assert wanted <= seen


def test_live_server_is_loopback_by_default() -> None:
    assert LiveServer().host == "127.0.0.1"
    with pytest.raises(ValueError, match="a file, a live server"):
        Recorder(RobotConfig(), path=None, live=None)
