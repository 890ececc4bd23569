"""The ``dynamixel`` hardware backend: 18 AX-12A servos on a protocol 1.0 bus (dynamixel-sdk)."""
