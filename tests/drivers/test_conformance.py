"""The one Hardware conformance checker, run against the dynamixel backend on an emulated bus."""

from __future__ import annotations

import pytest

from tests.drivers.conftest import CONFIG, Rig
from tests.hardware.conformance import CHECKS


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
def test_dynamixel_conformance(rig: Rig, check) -> None:
    check(rig.factory(), CONFIG)
