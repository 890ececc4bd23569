"""The async twin against a real server (robot-core on the fake backend, started by the
project's pytest plugin): the same calls, results and typed errors as the sync client."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from typing import TypeVar

import pytest

from hexapod.client import (
    EStopLatched,
    LeaseHeld,
    NotOnline,
    NotSimulated,
    Refused,
    StateFrame,
    Timeout,
    Unreachable,
)
from hexapod.client.aio import AsyncConsole, AsyncRobot
from hexapod.stack import Stack, free_port

pytestmark = [pytest.mark.processes, pytest.mark.hexapod(hardware="fake", camera=False)]

T = TypeVar("T")


def _on(stack: Stack, body: Callable[[AsyncConsole, AsyncRobot], Awaitable[T]]) -> T:
    async def main() -> T:
        async with AsyncConsole(stack.url) as console:
            return await body(console, await console.robot(stack.robot_id))

    return asyncio.run(main())


def test_state_modes_and_refusals(hexapod_stack: Stack) -> None:
    async def body(console: AsyncConsole, robot: AsyncRobot) -> None:
        assert await console.robots() == ["hexapod"]
        state = await robot.mode("L5")
        assert state is not None and state.mode == 2 and (await robot.state()).mode == 2
        with pytest.raises(Refused, match=r"unknown mode 9; modes are 1–6") as caught:
            await robot.mode(9)
        assert caught.value.status == 422
        with pytest.raises(Refused, match="no depth camera"):
            await robot.goal(1.0, 0.0)
        with pytest.raises(NotSimulated, match="has no simulator"):
            await robot.sim.drop_box(1.0, 0.0)
        with pytest.raises(NotOnline, match=r"robot 'ghost' is not online \(online: hexapod\)"):
            await console.robot("ghost")
        with pytest.raises(Timeout, match="waiting for mode 7"):
            await robot.wait_for(lambda s: s.mode == 7, 0.3, "mode 7")
        assert (await robot.mode(1)) is not None  # control: accepted

    _on(hexapod_stack, body)


def test_estop_latched_then_released(hexapod_stack: Stack) -> None:
    async def body(console: AsyncConsole, robot: AsyncRobot) -> None:
        await robot.estop()
        await robot.wait_for(lambda s: s.estop, 5.0, "the e-stop latched")
        try:
            with pytest.raises(EStopLatched, match="release it first"):
                await robot.teleop(forward_m_s=0.05)
        finally:
            await robot.release()
        await robot.wait_for(lambda s: not s.estop, 5.0, "released")
        run = await robot.teleop(forward_m_s=0.05, for_s=0.5)  # control: accepted again
        assert run.commands_sent >= 3 and run.stopped

    _on(hexapod_stack, body)


def test_event_stream_yields_typed_states_while_a_teleop_runs(hexapod_stack: Stack) -> None:
    """Two coroutines at once on one loop: the stream reads while the teleop feeds."""

    async def body(console: AsyncConsole, robot: AsyncRobot) -> None:
        async with robot.events() as frames:
            states, run = await asyncio.gather(
                frames.states(3.0), robot.teleop(forward_m_s=0.05, for_s=0.6)
            )
        assert run.commands_sent >= 3
        assert len(states) >= 10 and all(isinstance(f, StateFrame) for f in states)
        assert any(f.state.command.forward_m_s > 0 for f in states), "the teleop shows"

    _on(hexapod_stack, body)


def test_another_async_clients_lease_is_lease_held(hexapod_stack: Stack) -> None:
    async def main() -> None:
        async with (
            AsyncConsole(hexapod_stack.url, name="async holder") as holder_console,
            AsyncConsole(hexapod_stack.url, name="async other") as other_console,
        ):
            holder = await holder_console.robot("hexapod")
            other = await other_console.robot("hexapod")
            async with holder.lease() as lease:
                assert (await lease.view())["you_hold"] is True
                with pytest.raises(LeaseHeld, match="'async holder' has control of 'hexapod'"):
                    await other.teleop(forward_m_s=0.05)
                await holder.teleop(forward_m_s=0.05)  # control: the holder may drive
                await asyncio.sleep(2.5)  # past the 2 s lease timeout: the heartbeat keeps it
                assert not lease.lost.is_set()
            await other.teleop(forward_m_s=0.0)  # released: anyone may command again

    asyncio.run(main())


def test_no_server_is_unreachable() -> None:
    async def main() -> None:
        async with AsyncConsole(f"http://127.0.0.1:{free_port()}") as console:
            with pytest.raises(Unreachable):
                await console.robots()

    asyncio.run(main())
    with pytest.raises(ValueError, match="must start with http"):
        AsyncConsole("127.0.0.1:8000")
