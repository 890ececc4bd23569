"""The soak's figure: memory, descriptors and threads per process, tick p99, WebSocket lag."""

from __future__ import annotations

from pathlib import Path

from hexapod.soak.record import MinuteRecord

__all__ = ["plot"]


def plot(records: list[MinuteRecord], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    minutes = [r.elapsed_s / 60.0 for r in records]
    names = sorted({name for r in records for name in r.processes})
    fig, axes = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for name in names:
        series = [r.processes.get(name) for r in records]
        axes[0].plot(minutes, [s.rss_mb if s else None for s in series], marker=".", label=name)
        axes[1].plot(minutes, [s.open_fds if s else None for s in series], marker=".",
                     label=f"{name} fds")  # fmt: skip
        axes[1].plot(minutes, [s.threads if s else None for s in series], linestyle="--",
                     label=f"{name} threads")  # fmt: skip
    axes[0].set_ylabel("RSS (MB)")
    axes[1].set_ylabel("open fds / threads")
    axes[2].plot(minutes, [r.tick_p99_ms for r in records], marker=".", label="tick p99")
    axes[2].plot(minutes, [r.tick_max_ms for r in records], linestyle=":", label="tick max")
    axes[2].set_ylabel("robot-core tick (ms)")
    axes[3].plot(minutes, [r.ws_lag_p99_ms for r in records], marker=".", label="WS lag p99")
    axes[3].plot(minutes, [r.ws_lag_p50_ms for r in records], marker=".", label="WS lag p50")
    axes[3].set_ylabel("state lag (ms)")
    errors = [r.errors + r.log_errors + r.restarts for r in records]
    twin = axes[3].twinx()
    width = 0.8 * (minutes[0] if minutes else 1.0)
    twin.bar(minutes, errors, width=width, alpha=0.3, color="red", label="errors")
    twin.set_ylim(bottom=0, top=max(1, *errors) if errors else 1)
    twin.set_ylabel("errors / minute")
    axes[3].set_xlabel("minutes since the crowd started")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
