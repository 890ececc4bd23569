"""Something in the camera's blind zone ahead: the floor the camera always sees is gone.

The camera (15° down, 0.14 m up) sees the floor ahead between its 0.8 m and 3.5 m limits in a
band of image rows. On open floor every pixel of that band's centre returns a depth; a box
closer than 0.8 m (which the camera cannot range) blanks it — the view is *blocked*. So is a
drop-off. :func:`expected_floor_mask` finds the band once from the camera model (flat floor,
level body, shrunk by a margin of rows for the gait's pitch and bob), and
:func:`blocked_share` says which share of it returned nothing in a frame. Robot-core treats a
blocked view straight ahead that the map does not explain (no mapped obstacle there) while
walking forward as a bump before the touch (:mod:`robot_core.localisation.stuck`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from robot_core.perception import BodyPose, CameraConfig
from robot_core.perception.synthetic_depth import render_depth


def expected_floor_mask(
    camera: CameraConfig,
    body_height_m: float,
    centre_share: float = 0.5,
    margin_rows: int = 6,
) -> npt.NDArray[np.bool_]:
    """Pixels (H, W) that see the floor within range on flat open floor, in the central
    ``centre_share`` of the columns, less ``margin_rows`` rows at the band's top and bottom."""
    pose = BodyPose(z_m=body_height_m)
    depth = render_depth(camera, pose.T_world_body() @ camera.T_body_camera(), ())
    mask = depth > 0.0
    _, w = mask.shape
    cut = round(w * (1.0 - centre_share) / 2.0)
    mask[:, :cut] = False
    mask[:, w - cut :] = False
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return mask
    top, bottom = int(rows[0]) + margin_rows, int(rows[-1]) - margin_rows
    mask[: max(top, 0), :] = False
    mask[bottom + 1 :, :] = False
    return mask


def blocked_share(depth_m: npt.ArrayLike, mask: npt.NDArray[np.bool_]) -> float:
    """Share of the mask's pixels with no depth (0, NaN, inf) in this frame (0 when the mask
    is empty or the image does not match it)."""
    depth = np.asarray(depth_m)
    if depth.shape != mask.shape or not mask.any():
        return 0.0
    d = depth[mask]
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(d) & (d > 0.0)
    return float(1.0 - valid.mean())


__all__ = ["blocked_share", "expected_floor_mask"]
