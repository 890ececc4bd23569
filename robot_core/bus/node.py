"""The robot-core node: one robot's control loop on the bus.

It subscribes the robot's command keys, decodes each payload with the codec and hands the
command to :class:`~robot_core.runtime.loop.ControlLoop` (which validates and applies it on
its own thread at the next tick). Goal and sim-box commands arrive as *queries* and are
answered with a ``CommandReply`` once the loop applied or refused them. It publishes
``RobotState`` every tick (40 Hz), every ``Event``, the world model (map, navigation status,
depth preview; :mod:`robot_core.bus.world`) and — with a simulator — the scene about once a
second and whenever it changed; and it holds the robot's liveliness token while it runs.

Run it as ``python -m robot_core.bus.node`` or ``hexapod core``. SIGINT and SIGTERM stop the
loop; the Zenoh session is closed in ``finally`` so no Zenoh thread outlives the process.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Protocol

import msgspec
import zenoh

from robot_core import codec, keys
from robot_core.bus.remote import wall_stamp_attachment
from robot_core.bus.scene import scene_info
from robot_core.bus.session import (
    Endpoints,
    add_endpoint_arguments,
    endpoints_from_args,
    open_session,
    undeclare_all,
)
from robot_core.bus.world import WorldPublisher
from robot_core.config import (
    REALTIME_WORKERS,
    MapPolicy,
    RobotConfig,
    WorkersConfig,
    load_config,
    with_ideal_sensors,
)
from robot_core.errors import HexapodError
from robot_core.messages import (
    Command,
    CommandReply,
    EStopCommand,
    Event,
    GoalCommand,
    ModeCommand,
    ResetCommand,
    RobotState,
    SceneInfo,
    SimBoxCommand,
    TeleopCommand,
)
from robot_core.options import add_sensor_and_worker_arguments
from robot_core.runtime.loop_stats import LOOP_STATS_PERIOD_S, format_line, summarise

if TYPE_CHECKING:
    from robot_core.runtime.core import RobotCore
    from robot_core.runtime.loop import ControlLoop, TickCallback

log = logging.getLogger(__name__)

#: Ticks between two publications of the scene (40 ticks ≈ 1 s at 40 Hz).
SCENE_EVERY_TICKS = 40


class CommandSink(Protocol):
    """Where decoded commands go: :class:`ControlLoop` (thread-safe, never blocks)."""

    def submit(self, command: Command) -> None: ...

    def submit_future(self, command: Command) -> Future[CommandReply]: ...


SceneSource = Callable[[], SceneInfo | None]


class RobotNode:
    """Connects one robot's control loop to a Zenoh session.

    Declare with :meth:`open`, feed :meth:`on_tick` from the loop, and :meth:`close` in
    ``finally``. Command callbacks run on Zenoh threads and only decode and enqueue.
    """

    def __init__(
        self,
        session: zenoh.Session,
        robot_id: str,
        sink: CommandSink,
        scene: SceneInfo | SceneSource | None = None,
        core: RobotCore | None = None,
    ) -> None:
        self.robot_id = robot_id
        self._session = session
        self._sink = sink
        self._scene_source: SceneSource | None = (
            scene if callable(scene) else (lambda: scene) if scene is not None else None
        )
        self._world = WorldPublisher(session, robot_id, core) if core is not None else None
        self._ticks = 0
        self._scene_seq = 0
        self._state_pub = session.declare_publisher(keys.state(robot_id), express=True)
        self._events_pub = session.declare_publisher(keys.events(robot_id))
        self._scene_pub = session.declare_publisher(keys.sim_scene(robot_id))
        commands: Sequence[tuple[str, type[Command]]] = (
            (keys.cmd_teleop(robot_id), TeleopCommand),
            (keys.cmd_mode(robot_id), ModeCommand),
            (keys.cmd_estop(robot_id), EStopCommand),
        )
        self._subscribers: list[zenoh.Subscriber | zenoh.Queryable] = [
            session.declare_subscriber(key, self._command_callback(kind)) for key, kind in commands
        ]
        # Mode presses also come as queries (the console relays robot-core's verdict, e.g. a
        # refusal while the e-stop is latched); a plain put on the key still works.
        queries: Sequence[tuple[str, type[Command]]] = (
            (keys.cmd_mode(robot_id), ModeCommand),
            (keys.cmd_goal(robot_id), GoalCommand),
            (keys.cmd_sim_box(robot_id), SimBoxCommand),
            (keys.cmd_reset(robot_id), ResetCommand),
        )
        self._subscribers += [
            session.declare_queryable(key, self._query_callback(kind)) for key, kind in queries
        ]
        self._token = session.liveliness().declare_token(keys.liveliness(robot_id))
        log.info("robot %s on the bus (token %s)", robot_id, keys.liveliness(robot_id))

    def _command_callback(self, kind: type[Command]) -> Callable[[zenoh.Sample], None]:
        def on_sample(sample: zenoh.Sample) -> None:
            try:
                command = codec.decode(sample.payload.to_bytes(), kind)
            except codec.DecodeError as exc:
                log.warning("refused payload on %s: %s", sample.key_expr, exc)
                self._publish_event("refused", f"undecodable command on {sample.key_expr}: {exc}")
                return
            self._sink.submit(command)

        return on_sample

    def _query_callback(self, kind: type[Command]) -> Callable[[zenoh.Query], None]:
        def on_query(query: zenoh.Query) -> None:
            payload = query.payload
            try:
                if payload is None:
                    raise codec.DecodeError("the query has no payload")
                command = codec.decode(payload.to_bytes(), kind)
            except codec.DecodeError as exc:
                log.warning("refused query on %s: %s", query.key_expr, exc)
                _answer(query, CommandReply(ok=False, reason=f"undecodable command: {exc}"))
                return
            future = self._sink.submit_future(command)
            # Runs on the loop thread once the command was applied or refused.
            future.add_done_callback(lambda done: _answer(query, _reply_of(done)))

        return on_query

    def _publish_event(self, kind: str, text: str) -> None:
        # From a Zenoh callback thread: a plain session put, so the loop thread's publisher
        # is never used by two threads while it is being undeclared.
        event = Event(robot_id=self.robot_id, kind=kind, text=text, stamp_s=time.time())
        self._session.put(keys.events(self.robot_id), codec.encode(event))

    def on_tick(self, state: RobotState, events: list[Event]) -> None:
        """Publish this tick's state and events (and, now and then, the scene)."""
        self._state_pub.put(codec.encode(state), attachment=wall_stamp_attachment(time.time()))
        scene_changed = False
        for event in events:
            log.info("event %s: %s", event.kind, event.text)
            self._events_pub.put(codec.encode(event))
            scene_changed = scene_changed or event.kind == "scene"
            if event.kind == "goal" and self._world is not None:
                self._world.force_nav()
        if self._scene_source is not None and (
            scene_changed or self._ticks % SCENE_EVERY_TICKS == 0
        ):
            scene = self._scene_source()
            if scene is not None:
                self._scene_seq += 1
                scene = msgspec.structs.replace(scene, stamp_s=time.time(), seq=self._scene_seq)
                self._scene_pub.put(codec.encode(scene))
        if self._world is not None:
            self._world.publish_due()
        self._ticks += 1

    @property
    def world(self) -> WorldPublisher | None:
        return self._world

    def close(self) -> None:
        """Undeclare the subscribers first (no command arrives after this), then the rest."""
        world = self._world.publishers() if self._world is not None else []
        undeclare_all(
            [
                *self._subscribers,
                self._token,
                self._state_pub,
                self._events_pub,
                self._scene_pub,
                *world,
            ]
        )


def _reply_of(future: Future[CommandReply]) -> CommandReply:
    if future.cancelled():
        return CommandReply(ok=False, reason="robot-core gave up on the command")
    error = future.exception()
    if error is not None:
        return CommandReply(ok=False, reason=f"robot-core failed: {error}")
    return future.result()


def _answer(query: zenoh.Query, reply: CommandReply) -> None:
    """Reply to ``query`` and finalise it (the asker stops waiting at once)."""
    try:
        query.reply(query.key_expr, codec.encode(reply))
        query.drop()
    except (zenoh.ZError, RuntimeError) as exc:  # the session closed meanwhile
        log.debug("reply failed: %s", exc)


def log_timing(loop: ControlLoop, node: RobotNode) -> None:
    """Log the loop's tick durations and the world publishing costs (at shutdown)."""
    durations = sorted(loop.tick_durations_s)
    if not durations:
        return
    p = durations[min(len(durations) - 1, round(0.99 * (len(durations) - 1)))]
    log.info(
        "loop: %d ticks, tick+publish median %.1f ms, p99 %.1f ms, max %.1f ms, "
        "%d overruns, %d deadlines skipped",
        loop.ticks,
        1e3 * durations[len(durations) // 2],
        1e3 * p,
        1e3 * durations[-1],
        loop.overruns,
        loop.skipped,
    )
    world = loop.core.world
    if world is not None:
        lat = sorted(world.executor.latencies_s)
        if lat:
            log.info(
                "mapping worker (%s): %d frames, %d dropped as stale, frame → map median "
                "%.1f ms, max %.1f ms",
                world.executor.mode.value,
                world.executor.stats.handled,
                world.executor.stats.dropped,
                1e3 * lat[len(lat) // 2],
                1e3 * lat[-1],
            )
    if node.world is not None:
        for name, values in vars(node.world.times).items():
            if values:
                ms = sorted(1e3 * v for v in values)
                log.info("publish %s: n=%d median %.2f ms, max %.2f ms", name, len(ms),
                         ms[len(ms) // 2], ms[-1])  # fmt: skip


def with_recovery(
    loop: ControlLoop, on_tick: TickCallback, config: RobotConfig, is_real: bool
) -> TickCallback:
    """``on_tick``, then the recovery monitor (:mod:`robot_core.runtime.recovery`): a fallen or
    stuck simulated robot is respawned (an event names why). ``on_tick`` itself when recovery
    is off or the robot is real (nobody can respawn it)."""
    from robot_core.runtime.recovery import RecoveryMonitor

    if not config.recovery.enabled or is_real:
        return on_tick
    monitor = RecoveryMonitor(config.recovery, config.safety.fallen_tilt_rad)
    keep_map = config.recovery.policy is MapPolicy.KEEP

    def tick(state: RobotState, events: list[Event]) -> None:
        on_tick(state, events)
        found = monitor.update(state)
        if found is not None:
            log.warning("recovery: %s: respawning the robot", found.detail)
            loop.core.record_event(found.trouble.value, f"{found.detail}: respawning")
            loop.submit(
                ResetCommand(reason=f"recovery, {found.detail}", keep_map=keep_map,
                             sender="recovery")
            )  # fmt: skip

    return tick


def periodic_loop_stats(
    loop: ControlLoop, on_tick: TickCallback, period_s: float = LOOP_STATS_PERIOD_S
) -> TickCallback:
    """``on_tick``, then once every ``period_s`` a ``loop stats:`` log line of the ticks
    since the last one (:mod:`robot_core.runtime.loop_stats`; ``hexapod soak`` reads it)."""
    due_s = time.monotonic() + period_s

    def tick(state: RobotState, events: list[Event]) -> None:
        nonlocal due_s
        on_tick(state, events)
        now_s = time.monotonic()
        if now_s >= due_s:
            due_s = now_s + period_s
            stats = summarise(*loop.take_window())
            if stats is not None:
                log.info("%s", format_line(stats))

    return tick


def install_stop_signals(stop: threading.Event) -> None:
    """Set ``stop`` on SIGINT and SIGTERM (call from the main thread)."""

    def handler(signum: int, _frame: FrameType | None) -> None:
        log.info("%s: stopping", signal.Signals(signum).name)
        stop.set()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hexapod core", description="Run robot-core for one robot on the Zenoh bus."
    )
    add_core_arguments(parser)
    return parser


def add_core_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``hexapod core`` (shared with the launcher's CLI)."""
    parser.add_argument("--robot-id", default=None, help="robot id (default: from the config)")
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    parser.add_argument(
        "--hardware", default="sim", help="hardware backend: sim, fake or dynamixel"
    )
    parser.add_argument("--scene", default="room", help="sim scene (sim backend only)")
    parser.add_argument("--seed", type=int, default=None, help="sim seed")
    add_sensor_and_worker_arguments(parser)
    parser.add_argument(
        "--trace-commands",
        default=None,
        metavar="FILE.jsonl",
        help="when stopping, write when each command arrived, was applied and had its tick "
        "done (JSON lines, robot_core/runtime/command_timing.py)",
    )
    add_endpoint_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run robot-core until SIGINT/SIGTERM; returns the exit code."""
    # Imported here so that importing this module (e.g. for its parser) stays light.
    from robot_core.hardware import create_hardware
    from robot_core.runtime.command_timing import write_timings
    from robot_core.runtime.core import RobotCore
    from robot_core.runtime.loop import ControlLoop

    stop = threading.Event()
    install_stop_signals(stop)
    try:
        config = load_config(args.config)
        if args.robot_id:
            config = dataclasses.replace(config, robot_id=args.robot_id)
        if getattr(args, "ideal_sensors", False):
            config = with_ideal_sensors(config)
        workers = WorkersConfig(
            mapping=getattr(args, "mapping_worker", REALTIME_WORKERS.mapping),
            planning=getattr(args, "planning_worker", REALTIME_WORKERS.planning),
        )
        config = dataclasses.replace(config, workers=workers)
        endpoints = endpoints_from_args(args, Endpoints.robot_default())
        options: dict[str, object] = {}
        if args.hardware == "sim":
            options = {
                "scene": args.scene,
                "camera": not getattr(args, "no_camera", False),
                "camera_process": getattr(args, "sim_camera", "process") == "process",
            }
        hardware = create_hardware(args.hardware, config, **options)
    except (HexapodError, ValueError) as exc:
        log.error("%s", exc)
        return 2
    core = RobotCore(config, hardware)
    session: zenoh.Session | None = None
    node: RobotNode | None = None
    try:
        core.reset(seed=args.seed)
        loop = ControlLoop(core, realtime=True)
        session = open_session(endpoints)
        robot_id = config.robot_id
        scene = scene_info(hardware, robot_id)
        source = (lambda: scene_info(hardware, robot_id)) if scene is not None else None
        node = RobotNode(session, robot_id, loop, source, core=core)
        log.info("robot-core %s running on %s hardware", robot_id, args.hardware)
        on_tick = with_recovery(loop, node.on_tick, config, hardware.info.is_real)
        loop.run(stop, periodic_loop_stats(loop, on_tick))
        log_timing(loop, node)
        trace = getattr(args, "trace_commands", None)
        if trace:
            count = write_timings(Path(trace), loop.command_timings)
            log.info("wrote %d command timings to %s", count, trace)
    finally:
        if node is not None:
            node.close()
        if session is not None:
            session.close()
        core.close()
        log.info("robot-core %s stopped", config.robot_id)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
