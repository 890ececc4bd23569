"""The server process: FastAPI (REST, WebSocket, the web remote) and the Viser 3D view.

``python -m hexapod.server`` or ``hexapod server``. The Zenoh session, the robot directory and the
3D view live exactly as long as the app (FastAPI lifespan), so Ctrl-C and SIGTERM close them.
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import signal
import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType

import uvicorn
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.staticfiles import StaticFiles

from hexapod.server.access import AccessPolicy, install_access
from hexapod.server.api import router
from hexapod.server.attract import Attract, install_attract
from hexapod.server.console import Console
from hexapod.server.docs import install_docs
from hexapod.server.explore_api import router as explore_router
from hexapod.server.fleet import FleetTrails
from hexapod.server.fleet import router as fleet_router
from hexapod.server.kiosk import install_kiosk
from hexapod.server.lease import LeaseBook
from hexapod.server.lease_api import expire_leases
from hexapod.server.lease_api import router as lease_router
from hexapod.server.mission_api import router as mission_router
from hexapod.server.options import DEFAULT_HTTP_PORT, DEFAULT_VISER_PORT, add_server_arguments
from hexapod.server.replay_api import router as replay_router
from hexapod.server.stream import ChangeHub
from hexapod.server.view3d_proxy import CLIENT_PATH
from hexapod.server.view3d_proxy import router as view3d_relay_router
from hexapod.server.world_api import router as world_router
from robot_core.bus.remote import RobotDirectory
from robot_core.bus.replay_client import ReplayWatcher
from robot_core.bus.session import Endpoints, endpoints_from_args, open_session, zenoh_config
from robot_core.config import RobotConfig, load_config
from robot_core.errors import HexapodError

log = logging.getLogger(__name__)


def _web_dir() -> Path:
    """The web page: ``server/web`` in an installed wheel (setup.py copies it there), the
    checkout's top-level ``web/`` otherwise (editable install, tests)."""
    here = Path(__file__).resolve().parent
    installed = here / "web"
    return installed if (installed / "index.html").is_file() else here.parent / "web"


WEB_DIR = _web_dir()


@dataclass(frozen=True)
class ServerSettings:
    """Where the server listens and which Zenoh peers it talks to."""

    endpoints: Endpoints = field(default_factory=Endpoints.console_default)
    config: RobotConfig = field(default_factory=RobotConfig)
    host: str = "127.0.0.1"
    port: int = DEFAULT_HTTP_PORT
    viser_port: int | None = DEFAULT_VISER_PORT
    """None: no 3D view (API tests)."""
    web_dir: Path = WEB_DIR
    token: str | None = None
    """The access token off-localhost; None: none on a loopback bind, made up on any other."""
    public_view: bool = False
    """Off-localhost: watching needs no token (control still does)."""
    attract: bool = True
    """Attract mode (``--no-attract`` turns it off; it runs in the fair scene only)."""


def _describe(error: dict[str, object]) -> str:
    loc = error.get("loc")
    parts = loc if isinstance(loc, list | tuple) else ()
    if error.get("type") == "json_invalid":
        ctx = error.get("ctx")
        reason = ctx.get("error") if isinstance(ctx, dict) else None
        where = parts[-1] if parts else "?"
        return f"malformed JSON body at character {where}: {reason or 'cannot parse'}"
    where = ".".join(str(part) for part in parts if part != "body") or "body"
    return f"{where}: {error.get('msg', 'invalid')}"


async def _validation_error(_request: Request, exc: Exception) -> JSONResponse:
    """422 with one readable sentence (and FastAPI's error list for programs)."""
    assert isinstance(exc, RequestValidationError)
    errors = list(exc.errors())
    detail = "; ".join(_describe(e) for e in errors) or "invalid request"
    return JSONResponse(
        status_code=422,
        content={
            "detail": detail,
            "errors": [{k: e.get(k) for k in ("loc", "msg", "type")} for e in errors],
        },
    )


def create_app(settings: ServerSettings) -> FastAPI:
    """The FastAPI app; its lifespan opens (and closes) the bus and the 3D view."""

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        session = open_session(settings.endpoints)
        directory = RobotDirectory(session)
        console = Console(directory, settings.config)
        console.hub = ChangeHub(directory, asyncio.get_running_loop())
        app.state.replays = replays = ReplayWatcher(session)
        app.state.leases = leases = LeaseBook(settings.config.lease)
        expiry = asyncio.create_task(expire_leases(console, leases))
        app.state.attract = attract = Attract(
            console, leases, settings.config.attract, settings.attract
        )
        attracting = asyncio.create_task(attract.run())
        view = None
        try:
            if settings.viser_port is not None:
                from hexapod.server.view3d import View3D

                relayed = app.state.access.token is not None
                view = View3D(
                    console,
                    settings.config,
                    # Behind the token, Viser is reached only through the relay.
                    "127.0.0.1" if relayed else settings.host,
                    settings.viser_port,
                    leases=leases,
                    token_required=relayed,
                )
                console.viser_port = view.port
                console.viser_path = CLIENT_PATH if relayed else None
            app.state.console = console
            app.state.fleet = FleetTrails(directory)
            app.state.view = view
            yield
        finally:
            expiry.cancel()
            attracting.cancel()
            if view is not None:
                view.close()
            console.hub.close()
            replays.close()
            directory.close()
            session.close()
            log.info("server stopped: bus closed")

    app = FastAPI(
        title="Hexapod mission console",
        version="0.1.0",
        description="REST + WebSocket API of the PhantomX hexapod console. "
        "Commands are validated here and published on the Zenoh bus; robot-core acts on them.",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
    )
    app.add_exception_handler(RequestValidationError, _validation_error)
    install_attract(app)  # inside the access checks: a refused request is no activity
    install_access(app, AccessPolicy.for_bind(settings.host, settings.token, settings.public_view))
    app.include_router(router)
    app.include_router(lease_router)
    app.include_router(world_router)
    app.include_router(mission_router)
    app.include_router(explore_router)
    app.include_router(replay_router)
    app.include_router(fleet_router)
    app.include_router(view3d_relay_router)
    install_docs(app)  # /docs and /redoc from package assets (works offline)
    install_kiosk(app, settings.web_dir, settings.host, settings.port)
    app.mount("/", StaticFiles(directory=settings.web_dir, html=True), name="web")
    return app


def settings_from_args(args: argparse.Namespace) -> ServerSettings:
    endpoints = endpoints_from_args(args, Endpoints.console_default())
    zenoh_config(endpoints)  # a bad --zenoh-config file is a clear error now, not at startup
    return ServerSettings(
        endpoints=endpoints,
        config=load_config(args.config),
        host=args.host,
        port=args.port,
        viser_port=args.viser_port,
        token=getattr(args, "token", None),
        public_view=getattr(args, "public_view", False),
        attract=not getattr(args, "no_attract", False),
    )


def run(args: argparse.Namespace) -> int:
    """Serve until SIGINT/SIGTERM (uvicorn handles both); returns the exit code."""
    try:
        settings = settings_from_args(args)
    except (HexapodError, ValueError) as exc:
        log.error("%s", exc)
        return 2
    app = create_app(settings)
    config = uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        log_level="warning",
        timeout_graceful_shutdown=1,
        ws_ping_interval=None,
    )
    log.info("remote on http://%s:%d/ (API docs at /docs)", settings.host, settings.port)
    token = app.state.access.token
    if token is not None:
        # CLI output: the operator needs this line to drive.
        print(f"access token: {token}  open http://{settings.host}:{settings.port}/?token={token}")
    # uvicorn shuts down on SIGINT/SIGTERM, then re-raises the signal with the handlers it
    # found: these make that re-raise a clean exit (status 0) instead of a traceback or -15.
    signal.signal(signal.SIGINT, _exit_cleanly)
    signal.signal(signal.SIGTERM, _exit_cleanly)
    uvicorn.Server(config).run()
    return 0


def _exit_cleanly(_signum: int, _frame: FrameType | None) -> None:
    raise SystemExit(0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hexapod server", description="Run the console server.")
    add_server_arguments(parser)
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
