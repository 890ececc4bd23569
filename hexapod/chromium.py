"""Debian's Chromium as the browser tests, the soak's crowd and the screenshot script run it.

One place for the executable and the flags, so that what the tests measure is what the soak
measures. The machines this runs on have no GPU: WebGL (the 3D view) runs in SwiftShader, in
Chromium's GPU process.

The flags, and why:
- ``--use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader``: WebGL in software
  (without them headless Chromium refuses WebGL and Viser's page shows nothing).
- ``--disable-accelerated-2d-canvas --disable-gpu-rasterization``: the flags above make
  Chromium treat SwiftShader as a GPU, so it also sends the console's 2D canvases (map, depth
  image) and its page raster there, and the console's main thread then waits on a GPU process
  that the 3D view keeps busy. A trivial ``page.evaluate`` on the console with the 3D view
  running took median 365 ms, p95 739 ms with them on the GPU; 9.8 ms, p95 25 ms with these two
  flags (30 calls each, one demo, this 2-core machine). A Chromium that finds no GPU by itself
  does the same: it keeps canvas and raster on the CPU and uses SwiftShader for WebGL only.
- the rest keep a test browser off the network and quiet.
"""

from __future__ import annotations

from pathlib import Path

CHROMIUM_PATH = Path("/usr/bin/chromium")
"""Debian's chromium (never one a test tool downloads)."""

HEADLESS_ARGS: tuple[str, ...] = (
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-accelerated-2d-canvas",
    "--disable-gpu-rasterization",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
