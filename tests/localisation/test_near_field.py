"""The blocked-view cue: a box inside the blind zone blanks the floor the camera always sees."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

from robot_core.localisation.near_field import blocked_share, expected_floor_mask
from robot_core.perception import BodyPose, CameraConfig
from robot_core.perception.synthetic_depth import Box, render_depth

CAMERA = CameraConfig()
BODY_HEIGHT_M = 0.09
MASK = expected_floor_mask(CAMERA, BODY_HEIGHT_M)


def _depth(*boxes: Box) -> npt.NDArray[np.float32]:
    pose = BodyPose(z_m=BODY_HEIGHT_M)
    return render_depth(CAMERA, pose.T_world_body() @ CAMERA.T_body_camera(), boxes)


def test_the_mask_is_a_band_of_floor_ahead() -> None:
    assert MASK.sum() > 500
    rows = MASK.any(axis=1).nonzero()[0]
    assert rows[-1] < CAMERA.height_px - 1  # the nearest floor (< 0.8 m) is not in it


def test_open_floor_is_not_blocked() -> None:
    assert blocked_share(_depth(), MASK) < 0.05


@pytest.mark.parametrize("ahead_m", [0.45, 0.5, 0.6])
def test_a_box_in_the_blind_zone_blocks_the_view(ahead_m: float) -> None:
    box = Box((ahead_m, 0.0, 0.1), (0.15, 0.15, 0.1))
    assert blocked_share(_depth(box), MASK) > 0.8


def test_control_a_box_beyond_the_blind_zone_is_seen_not_blocking() -> None:
    box = Box((1.3, 0.0, 0.1), (0.15, 0.15, 0.1))
    assert blocked_share(_depth(box), MASK) < 0.2
