"""Backend lookup by name through the ``hexapod.hardware`` entry-point group.

robot-core never imports a backend package: ``sim`` (PyBullet) and ``fake`` (in memory) are
found by name, so a real PhantomX driver is one more entry point in another package.
A factory takes ``(config, **options)`` and returns a :class:`~robot_core.hardware.Hardware`.
"""

from __future__ import annotations

from importlib.metadata import entry_points
from typing import Any

from robot_core.config import RobotConfig
from robot_core.errors import HardwareError
from robot_core.hardware.interface import Hardware

GROUP = "hexapod.hardware"


def available_backends() -> list[str]:
    """Names of the installed hardware backends."""
    return sorted(ep.name for ep in entry_points(group=GROUP))


def create_hardware(name: str, config: RobotConfig, **options: Any) -> Hardware:
    """Load backend ``name`` and build it for ``config``."""
    matches = [ep for ep in entry_points(group=GROUP) if ep.name == name]
    if not matches:
        known = ", ".join(available_backends()) or "none (is the project installed?)"
        raise HardwareError(f"unknown hardware backend {name!r}; installed: {known}")
    factory = matches[0].load()
    hardware = factory(config, **options)
    if not isinstance(hardware, Hardware):
        raise HardwareError(f"backend {name!r} returned {type(hardware).__name__}, not Hardware")
    return hardware
