"""blind-zone's scoring (issue 14 item 3): its "backed off" criterion can fail."""

from __future__ import annotations

import math

import pytest

from hexapod.scenarios.blind_zone import BlindRun, backward_m, score


def _criterion(run: BlindRun, prefix: str) -> bool:
    _, criteria = score(run)
    (found,) = [c for c in criteria if c.name.startswith(prefix)]
    return found.passed


@pytest.mark.parametrize(
    ("to_xy", "expected_m"),
    [((-0.1, 0.0), 0.1), ((0.1, 0.0), -0.1), ((0.0, 0.3), 0.0), ((-0.06, 0.08), 0.06)],
)
def test_backward_is_the_motion_against_the_heading(
    to_xy: tuple[float, float], expected_m: float
) -> None:
    assert backward_m((0.0, 0.0), 0.0, to_xy) == pytest.approx(expected_m)
    # The same, turned: heading +90° (the body faces +y), the motion turned with it.
    turned = (-to_xy[1], to_xy[0])
    assert backward_m((0.0, 0.0), math.pi / 2, turned) == pytest.approx(expected_m)


def _bumped(backed_off_m: float) -> BlindRun:
    return BlindRun(
        contact_s=10.0,
        contact_xy=(0.5, 0.0),
        bump_s=10.4,
        bump_xy=(0.52, 0.0),
        backed_off_m=backed_off_m,
        reached_s=40.0,
        end_error_m=0.1,
        box_xy=(0.9, 0.0),
        drop_s=9.0,
    )


def test_a_step_back_passes() -> None:
    assert _criterion(_bumped(0.15), "backed off")


def test_control_a_robot_that_turns_away_and_walks_round_has_not_backed_off() -> None:
    """It ends far from the bump (the goal is 1.6 m away), which the old criterion, the most
    distance from the bump point over the whole run, counted as backing off."""
    assert not _criterion(_bumped(0.0), "backed off")
    assert not _criterion(_bumped(0.07), "backed off")


def test_control_no_bump_has_not_backed_off() -> None:
    run = _bumped(0.0)
    run.bump_s = run.bump_xy = None
    assert not _criterion(run, "backed off")
