"""Every typed error of hexapod.client, each produced by a real server's answer.

One stack for the module (robot-core on the fake backend: no camera, no scene, so goals and
boxes are refused by robot-core itself), started by the project's own pytest plugin.
"""

from __future__ import annotations

import os
import signal
import time

import pytest

from hexapod.client import (
    Console,
    EStopLatched,
    LeaseHeld,
    NotOnline,
    NotSimulated,
    Refused,
    Robot,
    ServerError,
    Timeout,
    Unreachable,
)
from hexapod.client.errors import error_for
from hexapod.stack import Stack, free_port

pytestmark = [pytest.mark.processes, pytest.mark.hexapod(hardware="fake", camera=False)]


def test_an_unknown_mode_is_refused_with_the_servers_sentence(robot: Robot) -> None:
    with pytest.raises(Refused, match=r"unknown mode 9; modes are 1–6") as caught:
        robot.mode(9)
    assert caught.value.status == 422 and caught.value.path.endswith("/mode")
    with pytest.raises(Refused, match="forward_m_s must be within"):
        robot.teleop(forward_m_s=5.0)
    # Control: a valid mode is accepted and shows in the state.
    state = robot.mode("L6")
    assert state is not None and state.mode == 1


def test_commands_while_the_estop_is_latched_are_refused(robot: Robot) -> None:
    robot.estop()
    robot.wait_for(lambda s: s.estop, 5.0, "the e-stop latched")
    try:
        with pytest.raises(EStopLatched, match="e-stop is engaged: release it first") as caught:
            robot.mode(5)
        assert caught.value.status == 409 and isinstance(caught.value, Refused)
        with pytest.raises(EStopLatched, match="e-stop"):
            robot.teleop(forward_m_s=0.05)
    finally:
        robot.release()
    robot.wait_for(lambda s: not s.estop, 5.0, "the e-stop released")
    robot.teleop(forward_m_s=0.05)  # control: accepted once released
    assert robot.mode(5) is not None


def test_robot_core_refusals_arrive_verbatim(robot: Robot) -> None:
    with pytest.raises(Refused, match="no depth camera"):
        robot.goal(1.0, 0.0)
    with pytest.raises(NotSimulated, match="has no simulator"):
        robot.sim.drop_box(1.0, 0.0)
    # The box call was not sent at all (the scene check came first); robot-core's own
    # refusal of a box, sent anyway, is a Refused naming the backend.
    with pytest.raises(Refused, match="fake backend has no editable scene"):
        robot.transport.post(robot.path("sim/boxes"), {"x_m": 1.0, "y_m": 0.0})


def test_a_robot_that_is_not_online(hexapod_console: Console, robot: Robot) -> None:
    with pytest.raises(NotOnline, match=r"robot 'ghost' is not online \(online: hexapod\)"):
        hexapod_console.robot("ghost")
    ghost = hexapod_console.robot("ghost", require_online=False)
    with pytest.raises(NotOnline, match="ghost") as caught:
        ghost.state()
    assert caught.value.status == 404
    assert hexapod_console.robots() == ["hexapod"] and robot.state().robot_id == "hexapod"


def test_robot_core_not_answering_is_a_timeout(hexapod_stack: Stack, robot: Robot) -> None:
    """robot-core stopped (SIGSTOP) while the server still lists it: the goal query gets no
    answer and the server says 504, which the client raises as Timeout."""
    assert hexapod_stack.core is not None
    os.kill(hexapod_stack.core.pid, signal.SIGSTOP)
    try:
        with pytest.raises(Timeout, match="did not answer") as caught:
            robot.goal(1.0, 0.0, mode5=False)
        assert caught.value.status == 504
    finally:
        os.kill(hexapod_stack.core.pid, signal.SIGCONT)
    robot.wait_for(lambda s: s.mode in range(1, 7), 10.0, "states again")


def test_wait_for_times_out_naming_what_it_waited_for(robot: Robot) -> None:
    with pytest.raises(Timeout, match=r"waiting for mode 7 .*in mode \d"):
        robot.wait_for(lambda s: s.mode == 7, 0.3, "mode 7")
    assert robot.wait_for(lambda s: s.mode >= 1, 0.3, "any mode").mode >= 1  # control


def test_no_server_is_unreachable() -> None:
    with Console(f"http://127.0.0.1:{free_port()}") as console, pytest.raises(Unreachable):
        console.robots()
    with pytest.raises(ValueError, match="must start with http"):
        Console("127.0.0.1:8000")


def test_status_mapping_of_the_answers_the_server_does_not_give_here() -> None:
    """Answers this server does not give here: another lease sentence, an unknown status."""
    assert isinstance(error_for(409, "robot 'hexapod' is leased to 'ui-1'"), LeaseHeld)
    assert isinstance(error_for(500, "boom"), ServerError)


def test_another_clients_lease_is_lease_held_naming_the_holder(hexapod_stack: Stack) -> None:
    with (
        Console(hexapod_stack.url, name="booth laptop") as holder_console,
        Console(hexapod_stack.url, name="ci script") as other_console,
    ):
        holder = holder_console.robot("hexapod")
        other = other_console.robot("hexapod")
        with holder.lease() as lease:
            assert lease.view()["you_hold"] is True
            with pytest.raises(
                LeaseHeld, match="'booth laptop' has control of 'hexapod'"
            ) as caught:
                other.teleop(forward_m_s=0.05)
            assert caught.value.status == 409
            holder.teleop(forward_m_s=0.05)  # control: the holder may drive
            time.sleep(2.5)  # past the 2 s timeout: the heartbeat keeps the lease
            assert not lease.lost.is_set()
            with pytest.raises(LeaseHeld):
                other.mode(1)
            with pytest.raises(LeaseHeld, match="'booth laptop' has control"):
                other.mission([(1.0, 0.0)], mode5=False)  # the mission routes are gated too
        other.teleop(forward_m_s=0.0)  # released: anyone may command again
