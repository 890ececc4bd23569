"""The client's sans-IO core: plans run by a scripted transport (no server), the goal and
mission verdicts, and the sync and async clients offering the same calls."""

from __future__ import annotations

import asyncio
import inspect
from typing import Any

import msgspec
import pytest

from hexapod.client import Console, Robot, SimControls, plans
from hexapod.client.aio import (
    AsyncConsole,
    AsyncExploreHandle,
    AsyncGoalHandle,
    AsyncMissionHandle,
    AsyncRobot,
    AsyncSimControls,
    run_plan_async,
)
from hexapod.client.errors import NotSimulated, Refused, error_for
from hexapod.client.exploring import ExploreHandle
from hexapod.client.goals import GoalHandle
from hexapod.client.missions import (
    MissionHandle,
    MissionOutcome,
    MissionProgress,
    MissionTracker,
    wait_mission,
)
from hexapod.client.protocol import Call, run_plan
from tests.bus.fakes import make_state

BASE = plans.base_path("hexapod")


def _state(seq: int) -> Any:
    return msgspec.to_builtins(make_state(seq=seq))


class Scripted:
    """Answers each (method, path) from its queue (the last answer repeats; an exception is
    raised), and records the calls."""

    def __init__(self, answers: dict[tuple[str, str], list[Any]]) -> None:
        self.answers = answers
        self.calls: list[Call] = []

    def answer(self, method: str, path: str, body: object) -> Any:
        self.calls.append(Call(method, path, body))
        queue = self.answers[(method, path)]
        answer = queue.pop(0) if len(queue) > 1 else queue[0]
        if isinstance(answer, Exception):
            raise answer
        return answer

    def request(self, method: str, path: str, body: object = None) -> Any:
        return self.answer(method, path, body)


class AsyncScripted(Scripted):
    async def request(self, method: str, path: str, body: object = None) -> Any:  # type: ignore[override]
        await asyncio.sleep(0)
        return self.answer(method, path, body)


def _no_scene_answers() -> dict[tuple[str, str], list[Any]]:
    """A robot whose scene is 503 while its clock runs past the scene wait."""
    return {
        ("GET", f"{BASE}/state"): [_state(k) for k in range(1, 200, 20)],
        ("GET", f"{BASE}/scene"): [error_for(503, "robot 'hexapod' has sent no scene")],
    }


def test_a_plan_catches_the_typed_error_thrown_into_it_in_both_drivers() -> None:
    """scene() catches the 503 the transport raises, waits on the robot clock, then says
    NotSimulated; the sync and async drivers do the same steps."""
    for make, run in (
        (Scripted, lambda t, p: run_plan(t, p, sleep=lambda s: None)),
        (AsyncScripted, lambda t, p: asyncio.run(run_plan_async(t, p))),
    ):
        transport = make(_no_scene_answers())
        book = plans.SimBook()
        with pytest.raises(NotSimulated, match=r"has no simulator .*has sent no scene"):
            run(transport, plans.scene(BASE, "hexapod", book))
        assert book.simulated is False
        assert [c.path for c in transport.calls].count(f"{BASE}/scene") >= 2  # it retried
        # Control: a robot with a scene answers at once.
        ok = make({("GET", f"{BASE}/state"): [_state(1)], ("GET", f"{BASE}/scene"): [_scene()]})
        assert run(ok, plans.scene(BASE, "hexapod", plans.SimBook())).boxes == ()


def _scene() -> Any:
    from robot_core.messages import SceneInfo

    fields = msgspec.structs.fields(SceneInfo)
    payload: dict[str, Any] = {"robot_id": "hexapod", "stamp_s": 0.0, "seq": 0}
    for f in fields:
        if f.required and f.name not in payload:
            payload[f.name] = [] if "box" in f.name else "empty"
    payload["boxes"] = []
    return payload


def test_an_error_a_plan_does_not_catch_reaches_the_caller() -> None:
    refused = error_for(422, "unknown mode 9; modes are 1–6")
    transport = Scripted({("POST", f"{BASE}/mode"): [refused]})
    with pytest.raises(Refused, match="unknown mode 9"):
        run_plan(transport, plans.mode(BASE, 9, 5.0))
    assert transport.calls == [Call("POST", f"{BASE}/mode", {"mode": 9})]


def _progress(**kw: Any) -> MissionProgress:
    values: dict[str, Any] = {
        "robot_id": "hexapod",
        "active": True,
        "waypoints_xy_m": ((1.0, 0.0), (1.0, 1.0)),
        "index": 0,
        "loop": False,
        "laps": 0,
        "visited": (),
        "status": "following",
        "detail": "",
    }
    return MissionProgress(**{**values, **kw})


def test_mission_verdicts() -> None:
    wps = ((1.0, 0.0), (1.0, 1.0))
    t = MissionTracker(wps, loop=False, accepted_robot_s=0.0)
    old = _progress(waypoints_xy_m=(), index=-1, status="idle")
    assert t.verdict(old, 1.0, 1) is None  # not seen yet: an older status
    assert t.verdict(_progress(index=1, visited=(0,)), 2.0, 1) is None
    done = t.verdict(_progress(index=2, visited=(0, 1), laps=1, active=False), 3.0, 1)
    assert done is not None and done.outcome is MissionOutcome.COMPLETED
    no_path = t.verdict(_progress(index=1, status="no path", detail="walled in"), 3.0, 1)
    assert no_path is not None and no_path.outcome is MissionOutcome.NO_PATH
    assert no_path.reason == "waypoint 2: walled in"
    gone = t.verdict(old, 4.0, 1)
    assert gone is not None and gone.outcome is MissionOutcome.CANCELLED
    never = MissionTracker(wps, False, 0.0).verdict(old, 6.0, 1)
    assert never is not None and "never reported" in never.reason

    loop = MissionTracker(wps, loop=True, accepted_robot_s=0.0)
    assert loop.verdict(_progress(loop=True, index=0, laps=1, visited=(0, 1)), 5.0, 2) is None
    lapped = loop.verdict(_progress(loop=True, index=0, laps=2, visited=(0, 1, 0, 1)), 9.0, 2)
    assert lapped is not None and lapped.completed and "2 laps" in lapped.reason


def test_waiting_for_a_looping_mission_needs_laps() -> None:
    t = MissionTracker(((0.0, 0.0), (1.0, 0.0)), loop=True, accepted_robot_s=0.0)
    with pytest.raises(ValueError, match="never completes by itself"):
        run_plan(Scripted({}), wait_mission(BASE, t, 10.0, 0, 0.1, 5.0))


def test_explore_verdicts() -> None:
    from hexapod.client.exploring import ExploreOutcome, ExploreProgress, ExploreTracker

    def progress(active: bool, detail: str) -> ExploreProgress:
        return ExploreProgress("hexapod", active, detail, 2, 3, 5.0, "following")

    t = ExploreTracker(accepted_robot_s=0.0)
    # A previous exploration's "done" before this one shows as active is not this one's end.
    assert t.verdict(progress(False, "done: no reachable frontier left"), 1.0) is None
    assert t.verdict(progress(True, "to frontier 2 at (1.00, 0.00) m, 3 left"), 2.0) is None
    done = t.verdict(progress(False, "done: no reachable frontier left after 4"), 30.0)
    assert done is not None and done.done and done.reason.startswith("done: no reachable")
    t2 = ExploreTracker(accepted_robot_s=0.0)
    assert t2.verdict(progress(True, "looking for the nearest frontier"), 1.0) is None
    stopped = t2.verdict(progress(False, ""), 5.0)  # stopped: robot-core dropped it
    assert stopped is not None and stopped.outcome is ExploreOutcome.STOPPED
    never = ExploreTracker(0.0).verdict(progress(False, ""), 6.0)
    assert never is not None and "never reported" in never.reason


PAIRS = [
    (Console, AsyncConsole),
    (Robot, AsyncRobot),
    (SimControls, AsyncSimControls),
    (GoalHandle, AsyncGoalHandle),
    (MissionHandle, AsyncMissionHandle),
    (ExploreHandle, AsyncExploreHandle),
]


@pytest.mark.parametrize(("sync", "twin"), PAIRS, ids=[p[0].__name__ for p in PAIRS])
def test_the_async_twin_has_every_call_of_the_sync_client_with_its_arguments(
    sync: type, twin: type
) -> None:
    """Same public methods, same parameters (names, defaults); the twin's are coroutines."""
    skip = {"close"}  # the twin's is aclose(); `with` is `async with`
    for name, member in inspect.getmembers(sync, inspect.isfunction):
        if name.startswith("_") or name in skip:
            continue
        other = getattr(twin, name, None)
        assert other is not None, f"{twin.__name__} has no {name}()"
        ours, theirs = inspect.signature(member), inspect.signature(other)
        assert list(ours.parameters) == list(theirs.parameters), name
        for p in ours.parameters.values():
            assert theirs.parameters[p.name].default == p.default, f"{name}({p.name})"
        plain = name in ("lease", "events", "path")  # they return an (async) context manager
        assert inspect.iscoroutinefunction(other) is not plain, name


def _nav(status: str, goal: tuple[float, float] | None) -> Any:
    from robot_core.messages import NavStatus

    return msgspec.to_builtins(NavStatus(robot_id="hexapod", status=status, goal_xy_m=goal))


def test_a_goal_wait_outlasts_a_server_with_no_nav_status_yet() -> None:
    """A fresh robot-core's first nav status can reach the server after the goal's reply: the
    503 "no nav yet" is waited out (both drivers); a status that never comes ends CANCELLED
    after the seen-within time, not with the 503 escaping."""
    from hexapod.client.goals import GoalOutcome, GoalTracker, wait_goal

    no_nav = error_for(503, "robot 'hexapod' has sent no nav yet")
    goal = (1.0, 0.0)
    for make, run in (
        (Scripted, lambda t, p: run_plan(t, p, sleep=lambda s: None)),
        (AsyncScripted, lambda t, p: asyncio.run(run_plan_async(t, p))),
    ):
        late = make({
            ("GET", f"{BASE}/state"): [msgspec.to_builtins(make_state(seq=k, x_m=1.0))
                                       for k in range(1, 400, 10)],
            ("GET", f"{BASE}/nav"): [no_nav, no_nav, no_nav, _nav("goal reached", goal)],
        })  # fmt: skip
        result = run(late, wait_goal(BASE, GoalTracker(goal, 0.2, 0.0), 60.0, 0.0, 100.0))
        assert result.outcome is GoalOutcome.REACHED, result.reason
        assert [c.path for c in late.calls].count(f"{BASE}/nav") == 4
        # Control: a server that never has a nav status.
        never = make({
            ("GET", f"{BASE}/state"): [msgspec.to_builtins(make_state(seq=k))
                                       for k in range(1, 400, 10)],
            ("GET", f"{BASE}/nav"): [no_nav],
        })  # fmt: skip
        result = run(never, wait_goal(BASE, GoalTracker(goal, 0.2, 0.0), 60.0, 0.0, 100.0))
        assert result.outcome is GoalOutcome.CANCELLED
        assert "never reported the goal" in result.reason and result.nav is None
        # Any other server error still reaches the caller.
        broken = make({
            ("GET", f"{BASE}/state"): [_state(1)],
            ("GET", f"{BASE}/nav"): [error_for(500, "boom")],
        })  # fmt: skip
        with pytest.raises(Exception, match="boom"):
            run(broken, wait_goal(BASE, GoalTracker(goal, 0.2, 0.0), 60.0, 0.0, 100.0))
