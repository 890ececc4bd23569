"""Pictures of robot-core's world model for the page and the 3D view (no robot logic here).

:func:`render_map` colours a :class:`MapUpdate` — occupancy free / occupied / unknown, and the
planning margin faintly — cropped to the part of the map that is known, as an RGBA image
with row 0 at the largest y (north up) and its bounds in metres. :func:`png` encodes an
image (stdlib zlib, no imaging library); :func:`depth_rgb` colour-maps a depth preview.
"""

from __future__ import annotations

import base64
import struct
import zlib
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.mapping.grid import CellState
from robot_core.messages import DepthPreview, MapUpdate
from robot_core.planning.cells import PlanCell

Rgba = npt.NDArray[np.uint8]

#: Colours (RGBA) of the map picture.
UNKNOWN_RGBA = (30, 41, 66, 255)
FREE_RGBA = (214, 222, 235, 255)
OCCUPIED_RGBA = (234, 88, 12, 255)
MARGIN_RGBA = (245, 190, 120, 255)
MARGIN_ALPHA = 0.4
"""Opacity of the margin tint over free cells (over unknown cells: a third of it)."""
CROP_PAD_CELLS = 12
MIN_HALF_SIZE_M = 1.5
MAP_MIN_M = -10.0
"""World coordinate of cell (0, 0)'s corner (the grids are centred on the start)."""


@dataclass(frozen=True)
class MapPicture:
    image: Rgba
    """(H, W, 4) uint8, row 0 at y_max, column 0 at x_min."""
    bounds_m: tuple[float, float, float, float]
    """x_min, y_min, x_max, y_max of the picture (m, world frame)."""
    resolution_m: float


def render_map(update: MapUpdate) -> MapPicture:
    occupancy = np.asarray(update.occupancy.to_array(), dtype=np.uint8)
    planning = np.asarray(update.planning.to_array(), dtype=np.uint8)
    res = update.occupancy_resolution_m
    factor = max(1, round(update.planning_resolution_m / res))
    margin = np.repeat(np.repeat(planning == PlanCell.MARGIN, factor, 0), factor, 1)
    margin = margin[: occupancy.shape[0], : occupancy.shape[1]]
    rgba = np.empty((*occupancy.shape, 4), dtype=np.uint8)
    rgba[:] = UNKNOWN_RGBA
    free = occupancy == CellState.FREE
    rgba[free] = FREE_RGBA
    tint = np.array(MARGIN_RGBA, dtype=np.float32)
    for cells, alpha in ((free, MARGIN_ALPHA), (occupancy == CellState.UNKNOWN, MARGIN_ALPHA / 3)):
        blend = margin & cells
        rgba[blend] = (rgba[blend] * (1 - alpha) + tint * alpha).astype(np.uint8)
    rgba[occupancy == CellState.OCCUPIED] = OCCUPIED_RGBA
    lo, hi = _known_window(occupancy != CellState.UNKNOWN, res)
    crop = rgba[lo[0] : hi[0], lo[1] : hi[1]]  # [ix, iy]
    image = np.ascontiguousarray(crop.transpose(1, 0, 2)[::-1])  # rows: y descending
    bounds = (
        MAP_MIN_M + lo[0] * res,
        MAP_MIN_M + lo[1] * res,
        MAP_MIN_M + hi[0] * res,
        MAP_MIN_M + hi[1] * res,
    )
    return MapPicture(image, bounds, res)


def _known_window(
    known: npt.NDArray[np.bool_], res: float
) -> tuple[tuple[int, int], tuple[int, int]]:
    """A square window (cell ranges) around the known cells and the start, padded."""
    n = known.shape[0]
    centre = n // 2
    half = round(MIN_HALF_SIZE_M / res)
    ix, iy = np.nonzero(known)
    x0, x1 = (int(ix.min()), int(ix.max()) + 1) if ix.size else (centre, centre)
    y0, y1 = (int(iy.min()), int(iy.max()) + 1) if iy.size else (centre, centre)
    x0, y0 = min(x0, centre - half), min(y0, centre - half)
    x1, y1 = max(x1, centre + half), max(y1, centre + half)
    side = max(x1 - x0, y1 - y0) + 2 * CROP_PAD_CELLS
    cx, cy = (x0 + x1) // 2, (y0 + y1) // 2
    lo = (max(0, cx - side // 2), max(0, cy - side // 2))
    hi = (min(n, lo[0] + side), min(n, lo[1] + side))
    return lo, hi


def png(image: npt.NDArray[np.uint8]) -> bytes:
    """PNG bytes of an (H, W, 3) RGB or (H, W, 4) RGBA uint8 image."""
    h, w, channels = image.shape
    color_type = {3: 2, 4: 6}[channels]
    rows = np.ascontiguousarray(image).reshape(h, w * channels)
    raw = np.hstack([np.zeros((h, 1), dtype=np.uint8), rows]).tobytes()

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw, 6))
        + chunk(b"IEND", b"")
    )


def data_url(png_bytes: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png_bytes).decode()


#: A perceptual (turbo-like) ramp: near = warm, far = cool; index 0 = no return (dark).
_RAMP = np.array(
    [(122, 4, 3), (228, 70, 10), (251, 185, 56), (164, 252, 60), (26, 228, 182), (50, 110, 220)],
    dtype=np.float32,
)


def depth_rgb(preview: DepthPreview) -> tuple[npt.NDArray[np.uint8], tuple[float, float]]:
    """The preview colour-mapped to (H, W, 3) uint8 — stretched over this image's own depths
    (2nd–98th percentile) so near scenes are not all one colour — and the range shown (m).
    Pixels without a return are dark."""
    values = np.asarray(preview.image.to_array(), dtype=np.float32)
    valid = values > 0
    lo_q, hi_q = np.percentile(values[valid], (2, 98)) if valid.any() else (1.0, 255.0)
    hi_q = max(float(hi_q), float(lo_q) + 8.0)
    t = np.clip((values - lo_q) / (hi_q - lo_q), 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(t.astype(np.int32), len(_RAMP) - 2)
    f = (t - i)[..., None]
    rgb = _RAMP[i] * (1 - f) + _RAMP[i + 1] * f
    rgb[~valid] = (18, 24, 38)
    span = preview.max_range_m - preview.min_range_m

    def metres(code: float) -> float:
        return preview.min_range_m + span * (code - 1.0) / 254.0

    return rgb.astype(np.uint8), (metres(float(lo_q)), metres(hi_q))
