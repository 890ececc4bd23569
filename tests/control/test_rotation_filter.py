"""The rotation-command bound of thesis 5.1: no +max → −max flip in one step."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.control import RotationFilter, RotationFilterConfig
from robot_core.errors import ConfigError

configs = st.builds(
    RotationFilterConfig,
    max_yaw_rate_rad_s=st.floats(0.05, 3.0),
    max_yaw_accel_rad_s2=st.floats(0.05, 10.0),
    tau_s=st.floats(0.0, 1.0),
)
targets = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=300, deadline=None)
@given(configs, st.lists(st.tuples(targets, st.floats(1e-3, 0.5)), min_size=1, max_size=60))
def test_rate_and_magnitude_bound(config: RotationFilterConfig, inputs) -> None:
    f = RotationFilter(config)
    previous = f.value
    for target, dt in inputs:
        value = f.step(target, dt)
        assert abs(value - previous) <= config.max_yaw_accel_rad_s2 * dt * (1 + 1e-12) + 1e-15
        assert abs(value) <= config.max_yaw_rate_rad_s
        previous = value


def test_flip_takes_max_over_accel_seconds() -> None:
    cfg = RotationFilterConfig(max_yaw_rate_rad_s=0.5, max_yaw_accel_rad_s2=1.0, tau_s=0.0)
    f = RotationFilter(cfg)
    f.reset(0.5)
    values = [f.step(-0.5, 0.1) for _ in range(12)]
    assert values[0] == pytest.approx(0.4)
    assert values[9] == pytest.approx(-0.5)
    assert all(b <= a for a, b in itertools.pairwise(values))


def test_low_pass_converges_without_overshoot() -> None:
    f = RotationFilter(RotationFilterConfig(max_yaw_accel_rad_s2=100.0, tau_s=0.3))
    values = [f.step(0.3, 0.1) for _ in range(60)]
    assert values[0] == pytest.approx(0.3 * (1 - math.exp(-1 / 3)))
    assert all(v <= 0.3 for v in values) and values[-1] == pytest.approx(0.3, abs=1e-6)


def test_invalid_config_and_dt() -> None:
    for kwargs in ({"max_yaw_rate_rad_s": 0.0}, {"max_yaw_accel_rad_s2": -1.0}, {"tau_s": -0.1}):
        with pytest.raises(ConfigError):
            RotationFilterConfig(**kwargs)
    with pytest.raises(ValueError):
        RotationFilter().step(0.1, 0.0)
