"""Goal navigation: D* Lite on the planning map, any-angle shortening, the thesis's follower.

``Navigator.step`` is called every control tick with the time, the pose and the world's
planning map; it replans when the map changed (at most ``replan_rate_hz``), runs the follower
at its own rate (thesis: 10 Hz) and holds the follower's command between its steps. It owns
no clock and no I/O: robot-core's mode 5 drives it.

Cells are planning-map indices ``(ix, iy)`` (``plan[ix, iy]``, ix along world x); conversion
to and from the world frame is :data:`robot_core.mapping.PLANNING_GRID`'s.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import dataclass
from enum import Enum

import numpy as np
import numpy.typing as npt

from robot_core.config import NavigationConfig
from robot_core.control import FollowerStatus, PathFollower
from robot_core.errors import InvalidCommand
from robot_core.mapping import PLANNING_GRID
from robot_core.navigation.path_planner import InlinePlanPort, PlanJob, PlanOutcome, PlanPort
from robot_core.navigation.recovery import Recovery, RecoveryStep
from robot_core.odometry import Pose2
from robot_core.planning import NoPath
from robot_core.planning.cells import PlanCell, is_blocked, value_traversable

Cell = tuple[int, int]


class NavState(Enum):
    IDLE = "idle"
    PLANNING = "planning"
    FOLLOWING = "following"
    NO_PATH = "no path"
    GOAL_REACHED = "goal reached"
    PAUSED = "paused"
    """A goal is kept but not pursued (after an e-stop) until mode 5 is pressed again."""
    RECOVERING = "recovering"
    """No path was found: turning in place to look and backing off before replanning."""


@dataclass(frozen=True)
class NavOutput:
    forward_m_s: float
    yaw_rate_rad_s: float
    state: NavState
    detail: str = ""


class Navigator:
    """``port`` is where plan requests go: planned at once in :meth:`step` by default, or a
    worker (robot-core's runtime) whose answer :meth:`step` picks up in a later tick."""

    def __init__(
        self, config: NavigationConfig | None = None, port: PlanPort | None = None
    ) -> None:
        self.config = config or NavigationConfig()
        self.port: PlanPort = port if port is not None else InlinePlanPort(self.config.planner)
        self.follower = PathFollower(self.config.follower)
        self.goal_xy: tuple[float, float] | None = None
        self.path_xy: tuple[tuple[float, float], ...] = ()
        self.path_length_m = 0.0
        self.replans = 0
        self.route_changes = 0
        self.state = NavState.IDLE
        self.detail = ""
        self.trail: deque[tuple[float, float]] = deque(maxlen=self.config.trail_max_points)
        self.version = 0
        """Bumped whenever goal, path or state change (for publishing on change)."""
        self._map_version: int | None = None
        self._last_plan_s = -math.inf
        self._last_follow_s = -math.inf
        self._command = (0.0, 0.0)
        self._goal_epoch = 0
        self._applied_seq = 0
        self.tolerance_m = self.config.goal_tolerance_m
        self.target_xy: tuple[float, float] | None = None
        """Where the robot is planned to: the goal, or the nearest free cell within the
        tolerance when the goal's cell proved lethal (``target_reason`` says why)."""
        self.target_reason = ""
        self.recovery = Recovery(self.config.recovery)
        self.recoveries = 0
        """Recoveries started for the current goal."""
        self.events: deque[str] = deque(maxlen=32)
        """Recovery steps for the console's event log (the runtime drains it)."""
        self._no_path_detail = ""
        self._recovering_because = ""
        """What started the recovery under way, in words (a missing path or a bump)."""
        self.pose_note = ""
        """Set by robot-core each tick: empty while the pose is confidently localised, else
        why not ("low pose confidence (σ 0.12 m)"); a goal reached then says so."""
        self._pose = Pose2()
        self._plan: npt.NDArray[np.uint8] | None = None
        """The newest planning map :meth:`step` was given (route commitment checks on it)."""
        self.routes_kept = 0
        """New routes not taken for the one being walked (``keep_route_within``), in all."""
        self._start_blocked = False  # the robot's cell was blocked when last planned from
        self._backed_off = False  # the last recovery stepped back

    # --- goal -----------------------------------------------------------------------------

    def check_goal(self, x_m: float, y_m: float, plan: npt.NDArray[np.uint8]) -> Cell:
        """The goal's cell, or :class:`InvalidCommand` saying why the goal is refused: only off
        the map or inside a footprint the map has seen occupied. A goal in an obstacle's margin,
        in its unseen far side or in unseen space is accepted (see :meth:`_target`)."""
        if not (math.isfinite(x_m) and math.isfinite(y_m)):
            raise InvalidCommand(f"goal ({x_m}, {y_m}) is not a finite point")
        cells, inside = PLANNING_GRID.world_to_cell([[x_m, y_m]])
        half = -PLANNING_GRID.min_m
        if not inside[0]:
            raise InvalidCommand(
                f"goal ({x_m:.2f}, {y_m:.2f}) m is outside the map (±{half:.1f} m around the start)"
            )
        cell = (int(cells[0, 0]), int(cells[0, 1]))
        if plan[cell] == PlanCell.OBSTACLE:
            raise InvalidCommand(
                f"goal ({x_m:.2f}, {y_m:.2f}) m is inside an obstacle the map has seen"
            )
        return cell

    def set_goal(
        self,
        x_m: float,
        y_m: float,
        plan: npt.NDArray[np.uint8],
        tolerance_m: float | None = None,
    ) -> None:
        """Set a new goal (validated first: a refused goal keeps the current one). If its cell
        is lethal when planned, the robot goes to the nearest free cell within ``tolerance_m``
        (default ``NavigationConfig.goal_tolerance_m``) and says so."""
        tol = self.config.goal_tolerance_m if tolerance_m is None else float(tolerance_m)
        if not (math.isfinite(tol) and tol >= 0):
            raise InvalidCommand(f"goal tolerance_m must be a finite number >= 0, not {tol}")
        self.check_goal(x_m, y_m, plan)
        self.goal_xy = (float(x_m), float(y_m))
        self.tolerance_m = tol
        self.target_xy = self.goal_xy
        self.target_reason = ""
        self.recoveries = 0
        self.recovery.stop()
        self._goal_epoch += 1
        self._drop_path()
        self._last_plan_s = -math.inf
        self._set_state(NavState.PLANNING, "new goal")

    def cancel(self) -> None:
        had_goal = self.goal_xy is not None
        self.goal_xy = None
        self.target_xy = None
        self.target_reason = ""
        self.recovery.stop()
        self._goal_epoch += 1
        self._drop_path()
        self._command = (0.0, 0.0)
        # No "goal cancelled" for a robot that never had one (a reset, a first load).
        self._set_state(NavState.IDLE, "goal cancelled" if had_goal else "")

    def pause(self) -> None:
        """Leaving mode 5: stop commanding, keep the goal for when it comes back."""
        self.recovery.stop()
        self.follower.reset()
        self._command = (0.0, 0.0)
        self._last_plan_s = -math.inf

    def hold(self, detail: str) -> None:
        """Keep the goal but mark it paused (its status says ``detail``) until :meth:`resume`."""
        self.pause()
        if self.goal_xy is not None and self.state is not NavState.GOAL_REACHED:
            self.path_xy = ()
            self.path_length_m = 0.0
            self._set_state(NavState.PAUSED, detail)

    def resume(self) -> None:
        """An operator asked for mode 5 again: a paused goal is planned afresh."""
        self.pause()
        if self.state is NavState.PAUSED:
            self._set_state(NavState.PLANNING, "resumed")

    # --- the step -------------------------------------------------------------------------

    def step(
        self, now_s: float, pose: Pose2, plan: npt.NDArray[np.uint8], map_version: int
    ) -> NavOutput:
        self._record_trail(pose)
        self._pose = pose
        self._plan = plan
        if self.recovery.active:
            return self._recover(pose)
        if self.goal_xy is None:
            self._command = (0.0, 0.0)
            return NavOutput(0.0, 0.0, NavState.IDLE, "no goal: click the map to set one")
        cfg = self.config
        due = now_s - self._last_plan_s >= 1.0 / cfg.replan_rate_hz - 1e-9
        if due and (map_version != self._map_version or not self.path_xy):
            self._request_plan(pose, plan, map_version)
            self._last_plan_s = now_s
        self._collect_plan()
        if now_s - self._last_follow_s >= 1.0 / cfg.follower.rate_hz - 1e-9:
            dt = min(now_s - self._last_follow_s, 1.0 / cfg.follower.rate_hz)
            self._follow(pose, dt)
            self._last_follow_s = now_s
        forward, yaw = self._command
        return NavOutput(forward, yaw, self.state, self.detail)

    def _follow(self, pose: Pose2, dt: float) -> None:
        if self.state is NavState.NO_PATH:
            out = self.follower.step(pose.x_m, pose.y_m, pose.yaw_rad, None, dt)
        elif not self.path_xy:
            out = self.follower.step(pose.x_m, pose.y_m, pose.yaw_rad, [], dt)
        else:
            out = self.follower.step(pose.x_m, pose.y_m, pose.yaw_rad, self.path_xy, dt)
            if out.status is FollowerStatus.GOAL_REACHED:
                if self.state is not NavState.GOAL_REACHED:
                    # Nothing left to walk: the remaining path is gone, not "0.10 m".
                    self.path_xy = ()
                    self.path_length_m = 0.0
                    self._set_state(
                        NavState.GOAL_REACHED, self._reached_detail(pose, out.distance_to_goal_m)
                    )
            elif self.state is not NavState.FOLLOWING:
                self._set_state(NavState.FOLLOWING, "")
        self._command = (out.forward_m_s, out.yaw_rate_rad_s)

    def _reached_detail(self, pose: Pose2, distance_to_target_m: float) -> str:
        assert self.goal_xy is not None
        note = f" ({self.pose_note})" if self.pose_note else ""
        if not self.target_reason:
            return f"within {distance_to_target_m:.2f} m{note}"
        d = math.dist((pose.x_m, pose.y_m), self.goal_xy)
        return f"stopped {d:.2f} m from the goal: the goal is {self.target_reason}{note}"

    def _target(self, plan: npt.NDArray[np.uint8]) -> tuple[Cell, str] | str:
        """The cell to plan to and why it is not the goal's ("" when it is), or, when the goal
        is lethal and no free cell lies within the tolerance, the reason there is no target."""
        assert self.goal_xy is not None
        cells, _ = PLANNING_GRID.world_to_cell([self.goal_xy])
        goal = (int(cells[0, 0]), int(cells[0, 1]))
        if value_traversable(int(plan[goal]), unknown_is_traversable=True):
            return goal, ""
        reason = (
            "inside an obstacle seen after it was set"
            if plan[goal] == PlanCell.OBSTACLE
            else "inside the margin of an obstacle (or its unseen far side)"
        )
        r = int(self.tolerance_m / PLANNING_GRID.resolution_m) + 1
        free = _free_cells_around(plan, goal, r)
        best: tuple[float, Cell] | None = None
        gx, gy = self.goal_xy
        if free:
            centres = PLANNING_GRID.cell_to_world(np.array(free)).tolist()
            for c, (cx, cy) in zip(free, centres, strict=True):
                d = math.hypot(cx - gx, cy - gy)
                if d <= self.tolerance_m + 1e-9 and (best is None or d < best[0]):
                    best = (d, c)
        if best is None:
            return (
                f"the goal is {reason} and no free cell lies within "
                f"{self.tolerance_m:.2f} m of it (tolerance_m)"
            )
        return best[1], reason

    def _request_plan(self, pose: Pose2, plan: npt.NDArray[np.uint8], map_version: int) -> None:
        assert self.goal_xy is not None
        if self.state is NavState.GOAL_REACHED:
            return
        self._map_version = map_version
        target = self._target(plan)
        if isinstance(target, str):
            self._no_path(target)
            return
        cell, reason = target
        if reason:
            centre = PLANNING_GRID.cell_to_world(np.array([cell]))[0]
            target_xy = (float(centre[0]), float(centre[1]))
        else:
            target_xy = self.goal_xy
        if target_xy != self.target_xy or reason != self.target_reason:
            self.target_xy, self.target_reason = target_xy, reason
            self.version += 1
        job = PlanJob(
            goal_epoch=self._goal_epoch,
            start=self._start_cell(pose, plan),
            goal=cell,
            start_xy_m=(pose.x_m, pose.y_m),
            goal_xy_m=target_xy,
            plan=plan,
            map_version=map_version,
        )
        self.port.submit(job)

    def _collect_plan(self) -> None:
        """Apply the port's newest answer once, if it answers the current goal."""
        done = self.port.latest()
        if done is None or done.seq == self._applied_seq:
            return
        self._applied_seq = done.seq
        outcome: PlanOutcome = done.result
        if (
            outcome.goal_epoch != self._goal_epoch
            or self.goal_xy is None
            or self.state is NavState.GOAL_REACHED
        ):
            return  # answers a goal that was replaced, cancelled or reached meanwhile
        self.replans += 1
        if isinstance(outcome.result, NoPath):
            self._no_path(outcome.result.detail or outcome.result.reason.value)
            return
        path = outcome.result
        if self.path_xy and _departs(self.path_xy, path, self.config.route_change_m):
            if self._keeps_route(path):
                self.routes_kept += 1
                return
            self.route_changes += 1
        self.path_xy = path
        self.path_length_m = _length(path)
        if self.state in (NavState.NO_PATH, NavState.PLANNING, NavState.IDLE):
            self._set_state(NavState.FOLLOWING, "")
        self.version += 1

    def _keeps_route(self, new: tuple[tuple[float, float], ...]) -> bool:
        """Whether the route being walked stays (route commitment): it still leads to the same
        target, no cell of it is blocked on the newest map, and from the robot on it is at
        most ``keep_route_within`` longer than ``new``."""
        within = self.config.keep_route_within
        if within <= 0 or self.state is not NavState.FOLLOWING or self._plan is None:
            return False
        if not new or math.dist(new[-1], self.path_xy[-1]) > 1e-6:
            return False
        rest = _ahead(self.path_xy, self._pose)
        if not _free_along(rest, self._plan):
            return False
        return _length(rest) <= (1.0 + within) * _length(new)

    def _no_path(self, detail: str) -> None:
        """No path on the known map: recover first (turn to look, back off, replan), and only
        when that was tried ``recovery.max_attempts`` times does "no path" stand."""
        self._drop_path()
        if self.recoveries < self.config.recovery.max_attempts:
            self.recoveries += 1
            self._no_path_detail = detail
            self._recovering_because = f"no path: {detail}"
            # The step back only where the inflation boxes the robot in (its cell is blocked).
            self._backed_off = self._start_blocked
            step = self.recovery.start(self._pose, back_off=self._backed_off)
            self.events.append(f"no path ({detail}): recovery {self.recoveries}: {step.value}")
            self._set_state(NavState.RECOVERING, f"no path: {detail}; {step.value}")
            return
        tried = ""
        if self.recoveries:
            tried = " (after turning to look and backing off)" if self._backed_off else ""
            tried = tried or " (after turning to look)"
        self._set_state(NavState.NO_PATH, f"{detail}{tried}")

    def bumped(self, detail: str) -> bool:
        """The robot ran into something it did not see (robot-core's stuck detector): drop
        the path, back off a step, then replan on the map that now has the obstacle marked.
        Returns whether a goal was being pursued (else nothing is done)."""
        if self.goal_xy is None or self.state in (NavState.PAUSED, NavState.GOAL_REACHED):
            return False
        self._drop_path()
        self._recovering_because = detail
        step = self.recovery.start_back_off(self._pose)
        self.events.append(f"{detail}: {step.value}, then replan")
        self._set_state(NavState.RECOVERING, f"{detail}; {step.value}")
        self._command = (0.0, 0.0)
        return True

    def look_around(self, why: str) -> None:
        """Turn in place once to look, with or without a goal (the recovery's turn, no step
        back); a goal is then planned afresh, without one the navigator is idle again. "Map
        the room" starts with it: the map then holds everything around the start beyond the
        camera's near limit before the first frontier is chosen."""
        self._drop_path()
        self._recovering_because = why
        step = self.recovery.start(self._pose, back_off=False)
        self.events.append(f"{why}: {step.value}")
        self._set_state(NavState.RECOVERING, f"{why}; {step.value}")

    def _drop_path(self) -> None:
        """No path to walk, and the follower starts afresh on the next one."""
        self.path_xy = ()
        self.path_length_m = 0.0
        self.follower.reset()

    def _recover(self, pose: Pose2) -> NavOutput:
        before = self.recovery.step_now
        out = self.recovery.step(pose)
        if out.step is not before:
            self.events.append(f"recovery {self.recoveries}: {out.step.value}")
        if out.step is RecoveryStep.REPLAN:
            self.recovery.stop()
            self._map_version = None
            self._last_plan_s = -math.inf
            self._command = (0.0, 0.0)
            if self.goal_xy is None:  # a look around without a goal (:meth:`look_around`)
                self._set_state(NavState.IDLE, f"{self._recovering_because}: done")
            else:
                self._set_state(NavState.PLANNING, "replanning after recovery")
            return NavOutput(0.0, 0.0, self.state, self.detail)
        self._set_state(NavState.RECOVERING, f"{self._recovering_because}; {out.step.value}")
        self._command = (out.forward_m_s, out.yaw_rate_rad_s)
        return NavOutput(out.forward_m_s, out.yaw_rate_rad_s, self.state, self.detail)

    def _start_cell(self, pose: Pose2, plan: npt.NDArray[np.uint8]) -> Cell:
        cells, _ = PLANNING_GRID.world_to_cell([[pose.x_m, pose.y_m]])
        start = (int(cells[0, 0]), int(cells[0, 1]))
        self._start_blocked = not value_traversable(int(plan[start]), unknown_is_traversable=True)
        if not self._start_blocked:
            return start
        best: tuple[float, Cell] | None = None
        for c in _free_cells_around(plan, start, self.config.start_search_cells):
            d = math.hypot(c[0] - start[0], c[1] - start[1])
            if best is None or d < best[0]:
                best = (d, c)
        return best[1] if best is not None else start

    def _record_trail(self, pose: Pose2) -> None:
        p = (pose.x_m, pose.y_m)
        if not self.trail or math.dist(self.trail[-1], p) >= self.config.trail_spacing_m:
            self.trail.append(p)

    def _set_state(self, state: NavState, detail: str) -> None:
        if state is not self.state or detail != self.detail:
            self.state = state
            self.detail = detail
            self.version += 1


def _ahead(path: tuple[tuple[float, float], ...], pose: Pose2) -> tuple[tuple[float, float], ...]:
    """What is left of ``path`` for a robot at ``pose``: from the robot to the vertex after the
    nearest one, then the rest."""
    here = (pose.x_m, pose.y_m)
    nearest = min(range(len(path)), key=lambda i: math.dist(path[i], here))
    return (here, *path[nearest + 1 :]) if nearest + 1 < len(path) else (here, path[-1])


def _length(path: tuple[tuple[float, float], ...]) -> float:
    return float(sum(math.dist(a, b) for a, b in itertools.pairwise(path)))


def _free_along(path: tuple[tuple[float, float], ...], plan: npt.NDArray[np.uint8]) -> bool:
    """Whether no planning cell along ``path`` (past its first point, the robot's own
    position) is blocked or off the map."""
    samples = _resample(path, PLANNING_GRID.resolution_m / 2)[1:]
    if len(samples) == 0:
        return True
    cells, inside = PLANNING_GRID.world_to_cell(samples)
    if not bool(np.all(inside)):
        return False
    return not bool(np.any(is_blocked(plan[cells[:, 0], cells[:, 1]].reshape(1, -1))))


def _free_cells_around(plan: npt.NDArray[np.uint8], centre: Cell, r: int) -> list[Cell]:
    """The cells not blocked within ``r`` cells of ``centre`` (a square, clipped to the map),
    in row-major order."""
    x0, y0 = max(centre[0] - r, 0), max(centre[1] - r, 0)
    x1, y1 = min(centre[0] + r + 1, plan.shape[0]), min(centre[1] + r + 1, plan.shape[1])
    if x0 >= x1 or y0 >= y1:
        return []
    free = np.argwhere(~is_blocked(plan[x0:x1, y0:y1])) + np.array([x0, y0])
    return [(x, y) for x, y in free.tolist()]


def _departs(
    old: tuple[tuple[float, float], ...], new: tuple[tuple[float, float], ...], tol: float
) -> bool:
    """Whether some point of ``new`` (sampled every 0.1 m) is farther than ``tol`` from ``old``."""
    samples = _resample(new, 0.1)
    ref = _resample(old, 0.05)
    if len(samples) == 0 or len(ref) == 0:
        return False
    # Squared distances, one root at the end: the same numbers as np.linalg.norm (x² + y²,
    # then a correctly rounded, monotonic sqrt), without its (N, M, 2) temporary.
    dx = samples[:, 0, None] - ref[None, :, 0]
    dy = samples[:, 1, None] - ref[None, :, 1]
    nearest_sq = (dx * dx + dy * dy).min(axis=1)
    return bool(math.sqrt(float(nearest_sq.max())) > tol)


def _resample(path: tuple[tuple[float, float], ...], step: float) -> npt.NDArray[np.float64]:
    """The path's first point, then each segment split into ``ceil(length / step)`` equal
    parts (at least one), its end points included: (N, 2)."""
    if not path:
        return np.empty((0, 2))
    pts = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    a, b = pts[:-1], pts[1:]
    n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=1) / step)).astype(np.int64)
    seg = np.repeat(np.arange(len(n)), n)
    k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n) + 1
    frac = (k / n[seg])[:, None]
    return np.concatenate([pts[:1], a[seg] + (b[seg] - a[seg]) * frac])
