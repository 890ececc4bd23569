"""The Zenoh bus: session setup, the robot-core node and the console-side robot directory.

- :mod:`robot_core.bus.session` — peer sessions with explicit endpoints (``--connect`` /
  ``--listen``), multicast scouting off.
- :mod:`robot_core.bus.remote` — :class:`RobotDirectory`: robots online (liveliness), their
  latest state, events and scene; sending commands. Consoles (the server) use this.
- :mod:`robot_core.bus.node` — the robot-core process (``python -m robot_core.bus.node``).
  It imports the runtime, so it is not re-exported here: the server imports this package.

Keys are in :mod:`robot_core.keys`, payloads in :mod:`robot_core.messages`, bytes in
:mod:`robot_core.codec`; ``docs/bus.md`` has the table.
"""

from robot_core.bus.remote import RobotDirectory, StateSample
from robot_core.bus.session import DEFAULT_ENDPOINT, Endpoints, open_session, zenoh_config

__all__ = [
    "DEFAULT_ENDPOINT",
    "Endpoints",
    "RobotDirectory",
    "StateSample",
    "open_session",
    "zenoh_config",
]
