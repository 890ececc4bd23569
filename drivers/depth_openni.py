"""An Xtion / Kinect-class depth camera through OpenNI2 (the ``openni`` Python bindings).

A thread reads 320×240 depth frames (1 mm units) and keeps the newest; :meth:`latest` hands
it to the backend as metres (float32, 0 where the camera saw nothing) with its capture
stamp. When the bindings, the OpenNI2 library or the device is missing, opening raises a
:class:`~robot_core.errors.HardwareError` that says which and how to fix it.

NOT TESTED ON A DEVICE: no camera was available while this was written; the tests cover only
the missing-library message and the frame conversion.
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

import numpy as np
import numpy.typing as npt

from robot_core.errors import HardwareError

log = logging.getLogger(__name__)

WIDTH_PX = 320
HEIGHT_PX = 240
FPS = 30


def depth_m_from_mm(buffer: Any, width_px: int, height_px: int) -> npt.NDArray[np.float32]:
    """A frame's uint16 millimetre buffer as a (height, width) float32 image in metres."""
    mm = np.frombuffer(buffer, dtype=np.uint16)
    if mm.size != width_px * height_px:
        raise HardwareError(f"depth frame has {mm.size} pixels, expected {width_px}×{height_px}")
    return (mm.reshape(height_px, width_px).astype(np.float32) / 1000.0).copy()


class OpenNiDepthCamera:
    def __init__(self, library_dir: str | None = None, clock: Any = time.monotonic) -> None:
        try:
            from openni import _openni2 as c_api
            from openni import openni2
        except ImportError as exc:
            raise HardwareError(
                "the depth camera needs the OpenNI2 Python bindings: pip install openni, and "
                "the OpenNI2 library (Debian: apt install libopenni2-0)"
            ) from exc
        try:
            openni2.initialize(library_dir)
        except Exception as exc:
            raise HardwareError(
                f"cannot load the OpenNI2 library ({exc}); install libopenni2-0 or pass its "
                "directory (dynamixel.openni_library_dir)"
            ) from exc
        try:
            self._device = openni2.Device.open_any()
        except Exception as exc:
            openni2.unload()
            raise HardwareError(
                f"no OpenNI2 depth camera found ({exc}): is the Xtion plugged in (lsusb)?"
            ) from exc
        self._openni2 = openni2
        self._stream = self._device.create_depth_stream()
        self._stream.set_video_mode(
            c_api.OniVideoMode(
                pixelFormat=c_api.OniPixelFormat.ONI_PIXEL_FORMAT_DEPTH_1_MM,
                resolutionX=WIDTH_PX,
                resolutionY=HEIGHT_PX,
                fps=FPS,
            )
        )
        self._stream.start()
        self._clock = clock
        self._latest: tuple[npt.NDArray[np.float32], float] | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="openni-depth", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                frame = self._stream.read_frame()
                depth = depth_m_from_mm(frame.get_buffer_as_uint16(), WIDTH_PX, HEIGHT_PX)
            except Exception:
                log.exception("depth camera read failed")
                return
            with self._lock:
                self._latest = (depth, self._clock())

    def latest(self) -> tuple[npt.NDArray[np.float32], float] | None:
        """The newest (depth image in metres, capture time on ``clock``), or None yet."""
        with self._lock:
            return self._latest

    def close(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        self._stream.stop()
        self._thread.join(timeout=1.0)
        self._openni2.unload()
