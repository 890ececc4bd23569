"""A client that leaves before the 3D view's WebSocket handshake is a warning, not an ERROR
(the soak failed on the ERROR line with its three tracebacks)."""

from __future__ import annotations

import logging

import pytest

import hexapod.server.view3d  # noqa: F401  (installs the filter)


def _raise_logged(logger: logging.Logger, message: str) -> None:
    try:
        raise EOFError("stream ends after 0 bytes, before end of line")
    except EOFError:
        logger.error(message, exc_info=True)


def test_a_dropped_handshake_is_one_warning_line(caplog: pytest.LogCaptureFixture) -> None:
    logger = logging.getLogger("websockets.server")
    with caplog.at_level(logging.INFO, logger="websockets.server"):
        _raise_logged(logger, "opening handshake failed")
        _raise_logged(logger, "connection handler failed")  # control: stays an ERROR
    dropped, other = caplog.records
    assert dropped.levelno == logging.WARNING and dropped.exc_info is None
    assert "went away before its handshake (stream ends" in dropped.getMessage()
    assert other.levelno == logging.ERROR and other.exc_info is not None
