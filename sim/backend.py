"""The ``sim`` hardware backend factory (entry point ``hexapod.hardware: sim``)."""

from __future__ import annotations

from collections.abc import Sequence

from hexapod.sim.camera import DepthEffects
from hexapod.sim.depth import DepthSensor
from hexapod.sim.depth_process import ProcessDepthSensor
from hexapod.sim.fsr import FsrSensor
from hexapod.sim.hardware import SimHardware
from hexapod.sim.scenes import Scene
from hexapod.sim.sensors import SimSensor
from robot_core.config import RobotConfig
from robot_core.perception import CameraConfig


def create_hardware(
    config: RobotConfig,
    scene: str | Scene = "empty",
    sensors: Sequence[SimSensor] = (),
    seed: int | None = None,
    camera: bool = True,
    fsr: bool = True,
    camera_config: CameraConfig | None = None,
    depth_effects: DepthEffects | None = None,
    camera_process: bool = False,
) -> SimHardware:
    """A :class:`SimHardware` for ``config`` in ``scene`` (a registered name or a Scene).

    Built-in plug-ins: ``fsr`` adds the foot FSRs of ``config.fsr`` (:mod:`sim.fsr`; none if
    ``config.fsr.legs`` is empty); ``camera`` adds the depth camera (:mod:`sim.depth`) with
    ``camera_config`` (default: ``config.perception.camera``, the thesis's Xtion, 320×240 at
    10 Hz — the same model robot-core's perception assumes) and ``depth_effects`` (default:
    :func:`default_depth_effects`, the noise and dropouts of ``config.sim.noise``, or exact
    depth with ``config.sim.ideal_sensors``). ``camera=False`` saves ≈ 20 ms per camera
    frame. ``sensors`` are further plug-ins, read after these; ``seed`` seeds the first reset
    (later resets take their own seed). ``camera_process`` renders the camera in a process of
    its own (:mod:`sim.depth_process`: for real-time runs; frames arrive a tick or two late,
    with their capture stamp).
    """
    plugins = sim_plugins(
        config, sensors, camera, fsr, camera_config, depth_effects, camera_process
    )
    return SimHardware(config, scene=scene, sensors=plugins, seed=seed)


def sim_plugins(
    config: RobotConfig,
    sensors: Sequence[SimSensor] = (),
    camera: bool = True,
    fsr: bool = True,
    camera_config: CameraConfig | None = None,
    depth_effects: DepthEffects | None = None,
    camera_process: bool = False,
) -> list[SimSensor]:
    """The sensor plug-ins of :func:`create_hardware` (also for a robot of a shared world,
    :mod:`sim.shared`): the FSRs, the depth camera, then ``sensors``."""
    ideal = config.sim.ideal_sensors
    plugins: list[SimSensor] = []
    if fsr and config.fsr.legs:
        plugins.append(FsrSensor(config.fsr, config.sim.noise.fsr_gain_spread, ideal=ideal))
    if camera:
        effects = depth_effects if depth_effects is not None else default_depth_effects(config)
        camera_model = camera_config or config.perception.camera
        if camera_process:
            plugins.append(ProcessDepthSensor(config, camera_model, effects))
        else:
            plugins.append(DepthSensor(camera_model, effects))
    plugins.extend(sensors)
    return plugins


def default_depth_effects(config: RobotConfig) -> DepthEffects:
    """The depth camera's imperfections from ``config.sim.noise`` (none if ideal sensors)."""
    if config.sim.ideal_sensors:
        return DepthEffects()
    noise = config.sim.noise
    return DepthEffects(
        noise_coeff_per_m=noise.depth_noise_coeff_per_m,
        grazing_dropout_deg=noise.depth_grazing_dropout_deg,
    )
