"""The kiosk view (issue 15): ``/view`` for a big screen, and the QR code that takes a
visitor's phone to the operator page.

The page is ``web/view.html`` (no controls). ``GET /api/kiosk`` gives it the operator page's
URL and that URL as a QR code (SVG, made here with ``segno``: no CDN, works offline). The
URL is the one a phone on the same network can open: the bound address, or for a wildcard
bind (``0.0.0.0``) this machine's outward address. The access token is *not* in it: anyone
in front of the screen could read it, so a phone asks for it (the page already does).
"""

from __future__ import annotations

import io
import ipaddress
import socket
from pathlib import Path
from typing import Any

import segno
from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import FileResponse
from pydantic import BaseModel, Field

__all__ = ["install_kiosk", "operator_url", "outward_address", "qr_svg", "router"]

router = APIRouter(prefix="/api", tags=["kiosk"])

KIOSK_PAGE = "view.html"


class KioskInfo(BaseModel):
    operator_url: str = Field(description="the operator page, as a phone on the LAN opens it")
    reachable_from_lan: bool = Field(description="false on a loopback bind: phones cannot reach it")
    qr_svg: str = Field(description="operator_url as a QR code (SVG document)")


def outward_address() -> str | None:
    """This machine's address on its default route (no packet is sent); None offline."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("192.0.2.1", 9))  # TEST-NET-1: routing lookup only
            return str(probe.getsockname()[0])
        except OSError:
            return None


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def operator_url(bind_host: str, port: int, request_host: str | None) -> tuple[str, bool]:
    """(the operator page's URL for a phone, whether a phone on the LAN can reach it)."""
    if bind_host in ("0.0.0.0", "::", ""):
        host = outward_address() or request_host or "127.0.0.1"
    else:
        host = bind_host
    reachable = not _is_loopback(host)
    if ":" in host and not host.startswith("["):
        host = f"[{host}]"
    return f"http://{host}:{port}/", reachable


def qr_svg(text: str) -> str:
    """``text`` as a QR code, an SVG document (dark on white, with the quiet zone)."""
    out = io.BytesIO()
    segno.make(text, error="m").save(
        out, kind="svg", scale=8, border=4, dark="#0b1220", omitsize=True
    )
    return out.getvalue().decode()


@router.get(
    "/kiosk", summary="The kiosk view's QR code to the operator page", response_model=KioskInfo
)
def kiosk_info(request: Request) -> dict[str, Any]:
    bind_host: str = request.app.state.bind_host
    port: int = request.app.state.bind_port
    url, reachable = operator_url(bind_host, port, request.url.hostname)
    return {"operator_url": url, "reachable_from_lan": reachable, "qr_svg": qr_svg(url)}


def install_kiosk(app: FastAPI, web_dir: Path, bind_host: str, bind_port: int) -> None:
    """``/view`` (the kiosk page) and ``GET /api/kiosk``; call before mounting ``web/``."""
    app.state.bind_host = bind_host
    app.state.bind_port = bind_port
    page = web_dir / KIOSK_PAGE

    @app.get("/view", include_in_schema=False)
    def kiosk_page() -> FileResponse:
        return FileResponse(page, media_type="text/html")

    app.include_router(router)
