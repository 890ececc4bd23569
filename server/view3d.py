"""The 3D view (Viser): the floor, the scene's obstacles and every online robot.

Each robot is drawn as its body plate and 18 leg segments (coxa, femur, tibia of six legs)
posed from the joint angles in its state with :meth:`BodyKinematics.segment_points`; a tibia
turns green while its foot is on the ground. The body sits at the simulator's ground-truth
pose when the state has one, else at the odometry pose. The obstacles are those of the
``SceneInfo`` robot-core publishes (the first online robot's, when several share the view).

The world model of the first online robot (map texture, path, trail, goal, the fitted floor)
is drawn by :mod:`server.view3d_world`. A click on the floor sets that robot's goal — or, with
the page's "drop a box" tool on (``click_tool = "box"``), drops a box there — by sending the
same commands as the REST API; a refusal is shown as a notification in the view (and as a
``refused`` event on the page). A shift-click adds a waypoint to that Viser client's mission
draft (:mod:`server.view3d_draft`), started from its panel. Viser's clients are anonymous, so
clicks command only on a loopback bind and while nobody holds the control lease
(:func:`click_refusal`).

Viser serves its own page and websocket on its own port; the remote embeds it in an iframe.
Updates run on one thread at up to :data:`UPDATE_HZ`, woken by the directory's listener.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import viser

from hexapod.server.console import Console, NoAnswer, RobotNotFound
from hexapod.server.follow_camera import FOLLOW_STEP_M, follow, framed, orbited
from hexapod.server.lease import LeaseBook
from hexapod.server.mission_api import MissionRequest, mission_command
from hexapod.server.placement import Placement, placement
from hexapod.server.validation import (
    BoxRequest,
    GoalRequest,
    InvalidRequest,
    box_command,
    goal_command,
)
from hexapod.server.view3d_draft import DraftPanel, MissionDraft
from hexapod.server.view3d_world import WorldDrawing, floor_hit, run_in_thread
from robot_core.config import RobotConfig
from robot_core.kinematics.body import BodyKinematics
from robot_core.messages import Command, RobotState, SceneInfo

log = logging.getLogger(__name__)


class _DroppedHandshake(logging.Filter):
    """The 3D view's WebSocket server (viser's, on ``websockets``) logs a client that connects
    and goes away before its handshake (a page reloaded or closed at that moment) at ERROR
    with three tracebacks; it is a warning, in one line."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno >= logging.ERROR and record.getMessage() == "opening handshake failed":
            cause = record.exc_info[1] if record.exc_info else None
            record.levelno, record.levelname = logging.WARNING, "WARNING"
            record.msg, record.args = (
                "3D view: a client went away before its handshake (%s)",
                (cause,),
            )
            record.exc_info, record.exc_text = None, None
        return True


logging.getLogger("websockets.server").addFilter(_DroppedHandshake())

UPDATE_HZ = 30.0
LEG_THICKNESS_M = 0.018
FLOOR_RGB = (200, 206, 216)
BODY_RGB = (38, 42, 54)
NOSE_RGB = (255, 166, 0)
COXA_RGB = (90, 96, 112)
FEMUR_RGB = (232, 110, 34)
TIBIA_RGB = (206, 210, 220)
TIBIA_CONTACT_RGB = (46, 200, 110)

Wxyz = tuple[float, float, float, float]


def quaternion_wxyz(roll: float, pitch: float, yaw: float) -> Wxyz:
    """Quaternion (w, x, y, z) of R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def body_pose(
    state: RobotState, standing_height_m: float
) -> tuple[tuple[float, float, float], Wxyz]:
    """World position and orientation of the body frame: ground truth if known, else odometry."""
    truth = state.pose_truth
    if truth is not None:
        return (truth.x_m, truth.y_m, truth.z_m), quaternion_wxyz(
            truth.roll_rad, truth.pitch_rad, truth.yaw_rad
        )
    odom = state.pose_odom
    return (odom.x_m, odom.y_m, standing_height_m), quaternion_wxyz(0.0, 0.0, odom.yaw_rad)


def leg_segments(
    kinematics: BodyKinematics, state: RobotState
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint8]]:
    """The 18 leg segments in the body frame, (18, 2, 3) points and colours."""
    points = kinematics.segment_points(np.asarray(state.joint_positions_rad, dtype=np.float64))
    segments = np.stack([points[:, :-1], points[:, 1:]], axis=2).reshape(-1, 2, 3)
    colors = np.empty((len(segments), 2, 3), dtype=np.uint8)
    for leg in range(points.shape[0]):
        on_ground = leg < len(state.foot_contacts) and state.foot_contacts[leg]
        colors[3 * leg + 0] = COXA_RGB
        colors[3 * leg + 1] = FEMUR_RGB
        colors[3 * leg + 2] = TIBIA_CONTACT_RGB if on_ground else TIBIA_RGB
    return segments.astype(np.float32), colors


class _RobotDrawing:
    """The scene nodes of one robot."""

    def __init__(self, server: viser.ViserServer, robot_id: str, config: RobotConfig) -> None:
        body = config.body
        root = f"/robots/{robot_id}"
        self.frame = server.scene.add_frame(root, show_axes=False)
        server.scene.add_box(
            f"{root}/body",
            color=BODY_RGB,
            dimensions=(body.length_m, body.width_m, body.thickness_m),
        )
        server.scene.add_box(
            f"{root}/nose",
            color=NOSE_RGB,
            dimensions=(0.03, 0.05, body.thickness_m * 1.05),
            position=(body.length_m / 2 - 0.015, 0.0, 0.0),
        )
        # Beside the body (not over it), so the label never hides the robot.
        self.label = server.scene.add_label(
            f"{root}/label", robot_id, position=(0.0, body.width_m / 2 + 0.2, 0.05)
        )
        kinematics = BodyKinematics(config)
        self.kinematics = kinematics
        zero = np.zeros((18, 2, 3), dtype=np.float32)
        self.legs = server.scene.add_line_segments(
            f"{root}/legs",
            zero,
            np.full((18, 2, 3), 200, dtype=np.uint8),
            thickness=LEG_THICKNESS_M,
        )
        self.standing_height_m = config.stance.body_height_m
        self.seq: int | None = None

    def update(self, state: RobotState, placed: Placement | None = None) -> None:
        """Draw ``state``; ``placed``: its frame in the view's (a robot of a shared world)."""
        position, wxyz = body_pose(state, self.standing_height_m)
        if placed is not None:
            position, wxyz = placed.point(position), placed.orientation(wxyz)
        points, colors = leg_segments(self.kinematics, state)
        self.frame.position = position
        self.frame.wxyz = wxyz
        self.legs.points = points
        self.legs.colors = colors
        self.frame.visible = True
        self.seq = state.seq


def click_refusal(robot_id: str, leases: LeaseBook | None, token_required: bool) -> str | None:
    """Why a click in the 3D view may not command ``robot_id`` (None: it may).

    Viser's clients are anonymous: a click does not say which page (lease client) made it or
    whether it has the access token. So the 3D view commands only where the REST API would
    let *anyone* command: on a loopback bind (no token) and while nobody holds control."""
    if token_required:
        return (
            "the 3D view takes no clicks off-localhost: it cannot check the access token; "
            "set goals on the page's map"
        )
    holder = leases.holder(robot_id) if leases is not None else None
    if holder is not None:
        return (
            f"{holder.name!r} has control of {robot_id!r}; the 3D view cannot tell who clicked, "
            "so it takes clicks only while nobody has control: use the page's map"
        )
    return None


class View3D:
    """A Viser server that draws what the directory knows; :meth:`close` stops it.

    ``leases`` and ``token_required`` gate the floor clicks (:func:`click_refusal`)."""

    def __init__(
        self,
        console: Console,
        config: RobotConfig,
        host: str,
        port: int,
        leases: LeaseBook | None = None,
        token_required: bool = False,
    ) -> None:
        directory = console.directory
        self._console = console
        self._leases = leases
        self._token_required = token_required
        self._directory = directory
        self._config = config
        self.click_tool = "goal"
        """What a click on the floor does: ``"goal"`` or ``"box"`` (set by the page)."""
        self.show_floor_fit = False
        self.follow = True
        """The follow camera (:mod:`server.follow_camera`) for every client; the page toggles it."""
        self._followed: dict[int, tuple[float, float, float]] = {}
        self.orbit_rad_s = 0.0
        """A slow orbit of every following camera about the robot (the kiosk view's option)."""
        self._orbited_at = time.monotonic()
        self.server = viser.ViserServer(host=host, port=port, label="Hexapod", verbose=False)
        self.port = self.server.get_port()
        self.server.gui.configure_theme(
            show_logo=False, show_share_button=False, brand_color=(37, 99, 235)
        )
        self.server.gui.main_panel.minimize()
        self.server.scene.set_up_direction("+z")
        self.server.initial_camera.position = (-0.75, -0.95, 0.7)
        self.server.initial_camera.look_at = (0.15, 0.0, 0.05)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self._floor(SceneInfo(robot_id="-", scene="none"))
        self._robots: dict[str, _RobotDrawing] = {}
        self._scene_of: str | None = None
        self._scene_key: object = None
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._world = WorldDrawing(self.server)
        self._drafts: dict[int, DraftPanel] = {}
        """Each Viser client's shift-clicked mission waypoints (:mod:`server.view3d_draft`)."""
        self.server.scene.on_click()(self._on_click)
        self.server.scene.on_click(modifier="shift")(self._on_shift_click)
        self.server.on_client_disconnect(self._forget_draft)
        directory.add_listener(self._on_change)
        self._thread = threading.Thread(target=self._run, name="view3d", daemon=True)
        self._thread.start()
        log.info("3D view on port %d", self.port)

    def _on_change(self, _robot_id: str, _what: str) -> None:
        self._wake.set()

    def _floor(self, scene: SceneInfo) -> None:
        width, depth = scene.floor_size_m
        self.server.scene.add_grid(
            "/floor",
            width=width,
            height=depth,
            cell_size=0.25,
            section_size=1.0,
            plane_color=FLOOR_RGB,
            plane_opacity=1.0,
            cell_color=(176, 184, 198),
            section_color=(128, 138, 158),
            position=(0.0, 0.0, -0.001),
        )

    def _draw_scene(self, scene: SceneInfo | None) -> None:
        key = None if scene is None else (scene.scene, scene.floor_size_m, scene.boxes)
        if key == self._scene_key:
            return
        self._scene_key = key
        self.server.scene.remove_by_name("/obstacles")
        if scene is None:
            return
        self._floor(scene)
        self.server.scene.add_frame("/obstacles", show_axes=False)
        for box in scene.boxes:
            self.server.scene.add_box(
                f"/obstacles/{box.name}",
                color=box.color_rgb,
                dimensions=box.size_m,
                position=box.center_m,
                wxyz=quaternion_wxyz(0.0, 0.0, box.yaw_rad),
            )

    def _on_click(self, event: viser.SceneClickEvent) -> None:
        """A click on the floor: the goal there (or a box, with the drop-box tool)."""
        self._on_floor(event, self._command_at)

    def _on_shift_click(self, event: viser.SceneClickEvent) -> None:
        """A shift-click on the floor: one more waypoint of this client's mission draft."""
        self._on_floor(event, self._add_waypoint)

    def _on_floor(
        self,
        event: viser.SceneClickEvent,
        act: Callable[[str, tuple[float, float], viser.ClientHandle], None],
    ) -> None:
        hit = floor_hit(event.ray_origin, event.ray_direction)
        online = self._directory.online()
        if hit is None or not online:
            return
        refusal = click_refusal(online[0], self._leases, self._token_required)
        if refusal is not None:
            self._notify_refused(event.client, hit, refusal)
            return
        run_in_thread(act, online[0], hit, event.client)

    def _forget_draft(self, client: viser.ClientHandle) -> None:
        self._drafts.pop(client.client_id, None)

    def _add_waypoint(
        self, robot_id: str, xy: tuple[float, float], client: viser.ClientHandle
    ) -> None:
        """Shift-click: one more waypoint of this client's mission draft."""
        panel = self._drafts.get(client.client_id)
        if panel is None:
            panel = self._drafts[client.client_id] = DraftPanel(client, self._start_mission)
        try:
            number = panel.add(xy)
        except ValueError as exc:
            self._notify_refused(client, xy, str(exc))
            return
        with contextlib.suppress(Exception):  # the client went away meanwhile
            client.add_notification(
                f"Waypoint {number} at ({xy[0]:.2f}, {xy[1]:.2f})",
                "Shift-click more, then ▶ Start mission in the panel (top right).",
                auto_close_seconds=4.0,
            )

    def _start_mission(self, client: viser.ClientHandle, draft: MissionDraft) -> bool:
        """The draft's "▶ Start mission": the same command as POST …/mission."""
        online = self._directory.online()
        where = draft.waypoints[0]
        if not online:
            self._notify_refused(client, where, "no robot online")
            return False
        robot_id = online[0]
        refusal = click_refusal(robot_id, self._leases, self._token_required)
        if refusal is None:
            try:
                body = MissionRequest(waypoints_xy_m=list(draft.waypoints), loop=draft.loop)
                command = mission_command(
                    body,
                    self._directory.next_seq(),
                    self._console.limits.commands.goal_max_abs_m,
                )
                reply = self._console.request(robot_id, command)
            except (InvalidRequest, NoAnswer, RobotNotFound) as exc:
                refusal = str(exc)
            else:
                if reply.ok:
                    log.info("3D view: mission of %d waypoints started", len(draft.waypoints))
                    return True
                refusal = reply.reason
        self._notify_refused(client, where, f"mission not started: {refusal}")
        return False

    def _command_at(
        self, robot_id: str, xy: tuple[float, float], client: viser.ClientHandle
    ) -> None:
        """Set the goal at (or drop a box on) the clicked floor point; notify a refusal."""
        seq = self._directory.next_seq()
        limits = self._console.limits.commands
        command: Command
        try:
            if self.click_tool == "box":
                command = box_command(BoxRequest(x_m=xy[0], y_m=xy[1]), seq, limits)
            else:
                command = goal_command(GoalRequest(x_m=xy[0], y_m=xy[1]), seq, limits)
            reply = self._console.request(robot_id, command)
        except (InvalidRequest, NoAnswer, RobotNotFound) as exc:
            reason = str(exc)
        else:
            if reply.ok:
                return
            reason = reply.reason
        self._notify_refused(client, xy, reason)

    @staticmethod
    def _notify_refused(client: viser.ClientHandle, xy: tuple[float, float], reason: str) -> None:
        log.info("3D click at (%.2f, %.2f) refused: %s", xy[0], xy[1], reason)
        try:
            client.add_notification("Refused", reason, auto_close_seconds=4.0, color="red")
        except Exception:  # the client went away meanwhile
            log.debug("notification failed", exc_info=True)

    def frame_robot(self) -> bool:
        """Point every client's camera at the first online robot; False if none is drawn."""
        online = self._directory.online()
        sample = self._directory.latest(online[0]) if online else None
        target = self.robot_position(online[0]) if online else None
        if sample is None or target is None:
            return False
        eye, look = framed(target, sample.state.pose_odom.yaw_rad)
        for client in self.server.get_clients().values():
            self._place_camera(client, eye, look)
            self._followed[client.client_id] = target
        return True

    @staticmethod
    def _place_camera(
        client: viser.ClientHandle,
        eye: tuple[float, float, float],
        look: tuple[float, float, float],
    ) -> None:
        with client.atomic():
            client.camera.look_at = look
            client.camera.position = eye

    def _follow_cameras(self, target: tuple[float, float, float]) -> None:
        """Keep the robot in view of every client (their viewing direction is kept, turned by
        the orbit when one is set)."""
        now = time.monotonic()
        turn_rad = self.orbit_rad_s * min(now - self._orbited_at, 0.5)
        self._orbited_at = now
        for client_id, client in self.server.get_clients().items():
            last = self._followed.get(client_id)
            if not turn_rad and last is not None and math.dist(last, target) < FOLLOW_STEP_M:
                continue
            try:
                eye = tuple(float(v) for v in client.camera.position)
                look = tuple(float(v) for v in client.camera.look_at)
            except Exception:  # a client still connecting has no camera yet
                continue
            if turn_rad:
                eye = orbited(eye, look, turn_rad)  # type: ignore[arg-type]
            new_eye, new_look = follow(eye, look, target)  # type: ignore[arg-type]
            self._place_camera(client, new_eye, new_look)
            self._followed[client_id] = target

    def robot_position(self, robot_id: str) -> tuple[float, float, float] | None:
        """Where the view currently draws ``robot_id`` (None if it is not drawn)."""
        with self._lock:
            drawing = self._robots.get(robot_id)
            if drawing is None or not drawing.frame.visible:
                return None
            x, y, z = (float(v) for v in drawing.frame.position)
            return (x, y, z)

    def _run(self) -> None:
        period = 1.0 / UPDATE_HZ
        while not self._stop.is_set():
            self._wake.wait(timeout=0.5)
            self._wake.clear()
            try:
                self._refresh()
            except Exception:  # keep drawing whatever one bad state did
                log.exception("3D view update failed")
            self._stop.wait(period)

    def _refresh(self) -> None:
        online = self._directory.online()
        scene_robot = next((r for r in online if self._directory.scene(r) is not None), None)
        self._draw_scene(self._directory.scene(scene_robot) if scene_robot else None)
        # Robots of one shared world are drawn in the first one's frame (its map and scene).
        reference = self._start_pose(online[0]) if online else None
        with self._lock:
            for robot_id, drawn in self._robots.items():
                if robot_id not in online:
                    drawn.frame.visible = False
            for robot_id in online:
                sample = self._directory.latest(robot_id)
                if sample is None:
                    continue
                drawing = self._robots.get(robot_id)
                if drawing is None:
                    drawing = self._robots[robot_id] = _RobotDrawing(
                        self.server, robot_id, self._config
                    )
                if drawing.seq != sample.state.seq:
                    placed = placement(reference, self._start_pose(robot_id))
                    with self.server.atomic():
                        drawing.update(sample.state, placed)
            if online:
                sample = self._directory.latest(online[0])
                pose = None
                if sample is not None:
                    pose = (sample.state.pose_odom.x_m, sample.state.pose_odom.y_m)
                self._world.update(self._directory, online[0], pose, self.show_floor_fit)
                followed = self._robots.get(online[0])
                if self.follow and followed is not None and followed.frame.visible:
                    x, y, z = (float(v) for v in followed.frame.position)
                    self._follow_cameras((x, y, z - 0.05))

    def _start_pose(self, robot_id: str) -> tuple[float, float, float] | None:
        scene = self._directory.scene(robot_id)
        return scene.start_pose_world if scene is not None else None

    def close(self) -> None:
        self._directory.remove_listener(self._on_change)
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=2.0)
        self.server.stop()
