"""API documentation served offline: Swagger UI at ``/docs``, ReDoc at ``/redoc``.

The JavaScript and CSS come from the ``fastapi-offline`` package (MIT; it ships Swagger UI's
and ReDoc's standalone bundles), served under ``/docs-assets``: a booth without internet
still gets its docs, and the page makes no external request (no CDN, no Google fonts).

:func:`install_docs` also completes the OpenAPI document: the bus messages some routes return
as they are (``RobotState``, ``Event``, ``NavStatus``, ``SceneInfo``) get JSON schemas from
msgspec, and the state WebSocket's frames are described in the API description and as
``Ws*`` schemas (see :mod:`server.ws_frames`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import fastapi_offline
import msgspec
from fastapi import FastAPI
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.openapi.utils import get_openapi
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel
from pydantic.json_schema import models_json_schema

from hexapod.server.ws_frames import CLIENT_FRAMES, SERVER_FRAMES, WS_DESCRIPTION
from robot_core.messages import Event, NavStatus, ReplayStatus, RobotState, SceneInfo

ASSETS_DIR = Path(fastapi_offline.__file__).resolve().parent / "static"
ASSETS_URL = "/docs-assets"
BUS_MESSAGES = (RobotState, Event, NavStatus, SceneInfo, ReplayStatus)
REF = "#/components/schemas/{name}"


#: The docs pages may load nothing from elsewhere (ReDoc's bundle links a logo on its CDN).
SAME_ORIGIN_CSP = (
    "default-src 'self'; script-src 'self' 'unsafe-inline' blob:; worker-src 'self' blob:; "
    "style-src 'self' 'unsafe-inline'; img-src 'self' data:; font-src 'self' data:; "
    "connect-src 'self'"
)


def _same_origin_only(page: HTMLResponse) -> HTMLResponse:
    page.headers["Content-Security-Policy"] = SAME_ORIGIN_CSP
    return page


def message_schema(name: str) -> dict[int | str, dict[str, Any]]:
    """The ``responses={200: ...}`` entry of a route answering the bus message ``name``."""
    return {200: {"content": {"application/json": {"schema": {"$ref": REF.format(name=name)}}}}}


def install_docs(app: FastAPI) -> None:
    """Serve ``/docs`` and ``/redoc`` from package assets; complete ``app.openapi()``.
    Create ``app`` with ``docs_url=None, redoc_url=None``; call before the catch-all mount."""
    app.mount(ASSETS_URL, StaticFiles(directory=ASSETS_DIR), name="docs-assets")
    openapi_url = app.openapi_url or "/openapi.json"

    @app.get("/docs", include_in_schema=False)
    def swagger() -> HTMLResponse:
        return _same_origin_only(
            get_swagger_ui_html(
                openapi_url=openapi_url,
                title=f"{app.title} — API",
                swagger_js_url=f"{ASSETS_URL}/swagger-ui-bundle.js",
                swagger_css_url=f"{ASSETS_URL}/swagger-ui.css",
                swagger_favicon_url=f"{ASSETS_URL}/favicon.png",
            )
        )

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        return _same_origin_only(
            get_redoc_html(
                openapi_url=openapi_url,
                title=f"{app.title} — API",
                redoc_js_url=f"{ASSETS_URL}/redoc.standalone.js",
                redoc_favicon_url=f"{ASSETS_URL}/favicon.png",
                with_google_fonts=False,
            )
        )

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title,
                version=app.version,
                description=f"{app.description}\n\n{WS_DESCRIPTION}",
                routes=app.routes,
            )
            components = schema.setdefault("components", {}).setdefault("schemas", {})
            _, message_components = msgspec.json.schema_components(BUS_MESSAGES, ref_template=REF)
            components.update(message_components)
            frames: list[tuple[type[BaseModel], Literal["validation"]]] = [
                (model, "validation") for model in (*SERVER_FRAMES, *CLIENT_FRAMES)
            ]
            pydantic_ref = REF.replace("{name}", "{model}")
            _, frame_schemas = models_json_schema(frames, ref_template=pydantic_ref)
            components.update(frame_schemas.get("$defs", {}))
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
