"""The depth camera as a :mod:`sim.sensors` plug-in: :class:`sim.camera.DepthCamera` on the robot.

At the camera rate (``CameraConfig.rate_hz``, default 10 Hz: the reset frame and then every 4th
40 Hz control tick) the plug-in renders a frame from the body's camera mount and puts it in
that tick's :attr:`SensorFrame.depth <robot_core.hardware.SensorFrame.depth>`: a
:class:`~robot_core.hardware.DepthImage`, (H, W) float32 metres along the optical axis, 0 where
there is no return (out of range, nothing there, a shiny surface, a grazing angle), with its
capture stamp. Ticks without a new image carry ``depth = None``. Shiny surfaces come from the scene
(``Box.shiny``, ``Scene.shiny_floor``, also for boxes added at runtime), because PyBullet body
ids change on every reset; the other :class:`~sim.camera.DepthEffects` (noise, grazing
dropout) are passed in and reseeded from the simulator's seeded generator on every reset.
"""

from __future__ import annotations

import dataclasses

from hexapod.sim.camera import DepthCamera, DepthEffects
from hexapod.sim.sensors import NO_READINGS, Reading, SensorReadings, SimView
from robot_core.hardware import SensorFrame
from robot_core.perception import CameraConfig


class DepthSensor:
    """The body-mounted depth camera, rendered with PyBullet's TinyRenderer."""

    def __init__(
        self, config: CameraConfig | None = None, effects: DepthEffects | None = None
    ) -> None:
        self.config = config if config is not None else CameraConfig()
        self.effects = effects if effects is not None else DepthEffects()
        self._camera: DepthCamera | None = None
        self._shiny: frozenset[int] = frozenset()

    @property
    def provides(self) -> frozenset[Reading]:
        return frozenset({Reading.DEPTH})

    @property
    def camera(self) -> DepthCamera:
        """The camera of the current world (valid after the first reset)."""
        if self._camera is None:
            raise RuntimeError("the depth sensor has not been reset yet")
        return self._camera

    def reset(self, sim: SimView) -> None:
        """Mount a new camera on the rebuilt robot; first frame at the reset frame."""
        self._shiny = sim.world.shiny_body_ids()
        effects = dataclasses.replace(self.effects, shiny_body_ids=self._shiny)
        self._camera = DepthCamera(sim.client_id, sim.robot_id, self.config, effects)
        self._camera.reset(seed=int(sim.rng.integers(2**63)))

    def read(self, sim: SimView, frame: SensorFrame) -> SensorReadings:
        camera = self.camera
        shiny = sim.world.shiny_body_ids()
        if shiny != self._shiny:  # a shiny box was added or removed at runtime
            self._shiny = shiny
            camera.effects = dataclasses.replace(camera.effects, shiny_body_ids=shiny)
        image = camera.poll(frame.stamp_s)
        if image is None:
            return NO_READINGS
        return SensorReadings(depth=image)
