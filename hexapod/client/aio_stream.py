"""The async twin's WebSocket stream and control lease (see :mod:`hexapod.client.aio`).

Frames are decoded by :func:`hexapod.client.stream.decode_frame`, the lease's requests are
the plans of :mod:`hexapod.client.lease`: only the waiting differs from the sync ones.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from collections.abc import AsyncIterator
from types import TracebackType
from typing import TYPE_CHECKING, Any

from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed

from hexapod.client.errors import ClientError, Timeout, Unreachable
from hexapod.client.lease import HEARTBEAT_PERIOD_S, heartbeat_plan, release_plan, take_plan
from hexapod.client.stream import Frame, StateFrame, decode_frame

if TYPE_CHECKING:
    from hexapod.client.aio import AsyncRobot

__all__ = ["AsyncEventStream", "AsyncLease"]

log = logging.getLogger(__name__)


class AsyncEventStream:
    """``async with robot.events() as frames: async for frame in frames: ...``; ``timeout_s``:
    the longest wait for one frame (:class:`Timeout` after it from :meth:`next`)."""

    def __init__(self, ws_url: str, headers: dict[str, str], timeout_s: float = 10.0) -> None:
        self.url = ws_url
        self.headers = headers
        self.timeout_s = timeout_s
        self._ws: ClientConnection | None = None

    async def open(self) -> AsyncEventStream:
        try:
            self._ws = await connect(
                self.url, additional_headers=self.headers or None, open_timeout=self.timeout_s
            )
        except (OSError, TimeoutError) as exc:
            raise Unreachable(f"WebSocket {self.url}: {exc}") from exc
        return self

    async def next(self, timeout_s: float | None = None) -> Frame:
        """The next frame; :class:`Timeout` when none arrives in ``timeout_s``."""
        if self._ws is None:
            raise Unreachable(f"WebSocket {self.url} is not open (use `async with`)")
        wait_s = self.timeout_s if timeout_s is None else timeout_s
        try:
            text = await asyncio.wait_for(self._ws.recv(), wait_s)
        except TimeoutError:
            raise Timeout(f"no frame on {self.url} within {wait_s} s") from None
        except ConnectionClosed as exc:
            raise Unreachable(f"WebSocket {self.url} closed: {exc}") from exc
        return decode_frame(text)

    async def states(self, for_s: float) -> list[StateFrame]:
        """Every state frame that arrives during the next ``for_s`` seconds (wall clock)."""
        out: list[StateFrame] = []
        deadline = time.monotonic() + for_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                frame = await self.next(left)
            except Timeout:
                break
            if isinstance(frame, StateFrame):
                out.append(frame)
        return out

    async def __aiter__(self) -> AsyncIterator[Frame]:
        while True:
            try:
                yield await self.next()
            except Unreachable:
                return

    async def close(self) -> None:
        if self._ws is not None:
            await self._ws.close()
            self._ws = None

    async def __aenter__(self) -> AsyncEventStream:
        return await self.open()

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        await self.close()


class AsyncLease:
    """``async with robot.lease(): ...``: control of one robot while held, its heartbeat an
    asyncio task; ``lost`` is set if one fails."""

    def __init__(self, robot: AsyncRobot, period_s: float = HEARTBEAT_PERIOD_S) -> None:
        self.robot = robot
        self.period_s = period_s
        self.lost = asyncio.Event()
        self.error: ClientError | None = None
        self._task: asyncio.Task[None] | None = None

    async def take(self) -> dict[str, Any]:
        """Take control (the server's lease view, with ``outcome``); starts the heartbeat."""
        transport = self.robot.transport
        view = await transport.run(take_plan(transport.headers, self.robot.base))
        self._task = asyncio.create_task(self._beat(), name="lease-heartbeat")
        return view

    async def view(self) -> dict[str, Any]:
        return dict(await self.robot.transport.get(f"{self.robot.base}/lease"))

    async def _beat(self) -> None:
        while True:
            await asyncio.sleep(self.period_s)
            try:
                await self.robot.transport.run(heartbeat_plan())
            except ClientError as exc:
                log.warning("lease heartbeat for %s failed: %s", self.robot.robot_id, exc)
                self.error = exc
                self.lost.set()
                return

    async def release(self) -> None:
        """Stop the heartbeat and give control up (nothing to give when it was lost)."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
            self._task = None
        if not self.lost.is_set():
            await self.robot.transport.run(release_plan(self.robot.base))

    async def __aenter__(self) -> AsyncLease:
        await self.take()
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        await self.release()
