"""Figures of scenario runs (matplotlib, Agg): the map with the planned and walked paths."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.colors import ListedColormap

from robot_core.mapping import OCCUPANCY_GRID
from robot_core.runtime.core import RobotCore

#: CellState colours: free, occupied, unknown.
STATE_COLOURS = ListedColormap(["#f4f1ea", "#8b2e16", "#c9c9c9"])


def plot_planning_run(
    path: Path,
    core: RobotCore,
    planned: Sequence[Sequence[tuple[float, float]]],
    walked_xy: npt.NDArray[np.float64],
    goal: tuple[float, float],
    title: str,
) -> None:
    """Like the thesis's Fig. 4.9: map, planned path(s), walked path, robot and goal."""
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    if core.world is not None:
        states = core.world.occupancy_states()
        lo = OCCUPANCY_GRID.min_m
        hi = -lo
        ax.imshow(
            states.T,
            origin="lower",
            extent=(lo, hi, lo, hi),
            cmap=STATE_COLOURS,
            vmin=0,
            vmax=2,
            interpolation="nearest",
        )
    for i, p in enumerate(planned):
        pts = np.array(p)
        last = i == len(planned) - 1
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            color="#1f5fbf",
            lw=2.0 if last else 0.8,
            alpha=1.0 if last else 0.35,
            label="planned path" if last else None,
        )
    ax.plot(
        walked_xy[:, 0], walked_xy[:, 1], color="#e07b00", lw=2.0, label="walked (ground truth)"
    )
    ax.plot(*walked_xy[0], "o", color="#333333", label="start")
    ax.plot(*walked_xy[-1], "^", color="#e07b00", ms=10, label="robot")
    ax.plot(*goal, "*", color="#2a9d3a", ms=16, label="goal")
    xs = np.concatenate([walked_xy[:, 0], [goal[0]]])
    ys = np.concatenate([walked_xy[:, 1], [goal[1]]])
    pad = 1.0
    ax.set_xlim(xs.min() - pad, xs.max() + pad)
    ax.set_ylim(ys.min() - pad, ys.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{title}: occupancy map (free / occupied / unknown), paths")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
