"""Typed errors of robot-core. Each says what was wrong in its message."""

from __future__ import annotations


class HexapodError(Exception):
    """Base of every error this project raises on purpose."""


class ConfigError(HexapodError, ValueError):
    """A configuration value is missing, unknown or out of range."""


class UnreachableTarget(HexapodError, ValueError):
    """Inverse kinematics has no solution for the requested foot position."""

    def __init__(self, message: str, leg: int | None = None) -> None:
        super().__init__(message)
        self.leg = leg


class JointLimitViolation(HexapodError, ValueError):
    """A joint command lies outside the joint's limits (it never reaches a motor)."""


class InvalidCommand(HexapodError, ValueError):
    """A command from a user or the bus is malformed or out of range."""


class EStopLatched(InvalidCommand):
    """A command that would change what the robot does, refused while the e-stop is latched
    (ISO 13850: nothing but a release acts on a latched e-stop; the console answers 409)."""


class HardwareError(HexapodError, RuntimeError):
    """A hardware backend failed or cannot be loaded."""
