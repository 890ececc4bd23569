"""The 3D view served through the console's own port, behind its access check.

Viser serves its page and WebSocket on a port of its own, with no notion of our access token.
When the console needs a token (bound off-localhost, or ``--token`` given), Viser listens on
the loopback address only and the page embeds it from here instead:

* ``GET /api/view3d/client/`` — Viser's page (one self-contained HTML file), fetched from
  the loopback Viser once and kept;
* ``WS /api/view3d/client`` — the WebSocket Viser's page opens (its default: the page's own
  URL without the query and the trailing slash), relayed frame by frame to Viser's.

Both sit under ``/api/``, so watching them needs the token as every other ``/api/`` read does
(not with ``--public-view``); a WebSocket without it is closed with 1008. Clicks in the view
still command only on a loopback bind and while nobody holds the lease
(:func:`server.view3d.click_refusal`).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging

import httpx
import websockets
import websockets.asyncio.client
from fastapi import APIRouter, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import HTMLResponse

from hexapod.server.access import WS_POLICY_VIOLATION, websocket_allowed

log = logging.getLogger(__name__)

CLIENT_PATH = "/api/view3d/client/"
"""Where the page embeds the 3D view when it is relayed (``/api/info``'s ``viser_path``)."""

router = APIRouter(prefix="/api/view3d/client", tags=["3D view"])


def _viser_port(request: Request | WebSocket) -> int:
    view = getattr(request.app.state, "view", None)
    if view is None:
        raise HTTPException(503, "this server runs without the 3D view")
    port: int = view.port
    return port


@router.get("/", include_in_schema=False)
async def viser_page(request: Request) -> HTMLResponse:
    cached: bytes | None = getattr(request.app.state, "viser_page", None)
    if cached is None:
        async with httpx.AsyncClient(timeout=10.0) as client:
            reply = await client.get(f"http://127.0.0.1:{_viser_port(request)}/")
        if reply.status_code != 200:
            raise HTTPException(502, f"the 3D view answered {reply.status_code}")
        cached = request.app.state.viser_page = reply.content
    return HTMLResponse(cached, headers={"Cache-Control": "no-cache"})


@router.websocket("")
async def viser_socket(websocket: WebSocket) -> None:
    allowed, reason = websocket_allowed(websocket)
    if not allowed:
        await websocket.accept()
        await websocket.close(code=WS_POLICY_VIOLATION, reason=reason[:120])
        return
    try:
        port = _viser_port(websocket)
    except HTTPException:
        await websocket.close(code=1011, reason="no 3D view")
        return
    offered = list(websocket.scope.get("subprotocols") or [])
    try:
        upstream = await websockets.asyncio.client.connect(
            f"ws://127.0.0.1:{port}/",
            subprotocols=[websockets.Subprotocol(p) for p in offered] or None,
            max_size=None,
            compression=None,
            open_timeout=10.0,
        )
    except (OSError, websockets.InvalidHandshake, TimeoutError) as exc:
        log.warning("3D view relay: Viser refused the connection: %s", exc)
        await websocket.close(code=1011, reason="the 3D view is not answering")
        return
    await websocket.accept(subprotocol=upstream.subprotocol)
    async with upstream:
        await _relay(websocket, upstream)


async def _relay(
    websocket: WebSocket, upstream: websockets.asyncio.client.ClientConnection
) -> None:
    """Frames both ways until either side closes; then the other is closed too."""

    async def down() -> None:
        async for frame in upstream:
            if isinstance(frame, bytes):
                await websocket.send_bytes(frame)
            else:
                await websocket.send_text(frame)

    async def up() -> None:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                return
            if message.get("bytes") is not None:
                await upstream.send(message["bytes"])
            elif message.get("text") is not None:
                await upstream.send(message["text"])

    tasks = [asyncio.create_task(down()), asyncio.create_task(up())]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for task in tasks:
            task.cancel()
        for task in tasks:
            with contextlib.suppress(
                asyncio.CancelledError,
                WebSocketDisconnect,
                RuntimeError,
                websockets.ConnectionClosed,
            ):
                await task
        with contextlib.suppress(RuntimeError):
            await websocket.close()


__all__ = ["CLIENT_PATH", "router"]
