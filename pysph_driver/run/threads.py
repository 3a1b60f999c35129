"""The threads of a run: the kernel thread, the signal handlers and the output writer.

The time loop of `pysph_driver.run.loop` runs in a `KernelThread` (the main thread
stays free for SIGINT and SIGTERM, which `StopSignals` turns into a stop request
to the kernel), and its files are written by an `OutputWriter` while the kernel
computes the next interval.
"""

from __future__ import annotations

import signal
import threading
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from typing import TypeVar

from ..solver.core import set_num_threads

__all__ = ["KernelThread", "OutputWriter", "StopSignals"]

_T = TypeVar("_T")


class KernelThread:
    """The one thread in which a run's time loop executes.

    OpenMP's thread count is a per-thread setting, so it is set in this thread
    before the first call. The main thread waits for each call in a way that
    lets Python's signal handlers run meanwhile.
    """

    def __init__(self, threads: int) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sphdrive-kernel")
        self.call(set_num_threads, threads)

    def call(self, func: Callable[..., _T], *args: object) -> _T:
        """``func(*args)`` in the kernel thread; its result or its exception."""
        return self._pool.submit(func, *args).result()

    def close(self) -> None:
        """Stop the thread (after the call in progress, if any)."""
        self._pool.shutdown(wait=True)


class StopSignals:
    """SIGINT and SIGTERM, while installed, ask the solver to stop before its next step.

    ``signal_name`` is set by the first signal; a second one raises
    `KeyboardInterrupt` at once. Outside the main thread nothing is installed
    (Python delivers signals to the main thread only).
    """

    def __init__(self, request_stop: Callable[[], None]) -> None:
        self.signal_name: str | None = None
        self._request_stop = request_stop

    def _handle(self, signum: int, frame: object) -> None:
        if self.signal_name is not None:
            raise KeyboardInterrupt
        self.signal_name = signal.Signals(signum).name
        self._request_stop()

    @contextmanager
    def installed(self) -> Iterator[StopSignals]:
        """Install the handlers for the duration of the ``with`` block, then restore the old ones."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        old = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)


class OutputWriter:
    """One background thread that writes the output files in submission order.

    The kernel releases the GIL while it advances, so the files of one output
    are written while the next interval is computed. At most ``max_pending``
    tasks wait (two: an ENERGY row often comes a few steps after a PART file,
    and must not wait for that PART file to be written); a submit beyond them
    waits for the oldest, and errors are re-raised here. The files of one output
    step (PART, gauges, ENERGY, checkpoint) are `add`-ed and submitted together by
    `flush`.
    """

    def __init__(self, max_pending: int = 2) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sphdrive-output")
        self._pending: deque[Future[object]] = deque()
        self._batch: list[Callable[[], object]] = []
        self.max_pending = max_pending

    def add(self, task: Callable[[], object]) -> None:
        """Queue ``task`` for the next `flush` (nothing is written yet)."""
        self._batch.append(task)

    def flush(self) -> None:
        """Submit the queued tasks as one, after those submitted before."""
        batch, self._batch = self._batch, []
        if batch:

            def run_batch() -> None:
                for task in batch:
                    task()

            self.submit(run_batch)

    def submit(self, task: Callable[[], object]) -> None:
        """Write ``task``'s files after those submitted before."""
        while self._pending and (self._pending[0].done() or len(self._pending) >= self.max_pending):
            self._pending.popleft().result()
        self._pending.append(self._pool.submit(task))

    def wait(self) -> None:
        """Block until everything submitted is written; re-raise a writing error."""
        while self._pending:
            self._pending.popleft().result()

    def close(self) -> None:
        """Finish the queued and submitted writes and stop the thread."""
        try:
            self.flush()
            self.wait()
        finally:
            self._pool.shutdown(wait=True)
