"""The robot-core node and the console directory, in one process over a real Zenoh link."""

from __future__ import annotations

import time

import zenoh

from robot_core import codec, keys
from robot_core.bus.node import RobotNode
from robot_core.bus.remote import RobotDirectory
from robot_core.bus.scene import scene_message
from robot_core.messages import Event, ModeCommand, SceneBox, SceneInfo, TeleopCommand
from tests.bus.fakes import RecordingSink, make_state
from tests.processes import wait_for


class _Box:
    name = "crate"
    center_m = (1.0, 0.5, 0.1)
    size_m = (0.3, 0.2, 0.2)
    yaw_rad = 0.5
    color = (1.0, 0.5, 0.0, 1.0)


class _Scene:
    name = "test"
    boxes = (_Box(),)


def test_state_events_scene_and_liveliness_reach_the_console(
    robot_session: zenoh.Session, console_session: zenoh.Session
) -> None:
    directory = RobotDirectory(console_session)
    sink = RecordingSink()
    scene = scene_message(_Scene(), "r1")
    node = RobotNode(robot_session, "r1", sink, scene)
    try:
        wait_for(lambda: directory.is_online("r1"), 5.0, "r1 online")
        before = time.time()

        def publish_until_seen() -> bool:
            node.on_tick(
                make_state("r1", seq=7, x_m=0.3), [Event(robot_id="r1", kind="mode", text="hi")]
            )
            sample = directory.latest("r1")
            return (
                sample is not None
                and directory.scene("r1") is not None
                and bool(directory.events("r1"))
            )

        wait_for(publish_until_seen, 5.0, "state, scene and event", poll_s=0.05)
        sample = directory.latest("r1")
        assert sample is not None
        assert sample.state.pose_odom.x_m == 0.3
        assert (
            sample.published_wall_s is not None and before <= sample.published_wall_s <= time.time()
        )
        assert directory.events("r1")[0].text == "hi"
        got = directory.scene("r1")
        assert got is not None and got.boxes == (
            SceneBox("crate", (1.0, 0.5, 0.1), (0.3, 0.2, 0.2), 0.5, (255, 128, 0)),
        )
    finally:
        node.close()
    wait_for(lambda: not directory.is_online("r1"), 3.0, "r1 offline after the node closed")
    directory.close()


def test_commands_are_decoded_and_handed_to_the_loop(
    robot_session: zenoh.Session, console_session: zenoh.Session
) -> None:
    directory = RobotDirectory(console_session)
    sink = RecordingSink()
    node = RobotNode(robot_session, "r2", sink)
    try:
        wait_for(lambda: directory.is_online("r2"), 5.0, "r2 online")
        teleop = TeleopCommand(forward_m_s=0.05, ttl_s=0.3, seq=directory.next_seq())
        wait_for(lambda: (directory.send("r2", teleop), sink.arrived.wait(0.1))[1], 5.0, "teleop")
        directory.send("r2", ModeCommand(mode=3, seq=directory.next_seq()))
        wait_for(lambda: any(isinstance(c, ModeCommand) for c in sink.commands), 3.0, "mode")
        assert sink.commands[0] == teleop
        assert [c.mode for c in sink.commands if isinstance(c, ModeCommand)] == [3]
    finally:
        node.close()
        directory.close()


def test_an_undecodable_command_is_refused_with_an_event_and_never_submitted(
    robot_session: zenoh.Session, console_session: zenoh.Session
) -> None:
    directory = RobotDirectory(console_session)
    sink = RecordingSink()
    node = RobotNode(robot_session, "r3", sink)
    try:
        wait_for(lambda: directory.is_online("r3"), 5.0, "r3 online")
        bad = codec.encode(ModeCommand(mode=2))  # a mode command on the teleop key

        def refused() -> bool:
            console_session.put(keys.cmd_teleop("r3"), bad)
            return any(e.kind == "refused" for e in directory.events("r3"))

        wait_for(refused, 5.0, "a refused event", poll_s=0.1)
        assert "TeleopCommand" in directory.events("r3")[-1].text
        assert sink.commands == []
    finally:
        node.close()
        directory.close()


def test_scene_message_floor_holds_every_box() -> None:
    info: SceneInfo = scene_message(_Scene(), "r")
    side = info.floor_size_m[0]
    assert side >= 4.0 and side / 2 >= 1.0 + 0.15
    assert codec.decode(codec.encode(info), SceneInfo) == info
