"""The demo's supervisor: a dead part is restarted after a growing back-off, then forgiven."""

from __future__ import annotations

import pytest

from hexapod.supervisor import STABLE_AFTER_S, Backoff, Supervised


class FakeProcess:
    pid = 4242

    def __init__(self) -> None:
        self.code: int | None = None

    def poll(self) -> int | None:
        return self.code


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def supervised() -> tuple[Supervised, list[FakeProcess], Clock]:
    spawned: list[FakeProcess] = []
    clock = Clock()

    def spawn(_command: list[str]) -> FakeProcess:
        spawned.append(FakeProcess())
        return spawned[-1]

    part = Supervised("robot-core", ["core"], spawn=spawn, clock=clock)  # type: ignore[arg-type]
    part.start()
    return part, spawned, clock


def test_backoff_doubles_and_is_capped() -> None:
    b = Backoff(first_s=0.2, factor=2.0, max_s=1.0)
    assert [b.delay_s(n) for n in (1, 2, 3, 4, 5)] == [0.2, 0.4, 0.8, 1.0, 1.0]
    with pytest.raises(ValueError, match="≥ 1"):
        b.delay_s(0)
    with pytest.raises(ValueError, match="first_s"):
        Backoff(first_s=0.0)


def test_a_dead_part_is_restarted_after_the_backoff(caplog: pytest.LogCaptureFixture) -> None:
    part, spawned, clock = supervised()
    part.poll()
    assert len(spawned) == 1  # running: nothing happens
    spawned[0].code = -9
    part.poll()
    assert "robot-core exited with -9" in caplog.text and len(spawned) == 1
    clock.now += part.backoff.delay_s(1) / 2
    part.poll()
    assert len(spawned) == 1  # not yet
    clock.now += part.backoff.delay_s(1)
    part.poll()
    assert len(spawned) == 2 and part.running() and part.total_restarts == 1


def test_crashing_again_waits_longer_and_a_stable_run_resets_the_backoff() -> None:
    part, spawned, clock = supervised()
    delays = []
    for _ in range(3):
        spawned[-1].code = 1
        part.poll()
        assert part.restart_at is not None
        delays.append(part.restart_at - clock.now)
        clock.now = part.restart_at
        part.poll()
    assert delays == pytest.approx([part.backoff.delay_s(n) for n in (1, 2, 3)])
    assert delays[0] < delays[1] < delays[2]
    clock.now += STABLE_AFTER_S
    part.poll()  # stayed up long enough: forgiven
    assert part.restarts == 0
    spawned[-1].code = 1
    part.poll()
    assert part.restart_at == pytest.approx(clock.now + part.backoff.delay_s(1))
