"""The pure parts of the fleet: the overview's trail and the demo's command lines."""

from __future__ import annotations

import argparse

import pytest

from hexapod.fleet import MAX_ROBOTS, fleet_commands, robot_ids
from hexapod.launcher import add_demo_arguments, demo_commands
from hexapod.server.fleet import Trail


def test_trail_keeps_points_a_step_apart_and_only_the_newest() -> None:
    trail = Trail(step_m=0.1, max_points=3)
    assert trail.add(0.0, 0.0)
    assert not trail.add(0.05, 0.0)  # closer than a step: dropped
    assert trail.add(0.15, 0.0)
    assert trail.add(0.3, 0.0)
    assert trail.add(0.45, 0.0)
    assert trail.points() == [(0.15, 0.0), (0.3, 0.0), (0.45, 0.0)]


def test_a_bad_trail_is_refused() -> None:
    with pytest.raises(ValueError, match="step_m > 0"):
        Trail(step_m=0.0)


def test_robot_ids_of_a_demo_fleet() -> None:
    assert robot_ids(3, None) == ["robot-1", "robot-2", "robot-3"]
    assert robot_ids(2, "ant") == ["ant-1", "ant-2"]
    assert robot_ids(1, "solo") == ["solo"]
    with pytest.raises(ValueError, match=f"1..{MAX_ROBOTS}"):
        robot_ids(0, None)


def _demo_args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_demo_arguments(parser)
    args = parser.parse_args(list(argv))
    args.port, args.viser_port, args.zenoh_port = 8000, 8080, 7447
    return args


def test_demo_with_three_robots_runs_a_router_three_clients_and_the_server() -> None:
    commands = fleet_commands(_demo_args("--robots", "3", "--hardware", "fake"))
    names = [name for name, _ in commands]
    assert names == ["router", "robot-core robot-1", "robot-core robot-2", "robot-core robot-3",
                     "server"]  # fmt: skip
    for _, command in commands[1:]:
        assert command[command.index("--mode") + 1] == "client"
        assert command[command.index("--connect") + 1] == "tcp/127.0.0.1:7447"
    assert commands[0][1][-2:] == ["--listen", "tcp/127.0.0.1:7447"]


def test_demo_with_one_robot_is_unchanged() -> None:
    commands = demo_commands(_demo_args())
    assert [name for name, _ in commands] == ["robot-core", "server"]
    assert "--mode" not in commands[0][1] and "--listen" in commands[0][1]


def test_demo_with_a_shared_world_runs_one_world_process_for_all_robots() -> None:
    commands = fleet_commands(_demo_args("--robots", "3", "--shared-world", "--no-camera"))
    assert [name for name, _ in commands] == ["router", "world", "server"]
    world = commands[1][1]
    assert world[world.index("-m") + 1] == "hexapod.shared_world"
    assert world[world.index("--robot-ids") + 1] == "robot-1,robot-2,robot-3"
    assert world[world.index("--mode") + 1] == "client"
    assert "--no-camera" in world
    # The control: without the flag, one robot-core process per robot.
    names = [name for name, _ in fleet_commands(_demo_args("--robots", "3"))]
    assert names.count("world") == 0 and len(names) == 5


def test_a_shared_world_needs_the_sim() -> None:
    with pytest.raises(ValueError, match="--shared-world needs --hardware sim"):
        fleet_commands(_demo_args("--robots", "2", "--shared-world", "--hardware", "fake"))


def test_the_worlds_robot_ids_are_checked() -> None:
    from hexapod.shared_world import parse_robot_ids

    assert parse_robot_ids("a, b,c") == ["a", "b", "c"]
    with pytest.raises(ValueError, match="more than once"):
        parse_robot_ids("a,b,a")
    with pytest.raises(ValueError, match="non-empty"):
        parse_robot_ids("a,,b")


def test_placement_of_a_robot_of_a_shared_world_in_the_reference_robots_frame() -> None:
    import math

    from hexapod.server.placement import Placement, placement

    # Each in its own world: nothing to place (the control).
    assert placement(None, (0.0, 0.8, 0.0)) is None
    assert placement((0.0, 0.0, 0.0), None) is None
    # The reference itself: identity.
    assert placement((1.0, 2.0, 0.5), (1.0, 2.0, 0.5)) == Placement(0.0, 0.0, 0.0)
    # Reference at (1, 0) facing +y; the other at (1, 2) facing -x: 2 m ahead, turned +90°.
    placed = placement((1.0, 0.0, math.pi / 2), (1.0, 2.0, math.pi))
    assert placed is not None
    assert (placed.x_m, placed.y_m, placed.yaw_rad) == pytest.approx((2.0, 0.0, math.pi / 2))
    # A point 1 m ahead of the other robot is then 2 m ahead and 1 m left of the reference.
    assert placed.point((1.0, 0.0, 0.1)) == pytest.approx((2.0, 1.0, 0.1))
    w, x, y, z = placed.orientation((1.0, 0.0, 0.0, 0.0))
    assert (w, x, y, z) == pytest.approx((math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)))
