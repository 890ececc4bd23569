"""Several robots in one PyBullet world (:mod:`sim.shared`): they see each other, in lockstep.

The must-show: robot B stands in robot A's way and A's own map (built from A's depth camera
and A's odometry, in A's start frame) marks occupied cells where B truly is. The control is the
default set-up, each robot in its own world, where A's map stays empty.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Sequence

import numpy as np
import pytest

from hexapod.sim.backend import create_hardware, sim_plugins
from hexapod.sim.hardware import SimHardware
from hexapod.sim.shared import SharedWorld
from hexapod.sim.start_poses import StartPose, row_starts
from robot_core.bus.scene import scene_info
from robot_core.config import RobotConfig, with_ideal_sensors
from robot_core.errors import ConfigError, HardwareError
from robot_core.hardware import Hardware, JointCommand
from robot_core.kinematics import standing_joint_angles
from robot_core.mapping.grid import CellState
from robot_core.messages import TeleopCommand
from robot_core.runtime.core import RobotCore

CONFIG = with_ideal_sensors(RobotConfig())
A_START = StartPose(0.2, -0.3, 0.3)
B_AHEAD_M = 1.4
"""B stands this far ahead of A, on A's heading (inside the camera's 0.8–3.5 m range)."""
NEAR_B_M = 0.35
"""A cell belongs to B if its centre is this close to B's body centre (footprint ≈ 0.5 m)."""


def _config(robot_id: str) -> RobotConfig:
    return dataclasses.replace(CONFIG, robot_id=robot_id)


def _run(cores: Sequence[RobotCore], ticks: int) -> None:
    """Tick every core ``ticks`` times, each on its own thread (as their loops do)."""
    errors: list[BaseException] = []

    def run(core: RobotCore) -> None:
        try:
            for _ in range(ticks):
                core.tick()
        except BaseException as exc:  # re-raised below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(c,)) for c in cores]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not errors, errors
    assert not any(t.is_alive() for t in threads), "a robot hung at the gate"


def _occupied_xy(core: RobotCore) -> np.ndarray:
    """Centres (m, the robot's start frame) of the occupied cells of its map."""
    assert core.world is not None
    occ = core.world.occupancy_states()
    res = CONFIG.perception.mapping.occupancy.resolution_m
    lo = -0.5 * occ.shape[0] * res
    ix, iy = np.nonzero(occ == CellState.OCCUPIED)
    return np.stack([lo + (ix + 0.5) * res, lo + (iy + 0.5) * res], axis=1)


def _a_map_with_b(shared: bool) -> tuple[np.ndarray, tuple[float, float]]:
    """A (camera) and B (no camera) stand for 1.5 s; A's occupied cells and B's true xy in
    A's start frame. ``shared=False`` is the control: each in its own world."""
    b_world = StartPose(*A_START.to_world(B_AHEAD_M, 0.0), math.pi)
    ca, cb = _config("a"), _config("b")
    world = SharedWorld(CONFIG, "empty", gate_timeout_s=30.0) if shared else None
    hardware: list[Hardware]
    if world is not None:
        ha = world.add_robot(ca, A_START, sim_plugins(ca), seed=0)
        hb = world.add_robot(cb, b_world, sim_plugins(cb, camera=False), seed=1)
        hardware = [ha, hb]
    else:
        hardware = [create_hardware(ca, "empty", seed=0), create_hardware(cb, "empty", seed=1)]
    cores = [RobotCore(ca, hardware[0]), RobotCore(cb, hardware[1])]
    try:
        for core in cores:
            core.reset(seed=0)
        _run(cores, 60)
        b_truth = hb.link_positions_m()["body"] if world is not None else None
        b_in_a = A_START.to_start(*b_world.to_world(0.0, 0.0))
        if b_truth is not None:  # the body really is where it was put
            assert A_START.to_start(float(b_truth[0]), float(b_truth[1])) == pytest.approx(
                b_in_a, abs=0.03
            )
        return _occupied_xy(cores[0]), b_in_a
    finally:
        for core in cores:
            core.close()
        if world is not None:
            world.close()


def test_robot_b_in_a_way_is_marked_on_a_map_where_b_truly_is() -> None:
    occupied, (bx, by) = _a_map_with_b(shared=True)
    near = np.hypot(occupied[:, 0] - bx, occupied[:, 1] - by) <= NEAR_B_M
    assert int(near.sum()) >= 10, f"A's map marks {int(near.sum())} cells on B at ({bx}, {by})"
    # The scene is empty: every occupied cell is B (none is made up elsewhere).
    assert near.all(), occupied[~near]


def test_control_robots_in_their_own_worlds_do_not_see_each_other() -> None:
    occupied, (bx, by) = _a_map_with_b(shared=False)
    near = np.hypot(occupied[:, 0] - bx, occupied[:, 1] - by) <= NEAR_B_M
    assert int(near.sum()) == 0
    assert len(occupied) == 0


def test_ground_truth_and_scene_are_in_each_robots_start_frame() -> None:
    start = StartPose(1.0, 0.5, math.pi / 2)
    config = _config("a")
    with SharedWorld(CONFIG, "room") as world:
        robot = world.add_robot(config, start, sim_plugins(config, camera=False, fsr=False))
        frame = robot.step(JointCommand(0.0, standing_joint_angles(config)))
        assert frame.ground_truth is not None
        x, y, _ = frame.ground_truth.position_m
        assert (x, y) == pytest.approx((0.0, 0.0), abs=0.02)
        world_xy = robot.link_positions_m()["body"][:2]
        assert tuple(world_xy) == pytest.approx((1.0, 0.5), abs=0.02)
        # The room's box_a is at (1.4, 0.5) in the world: 0.4 m ahead... of a robot facing +y,
        # so at (0, -0.4) in its start frame.
        box = next(b for b in robot.scene.boxes if b.name == "box_a")
        assert box.center_m[:2] == pytest.approx((0.0, -0.4), abs=1e-9)
        # A box dropped in the robot's frame lands in the world where that frame says.
        robot.add_box("dropped", (1.0, 0.0, 0.1), (0.2, 0.2, 0.2))
        assert world.world.box("dropped").center_m[:2] == pytest.approx((1.0, 1.5), abs=1e-9)
        assert robot.start_pose_world == (1.0, 0.5, math.pi / 2)
        # What robot-core publishes for it: the scene in its frame, placed in the world.
        message = scene_info(robot, "a")
        assert message is not None and message.start_pose_world == (1.0, 0.5, math.pi / 2)
        assert {b.name for b in message.boxes} >= {"box_a", "dropped"}
    # The control: a robot alone in its world says nothing of a shared one.
    with create_hardware(config, "room", camera=False, fsr=False) as alone:
        message = scene_info(alone, "a")
        assert message is not None and message.start_pose_world is None


def _standing(count: int, gate_timeout_s: float = 30.0) -> tuple[SharedWorld, list[Hardware]]:
    world = SharedWorld(CONFIG, "empty", gate_timeout_s=gate_timeout_s)
    robots: list[Hardware] = []
    for k, start in enumerate(row_starts(count)):
        config = _config(f"r{k}")
        robots.append(world.add_robot(config, start, sim_plugins(config, camera=False), seed=k))
    return world, robots


def test_the_gate_steps_the_world_once_per_tick_for_everyone() -> None:
    world, robots = _standing(2)
    q = standing_joint_angles(CONFIG)
    with world:
        done = threading.Event()
        stamps: list[float] = []

        def other() -> None:
            for _ in range(5):
                robots[1].step(JointCommand(0.0, q))
            done.set()

        thread = threading.Thread(target=other)
        thread.start()
        for _ in range(5):
            stamps.append(robots[0].step(JointCommand(0.0, q)).stamp_s)
        thread.join(timeout=10)
        assert done.is_set()
        assert world.left_behind == 0
        assert world.time_s == pytest.approx(
            5 * CONFIG.gait.period_s + 2 * CONFIG.sim.settle_s, abs=2 * CONFIG.gait.period_s
        )
        assert stamps == pytest.approx([CONFIG.gait.period_s * (k + 1) for k in range(5)])


def test_a_robot_that_does_not_come_is_left_behind_and_a_closed_one_is_not_waited_for() -> None:
    world, robots = _standing(2, gate_timeout_s=0.2)
    q = JointCommand(0.0, standing_joint_angles(CONFIG))
    with world:
        robots[0].step(q)  # robots[1] never steps: the gate times out
        assert world.left_behind == 1
        robots[1].close()
        robots[0].step(q)  # alone now: no wait
        assert world.left_behind == 1
        assert world.robots == (robots[0],)
        with pytest.raises(HardwareError):
            robots[1].step(q)


def test_one_robot_respawns_while_the_other_goes_on_stepping() -> None:
    world, (a, b) = _standing(2)
    q = JointCommand(0.0, standing_joint_angles(CONFIG))
    with world:
        b_stamps: list[float] = []

        def other() -> None:
            for _ in range(20):
                b_stamps.append(b.step(q).stamp_s)

        thread = threading.Thread(target=other)
        thread.start()
        for _ in range(5):
            a.step(q)
        frame = a.reset(standing_joint_angles(CONFIG))
        assert frame.stamp_s == 0.0  # a's clock restarts; b's does not
        for _ in range(15):
            frame = a.step(q)
        thread.join(timeout=30)
        assert b_stamps == pytest.approx([CONFIG.gait.period_s * (k + 1) for k in range(20)])
        assert world.left_behind == 0
        assert frame.ground_truth is not None
        assert frame.ground_truth.position_m[:2] == pytest.approx((0.0, 0.0), abs=0.02)


def test_a_robot_with_other_rates_is_refused_by_name() -> None:
    other = dataclasses.replace(CONFIG, sim=dataclasses.replace(CONFIG.sim, physics_rate_hz=480.0))
    with SharedWorld(CONFIG, "empty") as world, pytest.raises(ConfigError, match="physics_rate"):
        world.add_robot(other, StartPose())


def _walk_towards_b(shared: bool) -> tuple[set[str], float]:
    """A walks 0.4 m towards B, who stands 0.55 m ahead; A's non-foot contacts and how far B
    was pushed (m). ``shared=False``: the control, each in its own world."""
    ca, cb = _config("a"), _config("b")
    b_start = StartPose(0.55, 0.0, 0.0)
    world = SharedWorld(CONFIG, "empty", gate_timeout_s=30.0) if shared else None
    ha: SimHardware
    hb: SimHardware
    if world is not None:
        ha = world.add_robot(ca, StartPose(), sim_plugins(ca, camera=False), seed=0)
        hb = world.add_robot(cb, b_start, sim_plugins(cb, camera=False), seed=1)
    else:
        ha = create_hardware(ca, "empty", seed=0, camera=False)
        hb = create_hardware(cb, "empty", seed=1, camera=False)
    a, b = RobotCore(ca, ha), RobotCore(cb, hb)
    touched: set[str] = set()
    try:
        a.reset(seed=0)
        b.reset(seed=1)
        b_before = hb.link_positions_m()["body"].copy()

        def drive() -> None:
            for k in range(160):
                a.submit(TeleopCommand(forward_m_s=0.1, ttl_s=0.5, seq=k + 1, source="test"))
                a.tick()
                assert a.frame is not None and a.frame.ground_truth is not None
                touched.update(a.frame.ground_truth.non_foot_contacts)

        def stand() -> None:
            for _ in range(160):
                b.tick()

        threads = [threading.Thread(target=drive), threading.Thread(target=stand)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        pushed_m = float(np.linalg.norm(hb.link_positions_m()["body"][:2] - b_before[:2]))
    finally:
        a.close()
        b.close()
        if world is not None:
            world.close()
    return touched, pushed_m


def test_contacts_between_robots_are_real() -> None:
    touched, pushed_m = _walk_towards_b(shared=True)
    assert touched, "A never touched B"
    assert pushed_m > 0.01, f"B moved {pushed_m:.3f} m"
    # Control: the same walk with each robot in its own world touches nothing, moves nobody.
    touched, pushed_m = _walk_towards_b(shared=False)
    assert touched == set()
    assert pushed_m < 0.005


def test_row_starts_alternate_left_and_right() -> None:
    starts = row_starts(4, spacing_m=0.5)
    assert [(s.x_m, s.y_m) for s in starts] == [(0, 0), (0, 0.5), (0, -0.5), (0, 1.0)]
    with pytest.raises(ConfigError):
        row_starts(0)
    with pytest.raises(ConfigError):
        row_starts(2, spacing_m=0.0)


def test_start_pose_transforms_are_inverse() -> None:
    start = StartPose(1.0, -2.0, 0.7)
    x, y = start.to_world(0.3, 0.4)
    assert start.to_start(x, y) == pytest.approx((0.3, 0.4))
    assert start.to_world(0.0, 0.0) == pytest.approx((1.0, -2.0))
    assert StartPose(0, 0, math.pi / 2).to_world(1.0, 0.0) == pytest.approx((0.0, 1.0))


def test_the_hosts_default_spacing_is_the_sims() -> None:
    from hexapod.shared_world import DEFAULT_SPACING_M
    from hexapod.sim.start_poses import DEFAULT_SPACING_M as SIM_SPACING_M

    assert DEFAULT_SPACING_M == SIM_SPACING_M
