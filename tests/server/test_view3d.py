import math

import numpy as np
import pytest

from hexapod.server.view3d import (
    TIBIA_CONTACT_RGB,
    TIBIA_RGB,
    body_pose,
    leg_segments,
    quaternion_wxyz,
)
from robot_core.config import RobotConfig
from robot_core.kinematics.body import BodyKinematics
from robot_core.messages import Pose2D
from tests.bus.fakes import make_state


def test_eighteen_segments_posed_from_the_joint_angles() -> None:
    kinematics = BodyKinematics(RobotConfig())
    state = make_state()
    points, colors = leg_segments(kinematics, state)
    assert points.shape == (18, 2, 3) and colors.shape == (18, 2, 3)
    feet = kinematics.fk(np.asarray(state.joint_positions_rad))
    # The end of each tibia segment is the foot the kinematics puts there.
    assert np.allclose(points[2::3, 1], feet, atol=1e-6)
    # Segments chain: each starts where the previous one ended.
    assert np.allclose(points[0::3, 1], points[1::3, 0]) and np.allclose(
        points[1::3, 1], points[2::3, 0]
    )
    contacts = state.foot_contacts
    for leg in range(6):
        expected = TIBIA_CONTACT_RGB if contacts[leg] else TIBIA_RGB
        assert tuple(colors[3 * leg + 2, 0]) == expected


def test_body_pose_prefers_ground_truth_and_falls_back_to_odometry() -> None:
    state = make_state(x_m=0.7)
    position, wxyz = body_pose(state, 0.09)
    assert position == (0.7, 0.0, 0.1) and wxyz == (1.0, 0.0, 0.0, 0.0)
    import msgspec

    odom_only = msgspec.structs.replace(
        state, pose_truth=None, pose_odom=Pose2D(1.0, 2.0, math.pi / 2)
    )
    position, wxyz = body_pose(odom_only, 0.09)
    assert position == (1.0, 2.0, 0.09)
    assert np.allclose(wxyz, (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)))


def test_quaternion_matches_rotation_rpy() -> None:
    from robot_core.rotations import rotation_rpy

    roll, pitch, yaw = 0.3, -0.2, 1.1
    w, x, y, z = quaternion_wxyz(roll, pitch, yaw)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    assert np.allclose(R, rotation_rpy(roll, pitch, yaw))


# --- clicks on the floor: who may command ---------------------------------------------------


class _Reply:
    ok = True
    reason = ""


class _FakeConsole:
    def __init__(self) -> None:
        from hexapod.server.validation import Limits

        self.sent: list[object] = []
        self.limits = Limits.from_config(RobotConfig())

    def request(self, robot_id: str, command: object) -> _Reply:
        self.sent.append(command)
        return _Reply()


class _FakeDirectory:
    def next_seq(self) -> int:
        return 1

    def online(self) -> list[str]:
        return ["hexapod"]


class _FakeClient:
    def __init__(self) -> None:
        self.notes: list[str] = []

    def add_notification(self, title: str, body: str, **_: object) -> None:
        self.notes.append(body)


def _view(leases: object, token_required: bool) -> tuple[object, _FakeConsole]:
    from hexapod.server.view3d import View3D

    view = object.__new__(View3D)  # no Viser server: only the click path is exercised
    console = _FakeConsole()
    view.__dict__.update(
        _console=console,
        _directory=_FakeDirectory(),
        _leases=leases,
        _token_required=token_required,
        _drafts={},
        click_tool="goal",
    )
    return view, console


class _Click:
    """A click on the floor at (1.0, 0.5), as Viser reports it."""

    ray_origin = (1.0, 0.5, 1.0)
    ray_direction = (0.0, 0.0, -1.0)

    def __init__(self, client: _FakeClient) -> None:
        self.client = client


def test_a_3d_click_commands_only_while_nobody_holds_control_on_a_loopback_bind(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import hexapod.server.view3d as view3d
    from hexapod.server.lease import LeaseBook
    from robot_core.config import LeaseConfig

    monkeypatch.setattr(view3d, "run_in_thread", lambda act, *args: act(*args))
    leases = LeaseBook(LeaseConfig())
    view, console = _view(leases, token_required=False)
    client = _FakeClient()
    view._on_click(_Click(client))  # type: ignore[attr-defined]
    assert len(console.sent) == 1 and not client.notes  # control: free lease, loopback

    booth = leases.register("booth laptop", 0.0)
    leases.take("hexapod", booth.client_id, 0.0)
    view._on_click(_Click(client))  # type: ignore[attr-defined]
    assert len(console.sent) == 1, "a watcher's 3D click reached the robot past the lease"
    assert "'booth laptop' has control of 'hexapod'" in client.notes[-1]
    view._on_shift_click(_Click(client))  # type: ignore[attr-defined]
    assert not view._drafts, "a watcher's shift-click drafted a waypoint"  # type: ignore[attr-defined]

    leases.release("hexapod", booth.client_id)
    off_localhost, console = _view(leases, token_required=True)
    off_localhost._on_click(_Click(client))  # type: ignore[attr-defined]
    assert console.sent == [] and "access token" in client.notes[-1]


def test_a_mission_draft_keeps_the_click_order_and_closes_its_route_when_looping() -> None:
    from hexapod.server.mission_api import MAX_WAYPOINTS
    from hexapod.server.view3d_draft import MissionDraft

    draft = MissionDraft()
    assert [draft.add(p) for p in ((1.0, 0.0), (1.0, 1.0), (0.0, 1.0))] == [1, 2, 3]
    assert draft.route() == [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    draft.loop = True
    assert draft.route()[-1] == (1.0, 0.0)
    full = MissionDraft(waypoints=[(0.0, 0.0)] * MAX_WAYPOINTS)
    with pytest.raises(ValueError, match="at most"):
        full.add((1.0, 1.0))


def test_starting_a_3d_mission_draft_sends_its_waypoints_only_while_nobody_has_control() -> None:
    from hexapod.server.lease import LeaseBook
    from hexapod.server.view3d_draft import MissionDraft
    from robot_core.config import LeaseConfig

    leases = LeaseBook(LeaseConfig())
    view, console = _view(leases, token_required=False)
    client = _FakeClient()
    draft = MissionDraft(waypoints=[(1.0, 0.0), (1.0, 1.0)], loop=True)
    assert view._start_mission(client, draft)  # type: ignore[attr-defined]
    (sent,) = console.sent
    assert sent.waypoints_xy_m == ((1.0, 0.0), (1.0, 1.0)) and sent.loop  # type: ignore[attr-defined]

    booth = leases.register("booth laptop", 0.0)
    leases.take("hexapod", booth.client_id, 0.0)
    assert not view._start_mission(client, draft)  # type: ignore[attr-defined]
    assert len(console.sent) == 1 and "'booth laptop' has control" in client.notes[-1]
