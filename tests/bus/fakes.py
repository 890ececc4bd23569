"""Test doubles for the bus tests: a RobotState builder and a recording command sink."""

from __future__ import annotations

import threading
from concurrent.futures import Future

from robot_core.config import RobotConfig
from robot_core.kinematics.body import standing_joint_angles
from robot_core.messages import (
    MODE_BUTTONS,
    MODE_TITLES,
    Command,
    CommandReply,
    ImuState,
    ModeAvailability,
    Pose2D,
    Pose3D,
    RobotState,
    Twist2D,
)


def make_state(
    robot_id: str = "hexapod", seq: int = 1, x_m: float = 0.0, estop: bool = False
) -> RobotState:
    """A plausible standing RobotState at (x_m, 0)."""
    q = tuple(float(v) for v in standing_joint_angles(RobotConfig()))
    return RobotState(
        robot_id=robot_id,
        seq=seq,
        stamp_s=seq * 0.025,
        mode=1,
        mode_status="standing",
        modes=tuple(
            ModeAvailability(mode=int(m), button=b, title=MODE_TITLES[m], available=True)
            for m, b in MODE_BUTTONS.items()
        ),
        estop=estop,
        deadman_tripped=False,
        pose_odom=Pose2D(x_m, 0.0, 0.0),
        pose_truth=Pose3D(x_m, 0.0, 0.1, 0.0, 0.0, 0.0),
        joint_positions_rad=q,
        joint_targets_rad=q,
        foot_contacts=(True, False, True, False, True, False),
        foot_force_n=(3.0,) * 6,
        swinging_legs=(),
        imu=ImuState(0.0, 0.0, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)),
        command=Twist2D(),
        requested=Twist2D(),
        fallen=False,
        collisions=(),
        tick=seq,
    )


class RecordingSink:
    """Stands in for ControlLoop: records every command it is given; commands sent as queries
    are answered with ``reply`` (None: never answered, like a robot-core that hangs)."""

    def __init__(self) -> None:
        self.commands: list[Command] = []
        self.arrived = threading.Event()
        self.reply: CommandReply | None = CommandReply(ok=True)

    def submit(self, command: Command) -> None:
        self.commands.append(command)
        self.arrived.set()

    def submit_future(self, command: Command) -> Future[CommandReply]:
        self.submit(command)
        future: Future[CommandReply] = Future()
        if self.reply is not None:
            future.set_result(self.reply)
        return future
