"""Teleop and e-stop never go through the thread pool (their latency budget is milliseconds).

FastAPI runs a sync endpoint, and every sync dependency, in its thread pool: two thread
hand-overs per request, each waiting for the GIL on a server that also decodes 40 states/s and
drives Viser. The command routes that only validate and put must be ``async`` all the way down.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterator
from typing import Annotated

import pytest
from fastapi import APIRouter, Depends
from fastapi.dependencies.models import Dependant
from fastapi.routing import APIRoute

from hexapod.server.api import router

FAST_ROUTES = ("/api/robots/{robot_id}/teleop", "/api/robots/{robot_id}/estop")


def _calls(dependant: Dependant) -> Iterator[Callable[..., object]]:
    if dependant.call is not None:
        yield dependant.call
    for sub in dependant.dependencies:
        yield from _calls(sub)


def sync_calls(route: APIRoute) -> list[str]:
    """The endpoint and dependencies of ``route`` that FastAPI would run in its thread pool."""
    return [
        getattr(call, "__qualname__", repr(call))
        for call in _calls(route.dependant)
        if not (inspect.iscoroutinefunction(call) or inspect.isasyncgenfunction(call))
    ]


@pytest.mark.parametrize("path", FAST_ROUTES)
def test_command_routes_run_on_the_event_loop(path: str) -> None:
    routes = [r for r in router.routes if isinstance(r, APIRoute) and r.path == path]
    assert routes, f"no route {path}"
    for route in routes:
        assert sync_calls(route) == [], f"{path} runs these in the thread pool"


def sync_dependency() -> int:
    return 1


control = APIRouter()


@control.post("/control")
async def control_endpoint(value: Annotated[int, Depends(sync_dependency)]) -> int:
    return value


def test_the_check_sees_a_sync_dependency() -> None:
    """Control: the same check on a route with a sync dependency names it."""
    route = next(r for r in control.routes if isinstance(r, APIRoute))
    assert sync_calls(route) == ["sync_dependency"]
