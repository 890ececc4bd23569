"""Real-robot drivers: the Dynamixel AX-12A servo bus, foot sensors on the BeagleBone ADC, an
MPU-6050 IMU, an OpenNI2 depth camera, and an AX-12 bus emulator for tests.

This package knows only robot-core's contract (config, the hardware protocol and its types);
robot-core finds the ``dynamixel`` backend through the ``hexapod.hardware`` entry point.
"""
