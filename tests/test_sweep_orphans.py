"""The local pool's run processes end with a sweep that is killed outright (SIGKILL).

A real ``sphdrive sweep`` with two long runs on two workers is started, its two run
processes are found through ``/proc`` (children of the sweep), the sweep gets SIGKILL,
and both run processes must be gone (ended, or a zombie waiting to be reaped) within
``GONE_WITHIN`` seconds. They get SIGTERM from the kernel (`die_with_parent`), stop before
their next step and write their final state; 20 s leaves room for that on the loaded 2-core
VM (an unloaded machine takes well under a second; without the death signal they run on
for the whole 30 s of flow, minutes here, and the test fails).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import REPO

FLUME = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"
SPEC = (
    'case = "flume.txt"\n[set]\ntmax = 30.0\nout = 0.01\n[grid]\ndt = [0.0001, 0.00011]\n[run]\nthreads = 1\n'
)
GONE_WITHIN = 20.0  # seconds


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of ``pid`` from /proc, or None when it has ended."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # after "pid (comm) "
    return fields[0], int(fields[1])


def _children(parent: int) -> list[int]:
    """The live processes whose parent is ``parent``."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            stat = _stat(int(entry.name))
            if stat is not None and stat[1] == parent and stat[0] != "Z":
                pids.append(int(entry.name))
    return pids


def _alive(pid: int) -> bool:
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


@pytest.mark.slow
def test_run_processes_end_when_the_sweep_is_killed(tmp_path: Path) -> None:
    shutil.copy(FLUME, tmp_path / "flume.txt")
    (tmp_path / "s.toml").write_text(SPEC)
    command = [sys.executable, "-m", "pysph_driver.cli", "sweep", str(tmp_path / "s.toml")]
    command += ["-o", str(tmp_path / "sw"), "--workers", "2", "-q"]
    proc = subprocess.Popen(
        command,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        # CONTRIBUTING: a signalled child gets SIGINT back at its default
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # noqa: PLW1509 - no threads here
    )
    runs: list[int] = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            runs = _children(proc.pid)
            started = len(list((tmp_path / "sw").glob("000?-*/run.json")))  # 0000-dt0.0001, ...
            if len(runs) == 2 and started == 2:  # both runs under way
                break
            time.sleep(0.1)
        assert proc.poll() is None and len(runs) == 2, "the sweep did not start its two runs"
        proc.kill()
        proc.wait(timeout=30)
        gone_by = time.monotonic() + GONE_WITHIN
        while time.monotonic() < gone_by and any(_alive(pid) for pid in runs):
            time.sleep(0.1)
        assert not [pid for pid in runs if _alive(pid)], "run processes outlived the killed sweep"
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in runs:  # leave nothing behind if the assertion failed
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_die_with_parent_exits_when_the_parent_is_already_gone() -> None:
    # the window between fork and prctl: a process whose parent is not the one named exits
    # (no process has the pid -1); one that names its parent goes on
    code = "import sys; from pysph_driver.sweep.local import die_with_parent as d; print(d(int(sys.argv[1])))"
    for parent, status, out in ((-1, 128 + signal.SIGTERM, ""), (os.getpid(), 0, "True")):
        run = [sys.executable, "-c", code, str(parent)]
        done = subprocess.run(run, check=False, capture_output=True, text=True, timeout=60)
        assert (done.returncode, done.stdout.strip()) == (status, out), done.stderr
