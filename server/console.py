"""What the web layer needs from the bus: the directory, the limits and the 3D view's port.

The server holds no robot logic: :class:`Console` validates a request, turns it into a
command message and publishes it; robot-core decides what the robot does.
"""

from __future__ import annotations

import logging
import uuid
from dataclasses import dataclass, field

import msgspec

from hexapod.server.stream import ChangeHub
from hexapod.server.validation import Limits
from robot_core import codec, keys
from robot_core.bus.remote import RobotDirectory, command_key
from robot_core.config import RobotConfig
from robot_core.messages import MODE_BUTTONS, MODE_TITLES, Command, CommandReply

log = logging.getLogger(__name__)


#: Changes whenever the server process starts: the page reloads its 3D view when it does.
SERVER_INSTANCE = uuid.uuid4().hex[:12]

#: How long the server waits for robot-core to answer a goal or sim-box command (s).
REPLY_TIMEOUT_S = 2.0


class RobotNotFound(LookupError):
    """The robot id is malformed or no robot with that id is online (HTTP 404)."""


class NoAnswer(TimeoutError):
    """robot-core did not answer a command in time (HTTP 504)."""


@dataclass
class Console:
    """The bus side of the server, shared by the REST routes and the WebSocket."""

    directory: RobotDirectory
    config: RobotConfig
    hub: ChangeHub | None = None
    viser_port: int | None = None
    viser_path: str | None = None
    """Set when the 3D view is relayed through this server (a token is needed): the page
    embeds it from this path instead of from ``viser_port``."""
    limits: Limits = field(init=False)

    def __post_init__(self) -> None:
        self.limits = Limits.from_config(self.config)

    def require_online(self, robot_id: str) -> str:
        """``robot_id`` if it is online; :class:`RobotNotFound` (with who is online) otherwise."""
        try:
            keys.robot_prefix(robot_id)
        except ValueError as exc:
            raise RobotNotFound(str(exc)) from None
        if not self.directory.is_online(robot_id):
            online = ", ".join(self.directory.online()) or "none"
            raise RobotNotFound(f"robot {robot_id!r} is not online (online: {online})")
        return robot_id

    def send(self, robot_id: str, command: Command, sender: str = "") -> dict[str, object]:
        """Publish ``command`` to an online robot; the API's description of what was sent.
        ``sender``: who sent it (the lease holder's name), carried on the bus."""
        self.require_online(robot_id)
        if sender:
            command = msgspec.structs.replace(command, sender=sender)
        self.directory.send(robot_id, command)
        log.debug("sent %s to %s", type(command).__name__, robot_id)
        return self.described(robot_id, command)

    @staticmethod
    def described(robot_id: str, command: Command) -> dict[str, object]:
        """The API's description of a command sent to ``robot_id``."""
        return {
            "robot_id": robot_id,
            "key": command_key(robot_id, command),
            "command": codec.to_builtins(command),
        }

    def request(
        self,
        robot_id: str,
        command: Command,
        timeout_s: float = REPLY_TIMEOUT_S,
        sender: str = "",
    ) -> CommandReply:
        """Send ``command`` to an online robot as a query and return robot-core's answer
        (blocks up to ``timeout_s``; :class:`NoAnswer` when none came)."""
        self.require_online(robot_id)
        if sender:
            command = msgspec.structs.replace(command, sender=sender)
        reply = self.directory.request(robot_id, command, timeout_s)
        if reply is None:
            raise NoAnswer(f"robot {robot_id!r} did not answer within {timeout_s:g} s")
        return reply

    def info(self) -> dict[str, object]:
        """Static facts for the web page: limits, the modes and where the 3D view is served."""
        return {
            "viser_port": self.viser_port,
            "viser_path": self.viser_path,
            "limits": {
                "max_forward_m_s": self.limits.max_forward_m_s,
                "max_sideways_m_s": self.limits.max_sideways_m_s,
                "max_yaw_rate_rad_s": self.limits.max_yaw_rate_rad_s,
                "max_ttl_s": self.limits.max_ttl_s,
            },
            "modes": [
                {"mode": int(mode), "button": button, "title": MODE_TITLES[mode]}
                for mode, button in MODE_BUTTONS.items()
            ],
            "default_robot_id": self.config.robot_id,
            "teleop": {
                "send_period_s": self.config.safety.teleop_send_period_s,
                "ttl_s": self.config.safety.teleop_ttl_s,
                "deadman_s": self.config.safety.teleop_deadman_s,
            },
            "server_instance": SERVER_INSTANCE,
        }
