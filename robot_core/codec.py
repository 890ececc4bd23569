"""The one codec: messages ↔ bytes (msgpack via msgspec), with schema-version checks.

Decoding is strict: a payload of the wrong type, a missing field or another schema version
raises :class:`DecodeError` with a message that says what was wrong.
"""

from __future__ import annotations

from functools import cache
from typing import TypeVar

import msgspec

from robot_core.errors import HexapodError
from robot_core.messages import SCHEMA_VERSION, Message

M = TypeVar("M", bound=Message)

_encoder = msgspec.msgpack.Encoder()


class DecodeError(HexapodError, ValueError):
    """A payload is not a valid message of the expected type and schema version."""


def encode(message: Message) -> bytes:
    """Bytes of ``message``."""
    return _encoder.encode(message)


@cache
def _decoder(message_type: type[Message]) -> msgspec.msgpack.Decoder[Message]:
    return msgspec.msgpack.Decoder(message_type)


def decode(payload: bytes | bytearray | memoryview, message_type: type[M]) -> M:
    """The ``message_type`` in ``payload``; raises :class:`DecodeError` when it is not one."""
    try:
        message = _decoder(message_type).decode(payload)
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise DecodeError(f"not a valid {message_type.__name__}: {exc}") from exc
    if message.schema != SCHEMA_VERSION:
        raise DecodeError(
            f"{message_type.__name__} has schema {message.schema}, "
            f"this build speaks {SCHEMA_VERSION}"
        )
    return message  # type: ignore[return-value]


def to_builtins(message: Message) -> object:
    """JSON-friendly dict of ``message`` (for the REST API and the WebSocket)."""
    return msgspec.to_builtins(message)
