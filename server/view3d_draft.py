"""Shift-click waypoints in the 3D view: a mission drafted by one Viser client, then started.

As on the page's map: each shift-click on the floor adds a numbered waypoint (drawn for that
client only, joined by its route); the panel's "▶ Start mission" sends them as one mission
(the same command as ``POST /api/robots/{id}/mission``), "Clear" forgets them. Each Viser
client has its own draft; it goes when the client does.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import viser

from hexapod.server.mission_api import MAX_WAYPOINTS
from hexapod.server.view3d_world import MISSION_ROUTE_RGB, PATH_Z_M, Point, polyline_segments

log = logging.getLogger(__name__)

DRAFT_RGB = (250, 204, 21)
"""Drafted waypoints: amber like the page's not-yet-sent ones."""
DRAFT_NODE = "/draft"


@dataclass
class MissionDraft:
    """Waypoints in the order they were shift-clicked (world frame, m)."""

    waypoints: list[Point] = field(default_factory=list)
    loop: bool = False

    def add(self, xy: Point) -> int:
        """Append a waypoint; its number (1-based). ValueError past the mission's limit."""
        if len(self.waypoints) >= MAX_WAYPOINTS:
            raise ValueError(f"a mission holds at most {MAX_WAYPOINTS} waypoints")
        self.waypoints.append((round(float(xy[0]), 2), round(float(xy[1]), 2)))
        return len(self.waypoints)

    def route(self) -> list[Point]:
        """The polyline joining them (closed when looping, as a started mission is drawn)."""
        points = list(self.waypoints)
        if self.loop and len(points) > 2:
            points.append(points[0])
        return points


class DraftPanel:
    """One client's draft: its markers (``client.scene``) and its panel (``client.gui``).

    ``on_start(client, draft)`` is called by "▶ Start mission"; it returns True when the
    mission was accepted (the draft is then cleared)."""

    def __init__(
        self,
        client: viser.ClientHandle,
        on_start: Callable[[viser.ClientHandle, MissionDraft], bool],
    ) -> None:
        self.client = client
        self.draft = MissionDraft()
        self._on_start = on_start
        with client.gui.add_folder("Mission (shift-click the floor)"):
            self._loop = client.gui.add_checkbox("Loop (patrol)", initial_value=False)
            self._start = client.gui.add_button("▶ Start mission", disabled=True)
            self._clear = client.gui.add_button("Clear waypoints", disabled=True)
        self._loop.on_update(lambda _: self._set_loop())
        self._start.on_click(lambda _: self._started())
        self._clear.on_click(lambda _: self.clear())
        client.gui.main_panel.expand()  # the view starts with it folded away

    def add(self, xy: Point) -> int:
        number = self.draft.add(xy)
        self._redraw()
        return number

    def clear(self) -> None:
        self.draft.waypoints.clear()
        self._redraw()

    def _set_loop(self) -> None:
        self.draft.loop = bool(self._loop.value)
        self._redraw()

    def _started(self) -> None:
        if self.draft.waypoints and self._on_start(self.client, self.draft):
            self.clear()

    def _redraw(self) -> None:
        n = len(self.draft.waypoints)
        self._start.label = f"▶ Start mission ({n})" if n else "▶ Start mission"
        self._start.disabled = self._clear.disabled = n == 0
        scene = self.client.scene
        scene.remove_by_name(DRAFT_NODE)
        if not n:
            return
        scene.add_frame(DRAFT_NODE, show_axes=False)
        segments = polyline_segments(self.draft.route(), PATH_Z_M + 0.006)
        if len(segments):
            colors = np.broadcast_to(np.array(MISSION_ROUTE_RGB, dtype=np.uint8), segments.shape)
            scene.add_line_segments(
                f"{DRAFT_NODE}/route", segments, colors.copy(), thickness=2.5,
                thickness_units="screen",
            )  # fmt: skip
        for number, (x, y) in enumerate(self.draft.waypoints, start=1):
            name = f"{DRAFT_NODE}/waypoint_{number}"
            scene.add_icosphere(name, radius=0.03, color=DRAFT_RGB, position=(x, y, 0.03))
            scene.add_label(
                f"{name}/number", str(number), position=(0.0, 0.0, 0.07),
                anchor="bottom-center", font_screen_scale=1.4,
            )  # fmt: skip


__all__ = ["DRAFT_NODE", "DraftPanel", "MissionDraft"]
