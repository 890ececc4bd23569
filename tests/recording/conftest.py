"""Recordings made in-process for the replay tests (fast: the sim without the camera)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hexapod.recording.in_process import CoreFeed
from hexapod.recording.recorder import Recorder
from hexapod.scenarios.harness import Driver, simulated_robot
from hexapod.scenarios.harness import Recorder as Samples
from hexapod.sim.model import robot_urdf
from robot_core.config import RobotConfig
from robot_core.messages import ModeCommand

WALK_S = 4.0
FORWARD_M_S = 0.1


def record_walk(path: Path, seconds: float = WALK_S, camera: bool = False) -> Path:
    """A recording of the robot walking straight ahead in mode 1 for ``seconds``."""
    config = RobotConfig()
    with (
        simulated_robot("empty", 0, config, camera=camera) as core,
        Recorder(config, path, urdf=robot_urdf(config), metadata={"source": "test"}) as recorder,
    ):
        CoreFeed(recorder).attach(core)
        core.submit(ModeCommand(mode=1))
        Driver(core, Samples()).for_seconds(seconds, forward=FORWARD_M_S)
    return path


@pytest.fixture(scope="session")
def walk_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_walk(tmp_path_factory.mktemp("walk") / "walk.mcap")
