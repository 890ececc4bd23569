"""A typed Python client of the console's REST + WebSocket API (docs/client.md).

::

    from hexapod.client import Console, GoalOutcome

    with Console("http://127.0.0.1:8000") as console:
        robot = console.robot("hexapod")
        robot.mode("R2")
        result = robot.goal(1.2, -0.4, tolerance_m=0.2).wait(timeout_s=60)
        assert result.outcome is GoalOutcome.REACHED, result.reason

``robot.mission([(1, 0), (1, 1)])`` walks waypoints in order (a handle with ``progress()``,
``cancel()``, ``wait()``), ``robot.explore()`` maps the room (``progress()``, ``stop()``,
``wait()``); :mod:`hexapod.client.aio` is the async twin (``AsyncConsole``,
``AsyncRobot``) with the same calls, awaited. Every refusal is a typed exception carrying the
server's sentence (:class:`Refused`, :class:`NotOnline`, :class:`LeaseHeld`, :class:`Timeout`, ...).
"""

from hexapod.client.console import Console
from hexapod.client.errors import (
    ClientError,
    EStopLatched,
    LeaseHeld,
    NotOnline,
    NotSimulated,
    Refused,
    ServerError,
    Timeout,
    Unauthorized,
    Unreachable,
)
from hexapod.client.exploring import ExploreHandle, ExploreOutcome, ExploreProgress, ExploreResult
from hexapod.client.goals import GoalHandle, GoalOutcome, GoalResult
from hexapod.client.lease import Lease
from hexapod.client.missions import MissionHandle, MissionOutcome, MissionProgress, MissionResult
from hexapod.client.robot import BUTTONS, Robot, SimControls, TeleopRun
from hexapod.client.stream import (
    EventFrame,
    EventStream,
    Frame,
    NavFrame,
    OnlineFrame,
    OtherFrame,
    SceneFrame,
    StateFrame,
)

__all__ = [
    "BUTTONS",
    "ClientError",
    "Console",
    "EStopLatched",
    "EventFrame",
    "EventStream",
    "ExploreHandle",
    "ExploreOutcome",
    "ExploreProgress",
    "ExploreResult",
    "Frame",
    "GoalHandle",
    "GoalOutcome",
    "GoalResult",
    "Lease",
    "LeaseHeld",
    "MissionHandle",
    "MissionOutcome",
    "MissionProgress",
    "MissionResult",
    "NavFrame",
    "NotOnline",
    "NotSimulated",
    "OnlineFrame",
    "OtherFrame",
    "Refused",
    "Robot",
    "SceneFrame",
    "ServerError",
    "SimControls",
    "StateFrame",
    "TeleopRun",
    "Timeout",
    "Unauthorized",
    "Unreachable",
]
