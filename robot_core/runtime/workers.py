"""Workers that run a stateful core off the control thread: newest job only, newest result out.

A *core* is a plain object with ``handle(job) -> result`` (the world model's depth mapper,
the navigator's path planner): pure computation, no clock, no I/O. An executor runs it

- ``inline`` — in the caller's thread, at once (the old in-tick path; deterministic, used by
  scenarios and tests),
- ``thread`` — in one daemon thread of this process (numpy/OpenCV work releases the GIL),
- ``process`` — in a child process (``spawn``), for pure-Python work that holds the GIL.

The caller (robot-core's tick) only ever calls :meth:`Executor.submit` and
:meth:`Executor.latest`; neither waits for the worker. ``submit`` replaces a job that the
worker has not started yet (stale jobs are dropped and counted, never queued), and
``latest`` returns the newest result as an immutable object (a reference read). Results
never go back in time: each result carries the sequence number of the job it answers.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import signal
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from multiprocessing import resource_tracker
from multiprocessing.connection import Connection
from typing import Generic, Protocol, TypeVar

log = logging.getLogger(__name__)

J = TypeVar("J")
R = TypeVar("R")
J_contra = TypeVar("J_contra", contravariant=True)
R_co = TypeVar("R_co", covariant=True)

#: Latencies kept per executor for measurements (bounded).
MAX_LATENCY_SAMPLES = 20_000


class WorkerMode(Enum):
    INLINE = "inline"
    THREAD = "thread"
    PROCESS = "process"


class Core(Protocol[J_contra, R_co]):
    def handle(self, job: J_contra) -> R_co: ...


@dataclass(frozen=True)
class Done(Generic[R]):
    """One result with the sequence number of the job it answers and its wall-clock times."""

    seq: int
    result: R
    submitted_s: float
    """``time.monotonic()`` when the job was submitted (same clock in every process)."""
    done_s: float
    """``time.monotonic()`` when the result was available to the tick."""

    @property
    def latency_s(self) -> float:
        return self.done_s - self.submitted_s


class JobFailed(Exception):
    """A job failed where it ran (the child process): its message says how."""


class WorkerGone(Exception):
    """The worker can answer no more jobs (its process ended or the pipe closed)."""


@dataclass
class ExecutorStats:
    submitted: int = 0
    dropped: int = 0
    """Jobs replaced by a newer one before the worker started them."""
    handled: int = 0
    failed: int = 0


class Executor(Generic[J, R]):
    """Common part: the newest-only slot, the newest result, the statistics."""

    mode: WorkerMode

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._pending: tuple[int, J, float] | None = None
        self._seq = 0
        self._latest: Done[R] | None = None
        self.stats = ExecutorStats()
        self.latencies_s: deque[float] = deque(maxlen=MAX_LATENCY_SAMPLES)
        self._closed = False

    def submit(self, job: J) -> int:
        """Hand the worker a job (never blocks); returns its sequence number."""
        with self._lock:
            if self._closed:
                raise RuntimeError("executor is closed")
            self._seq += 1
            if self._pending is not None:
                self.stats.dropped += 1
            self._pending = (self._seq, job, time.monotonic())
            self.stats.submitted += 1
            self._wake.notify()
            return self._seq

    def latest(self) -> Done[R] | None:
        """The newest result (None before the first); a reference read, never waits."""
        return self._latest

    @property
    def busy(self) -> bool:
        """Whether a job is waiting to be started (for tests and benches)."""
        return self._pending is not None

    def _take(self, timeout_s: float | None = None) -> tuple[int, J, float] | None:
        with self._wake:
            if self._pending is None and not self._closed:
                self._wake.wait(timeout_s)
            job, self._pending = self._pending, None
            return job

    def _serve(self, name: str) -> None:
        """The worker thread's loop (thread and process executors): take the newest job, answer
        it with :meth:`_answer`, publish the result; until closed or the worker is gone."""
        while True:
            taken = self._take()
            if taken is None:
                if self._closed:
                    return
                continue
            seq, job, submitted_s = taken
            try:
                result = self._answer(job)
            except WorkerGone:
                if not self._closed:
                    log.error("%s: worker process ended", name)
                return
            except JobFailed as exc:
                self.stats.failed += 1
                log.error("%s: job %d failed: %s", name, seq, exc)
                continue
            except Exception:
                self.stats.failed += 1
                log.exception("%s: job %d failed", name, seq)
                continue
            self._publish(seq, result, submitted_s)

    def _answer(self, job: J) -> R:
        """The result of ``job`` (run on the worker thread); raises :class:`JobFailed` for a
        job that failed elsewhere, :class:`WorkerGone` when no more jobs can be answered."""
        raise NotImplementedError

    def _publish(self, seq: int, result: R, submitted_s: float) -> None:
        done = Done(seq, result, submitted_s, time.monotonic())
        current = self._latest
        if current is None or current.seq < seq:
            self._latest = done
        self.latencies_s.append(done.latency_s)
        self.stats.handled += 1

    def wait_idle(self, timeout_s: float) -> bool:
        """Block until every submitted job has a result (tests and synchronous callers only)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            latest = self._latest
            if self._pending is None and latest is not None and latest.seq == self._seq:
                return True
            time.sleep(0.001)
        return False

    def close(self) -> None:
        with self._wake:
            self._closed = True
            self._wake.notify_all()


class InlineExecutor(Executor[J, R]):
    """Runs the core in the submitting thread, at once (deterministic)."""

    mode = WorkerMode.INLINE

    def __init__(self, core: Core[J, R]) -> None:
        super().__init__()
        self.core = core

    def submit(self, job: J) -> int:
        seq = super().submit(job)
        taken = self._take(0.0)
        assert taken is not None
        try:
            result = self.core.handle(job)
        except Exception:
            self.stats.failed += 1
            raise
        self._publish(seq, result, taken[2])
        return seq


class ThreadExecutor(Executor[J, R]):
    """Runs the core in one daemon thread."""

    mode = WorkerMode.THREAD

    def __init__(self, core: Core[J, R], name: str) -> None:
        super().__init__()
        self.core = core
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        self._serve(self._thread.name)

    def _answer(self, job: J) -> R:
        return self.core.handle(job)

    def close(self) -> None:
        super().close()
        self._thread.join(timeout=1.0)  # a daemon thread: a job still running is abandoned


@dataclass(frozen=True)
class _Failed:
    detail: str


def _child_main(factory: Callable[[], Core[object, object]], conn: Connection) -> None:
    """The child process: build the core, then answer jobs until told to stop (None) or the
    pipe closes. Ctrl-C reaches the whole process group: the parent decides when we stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    core = factory()
    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        try:
            conn.send(core.handle(job))
        except Exception as exc:  # the child never dies of one bad job
            log.exception("worker process: job failed")
            conn.send(_Failed(repr(exc)))


class ProcessExecutor(Executor[J, R]):
    """Runs a core built by ``factory`` (picklable: a module-level class or partial) in a
    ``spawn``-ed child process. One parent thread forwards the newest job and receives its
    result; it waits in pipe I/O with the GIL released, so the tick never waits for it."""

    mode = WorkerMode.PROCESS

    def __init__(self, factory: Callable[[], Core[J, R]], name: str) -> None:
        super().__init__()
        context = multiprocessing.get_context("spawn")
        self._conn, child_conn = context.Pipe(duplex=True)
        self._process = context.Process(
            target=_child_main, args=(factory, child_conn), name=name, daemon=True
        )
        self._process.start()
        child_conn.close()
        self._thread = threading.Thread(target=self._run, name=f"{name}-io", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        self._serve(self._process.name)

    def _answer(self, job: J) -> R:
        try:
            self._conn.send(job)
            result = self._conn.recv()
        except (EOFError, OSError) as exc:
            raise WorkerGone(str(exc)) from exc
        if isinstance(result, _Failed):
            raise JobFailed(result.detail)
        return result

    def close(self) -> None:
        """Stop at once: a job in flight is abandoned (its answer would come too late), the
        child asked to stop if idle and terminated otherwise, within about a second."""
        super().close()
        self._thread.join(timeout=0.05)
        if not self._thread.is_alive():  # idle: ask the child to stop
            with contextlib.suppress(OSError):
                self._conn.send(None)
            self._process.join(timeout=0.2)
        if self._process.is_alive():  # busy (its answer would come too late) or slow to go
            self._process.terminate()
            self._process.join(timeout=1.0)
        if self._process.is_alive():
            self._process.kill()
            self._process.join(timeout=1.0)
        self._thread.join(timeout=1.0)
        self._conn.close()


def stop_process_support() -> None:
    """Stop the ``spawn`` context's resource tracker, once every worker process has closed.

    The first spawned worker starts that helper process; left alone it notices our exit only
    after we are gone, so whoever supervises robot-core (the demo launcher, a test's stack
    check, systemd) sees a grandchild outlive it. Its stop is private API (Python ≥ 3.8):
    where it is missing the tracker simply ends a moment later, as before."""
    tracker = getattr(resource_tracker, "_resource_tracker", None)
    stop = getattr(tracker, "_stop", None)
    started_here = getattr(tracker, "_pid", None) is not None  # not a child's inherited one
    if stop is not None and started_here and not multiprocessing.active_children():
        stop()


def make_executor(mode: WorkerMode, factory: Callable[[], Core[J, R]], name: str) -> Executor[J, R]:
    """An executor of ``mode`` running the core ``factory()`` builds."""
    if mode is WorkerMode.INLINE:
        return InlineExecutor(factory())
    if mode is WorkerMode.THREAD:
        return ThreadExecutor(factory(), name)
    return ProcessExecutor(factory, name)


__all__ = [
    "Core",
    "Done",
    "Executor",
    "ExecutorStats",
    "InlineExecutor",
    "ProcessExecutor",
    "ThreadExecutor",
    "WorkerMode",
    "make_executor",
    "stop_process_support",
]
