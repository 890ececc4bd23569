"""The console's side of replays: which robots are recordings played back, and their controls.

:class:`ReplayWatcher` follows every robot's ``ReplayStatus`` (``keys.replay_status_all``) and
sends ``ReplayCommand`` queries (``keys.cmd_replay``). A robot without a fresh status is not a
replay. The callback only decodes and stores.
"""

from __future__ import annotations

import logging
import threading
import time

import zenoh

from robot_core import codec, keys
from robot_core.bus.session import undeclare_all
from robot_core.messages import CommandReply, ReplayCommand, ReplayStatus

log = logging.getLogger(__name__)

#: A status older than this (s) means the replay is gone.
STATUS_FRESH_S = 2.0


class ReplayWatcher:
    def __init__(self, session: zenoh.Session) -> None:
        self._session = session
        self._lock = threading.Lock()
        self._status: dict[str, tuple[ReplayStatus, float]] = {}
        self._sub = session.declare_subscriber(keys.replay_status_all(), self._on_status)

    def _on_status(self, sample: zenoh.Sample) -> None:
        try:
            status = codec.decode(sample.payload.to_bytes(), ReplayStatus)
        except codec.DecodeError as exc:
            log.warning("dropped replay status on %s: %s", sample.key_expr, exc)
            return
        with self._lock:
            self._status[status.robot_id] = (status, time.monotonic())

    def status(self, robot_id: str) -> ReplayStatus | None:
        """The replay's latest status, or None when ``robot_id`` is not (or no more) a replay."""
        with self._lock:
            entry = self._status.get(robot_id)
        if entry is None or time.monotonic() - entry[1] > STATUS_FRESH_S:
            return None
        return entry[0]

    def command(
        self, robot_id: str, command: ReplayCommand, timeout_s: float
    ) -> CommandReply | None:
        """Send ``command`` and wait for the replay's answer; None when none came (blocks)."""
        replies = self._session.get(
            keys.cmd_replay(robot_id), payload=codec.encode(command), timeout=timeout_s
        )
        for reply in replies:
            if reply.ok is None:
                continue
            try:
                return codec.decode(reply.ok.payload.to_bytes(), CommandReply)
            except codec.DecodeError as exc:
                log.warning("undecodable replay reply from %s: %s", robot_id, exc)
        return None

    def close(self) -> None:
        undeclare_all([self._sub])
