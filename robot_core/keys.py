"""The one key registry of the bus. Every key is built here, never inline.

All keys of a robot live under ``hexapod/<robot_id>/``; a fleet is more robot ids on one
Zenoh network. See ``docs/bus.md`` for the table of keys, payloads and rates.
"""

from __future__ import annotations

from typing import Final

ROOT: Final = "hexapod"


def _check(robot_id: str) -> str:
    if not robot_id or not all(c.isalnum() or c in "-_" for c in robot_id):
        raise ValueError(f"robot id must be letters, digits, '-' or '_', not {robot_id!r}")
    return robot_id


def robot_prefix(robot_id: str) -> str:
    return f"{ROOT}/{_check(robot_id)}"


def state(robot_id: str) -> str:
    """RobotState, ≥ 20 Hz."""
    return f"{robot_prefix(robot_id)}/state"


def events(robot_id: str) -> str:
    """Event, when something happens."""
    return f"{robot_prefix(robot_id)}/events"


def cmd_teleop(robot_id: str) -> str:
    """TeleopCommand."""
    return f"{robot_prefix(robot_id)}/cmd/teleop"


def cmd_mode(robot_id: str) -> str:
    """ModeCommand."""
    return f"{robot_prefix(robot_id)}/cmd/mode"


def cmd_estop(robot_id: str) -> str:
    """EStopCommand."""
    return f"{robot_prefix(robot_id)}/cmd/estop"


def cmd_goal(robot_id: str) -> str:
    """GoalCommand, sent as a query; robot-core replies a CommandReply."""
    return f"{robot_prefix(robot_id)}/cmd/goal"


def cmd_sim_box(robot_id: str) -> str:
    """SimBoxCommand, sent as a query; robot-core replies a CommandReply (sim backends only)."""
    return f"{robot_prefix(robot_id)}/cmd/sim/box"


def cmd_reset(robot_id: str) -> str:
    """ResetCommand, sent as a query; robot-core replies a CommandReply (refused on real
    hardware)."""
    return f"{robot_prefix(robot_id)}/cmd/reset"


def map_(robot_id: str) -> str:
    """MapUpdate, on change, ≤ 5 Hz."""
    return f"{robot_prefix(robot_id)}/map"


def nav(robot_id: str) -> str:
    """NavStatus, on change and at 2 Hz."""
    return f"{robot_prefix(robot_id)}/nav"


def depth(robot_id: str) -> str:
    """DepthPreview, per camera frame (≤ 10 Hz)."""
    return f"{robot_prefix(robot_id)}/depth"


def sim_scene(robot_id: str) -> str:
    """SceneInfo of the simulated world, about once a second (sim backends only)."""
    return f"{robot_prefix(robot_id)}/sim/scene"


def replay_status(robot_id: str) -> str:
    """ReplayStatus of a robot that is a recording played back (``hexapod replay``), 4 Hz."""
    return f"{robot_prefix(robot_id)}/replay/status"


def cmd_replay(robot_id: str) -> str:
    """ReplayCommand (play, pause, seek, speed), sent as a query; answered with a CommandReply."""
    return f"{robot_prefix(robot_id)}/cmd/replay"


def replay_status_all() -> str:
    """Selector matching every replayed robot's status key."""
    return f"{ROOT}/*/replay/status"


def state_all() -> str:
    """Selector matching every robot's state key."""
    return f"{ROOT}/*/state"


def events_all() -> str:
    """Selector matching every robot's events key."""
    return f"{ROOT}/*/events"


def sim_scene_all() -> str:
    """Selector matching every robot's scene key."""
    return f"{ROOT}/*/sim/scene"


def map_all() -> str:
    """Selector matching every robot's map key."""
    return f"{ROOT}/*/map"


def nav_all() -> str:
    """Selector matching every robot's nav key."""
    return f"{ROOT}/*/nav"


def depth_all() -> str:
    """Selector matching every robot's depth key."""
    return f"{ROOT}/*/depth"


def liveliness(robot_id: str) -> str:
    """Liveliness token held by a running robot-core."""
    return f"{robot_prefix(robot_id)}/alive"


def liveliness_all() -> str:
    """Selector matching every robot's liveliness token."""
    return f"{ROOT}/*/alive"


def robot_id_from_key(key: str) -> str:
    """The robot id in a key under ``hexapod/<robot_id>/``."""
    parts = str(key).split("/")
    if len(parts) < 2 or parts[0] != ROOT:
        raise ValueError(f"{key!r} is not a hexapod key")
    return parts[1]
