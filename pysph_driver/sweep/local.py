"""The local backend: a `concurrent.futures.Executor` that gives every run a fresh process.

`ProcessPoolExecutor` would do the scheduling, but a worker that dies (killed for memory,
a crash in the kernel) breaks its whole pool and ends every run in flight. Here at most
``workers`` threads each start one ``python -m pysph_driver.sweep.local JOB RESULT`` per
call and wait for it: a process that dies fails its own run only, every run starts with
``OMP_NUM_THREADS`` set before the kernel loads, and its memory is returned when it ends.
The processes run in sessions of their own, so that a Ctrl-C at the terminal reaches only
the sweep, which then asks each run to stop once (`LocalPool.interrupt`), as ``kill -INT``
would: the runs write their final state and are recorded as interrupted.

A run's process must not outlive the sweep: a parent killed outright (SIGKILL, the OOM
killer) cannot stop its runs. On Linux each process asks the kernel, first thing, for
SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``, `die_with_parent`), and exits at
once if the parent is already gone (the window between the fork and the ``prctl``). SIGTERM
is the signal a run handles like SIGINT: it stops before its next step with its final state
and checkpoint, so a resumed sweep continues it. The kernel delivers it whatever the run is
doing; a parent-pid watchdog thread in the run would need the interpreter, which a long
kernel call can hold, and would poll. Linux sends it when the *thread* that started the
process ends: that is the pool thread, which waits for the process to end. Elsewhere
(no ``prctl``) the runs are not stopped with the parent.
"""

from __future__ import annotations

import ctypes
import os
import pickle
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

__all__ = ["LocalPool", "WorkerDied", "die_with_parent"]

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


class WorkerDied(RuntimeError):
    """The process of a call ended without a result (a signal, or an error before the call).

    ``exit_code`` is the shell's status of that process (128 + the signal number if killed).
    """

    def __init__(self, message: str, exit_code: int = 1) -> None:
        super().__init__(message)
        self.exit_code = exit_code

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.args[0], self.exit_code)


class LocalPool(Executor):
    """At most ``workers`` calls at once, each in a new Python process with ``threads`` OpenMP threads."""

    def __init__(self, workers: int, threads: int) -> None:
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sphdrive-sweep")
        self._env = {**os.environ, "OMP_NUM_THREADS": str(threads), "OPENBLAS_NUM_THREADS": "1"}
        self._live: set[subprocess.Popen[bytes]] = set()
        self._lock = threading.Lock()
        self._stopping = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Call ``fn(*args, **kwargs)`` (picklable) in a new process; its result or `WorkerDied`."""
        return self._pool.submit(self._call, fn, args, kwargs)

    def interrupt(self) -> None:
        """Ask every running call's process to stop (SIGINT) and start no new one."""
        with self._lock:
            self._stopping = True
            for proc in self._live:
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Wait for the running calls; drop the queued ones with ``cancel_futures``."""
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)

    def _call(self, fn: Callable[..., Any], args: tuple, kwargs: dict) -> Any:
        with tempfile.TemporaryDirectory(prefix="sphdrive-sweep-") as tmp:
            job, result = Path(tmp) / "job.pickle", Path(tmp) / "result.pickle"
            job.write_bytes(pickle.dumps((fn, args, kwargs)))
            parent = str(os.getpid())
            command = [sys.executable, "-m", "pysph_driver.sweep.local", str(job), str(result), parent]
            with self._lock:
                if self._stopping:
                    raise WorkerDied("not started: the sweep was interrupted")
                proc = subprocess.Popen(
                    command,
                    env=self._env,
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE,
                    start_new_session=True,
                )
                self._live.add(proc)
            try:
                _, err = proc.communicate()
            finally:
                with self._lock:
                    self._live.discard(proc)
            if proc.returncode == 0 and result.is_file():
                return pickle.loads(result.read_bytes())
            code = proc.returncode
            raise WorkerDied(_why(code, err), 128 - code if code < 0 else code)


def _why(code: int, err: bytes) -> str:
    if code < 0:
        name = signal.Signals(-code).name
        hint = " (out of memory?)" if name == "SIGKILL" else ""
        return f"the run's process was killed by {name}{hint}"
    lines = [line for line in err.decode(errors="replace").splitlines() if line.strip()]
    return f"the run's process exited with status {code}" + (f": {lines[-1][:300]}" if lines else "")


def die_with_parent(parent: int, sig: int = signal.SIGTERM) -> bool:
    """Have ``sig`` sent to this process when its parent ``parent`` ends (Linux); False elsewhere.

    Exits with status 128 + ``sig`` if ``parent`` has already ended (this process was
    handed to another parent before the request was made).
    """
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, ctypes.c_ulong(sig), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent:
        os._exit(128 + sig)
    return True


def main(argv: list[str]) -> int:
    """``python -m pysph_driver.sweep.local JOB RESULT PARENT``: unpickle a call, pickle its result.

    PARENT is the pid of the sweep: this process ends with it (`die_with_parent`).
    """
    die_with_parent(int(argv[2]))
    job, result = (Path(a) for a in argv[:2])
    fn, args, kwargs = pickle.loads(job.read_bytes())
    data = pickle.dumps(fn(*args, **kwargs))
    tmp = result.with_name(f".{result.name}.tmp")
    tmp.write_bytes(data)
    tmp.replace(result)  # whole, or not at all
    if os.getppid() != int(argv[2]):  # the sweep died: nobody will read the result or clear up
        for path in (job, result):
            path.unlink(missing_ok=True)
        job.parent.rmdir()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
