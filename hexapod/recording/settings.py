"""What a recording keeps and how files are cut: one typed, frozen, validated settings object."""

from __future__ import annotations

from dataclasses import dataclass

from robot_core.errors import ConfigError


@dataclass(frozen=True)
class RecordingSettings:
    """Defaults keep a demo under 5 MB per minute (measured by ``hexapod bench``).

    Every state (40 Hz), event, navigation status and depth frame is kept; the maps — 160 kB
    of cells each, changing with every depth frame — at ``map_hz``; the point cloud at
    ``cloud_hz``.
    """

    map_hz: float = 1.0
    cloud_hz: float = 2.0
    split_size_mb: float = 512.0
    """Start the next file once one reaches this size."""
    split_minutes: float = 30.0
    """… or once it spans this much log time."""
    chunk_size_kb: int = 256
    """MCAP chunk size (uncompressed). A process killed with SIGKILL loses at most one chunk."""
    compression: str = "zstd"
    """``zstd``, ``lz4`` or ``none``."""
    compression_level: int = 0
    """0: the library's default."""

    def __post_init__(self) -> None:
        if not self.map_hz > 0 or not self.cloud_hz > 0:
            raise ConfigError("recording map_hz and cloud_hz must be > 0")
        if not self.split_size_mb > 0 or not self.split_minutes > 0:
            raise ConfigError("recording split_size_mb and split_minutes must be > 0")
        if not 4 <= self.chunk_size_kb <= 65536:
            raise ConfigError(f"recording chunk_size_kb must be 4–65536, not {self.chunk_size_kb}")
        if self.compression not in ("zstd", "lz4", "none"):
            raise ConfigError(
                f"recording compression must be zstd, lz4 or none, not {self.compression!r}"
            )
