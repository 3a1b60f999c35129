"""SIGINT and SIGTERM stop a run within one step with a final consistent state; SIGKILL loses nothing.

Each test starts ``sphdrive run`` on the dam break (1 283 particles, out = 0.02 s,
about 1 000 steps per wall second on one thread) as a real subprocess, waits
until two PART files exist, sends the signal and checks the files left behind.
"Within one step" is checked as: the process exits within 10 s of the signal
(a step takes about 1 ms here; the rest is Python's start-up-free unwinding and
the final writes), and the stop time is the time of the last step taken, not
the next output time.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver.legacy import read_dt, read_indat, read_particle_file

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"


def start_run(tmp_path: Path) -> tuple[subprocess.Popen[str], Path]:
    gauges = tmp_path / "g.csv"
    gauges.write_text("name,x\nG1,0.05\nG2,0.3\n")
    run = tmp_path / "run"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pysph_driver.cli",
            "run",
            str(DAMBREAK),
            "-o",
            str(run),
            "--tmax",
            "30",
            "--gauges",
            str(gauges),
            "-q",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 120
    while not (run / "PART_0003").exists():  # PART_0002 is then complete (written in order)
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run did not reach PART_0003 in 120 s"
        time.sleep(0.05)
    return proc, run


def check_files_readable(run: Path) -> tuple[dict, int]:
    """Every PART file, DT, the gauges and run.json read back; return run.json and the PART count."""
    indat = read_indat(run / "INDAT")
    parts = sorted(run.glob("PART_*"))
    for part in parts:
        assert read_particle_file(part).shape == (indat.np, 7), part
    summary = json.loads((run / "run.json").read_text())
    with xr.open_dataset(run / "gauges.nc", decode_times=False) as ds:
        assert ds.sizes["gauge"] == 2 and ds.sizes["time"] >= 2
        assert np.all(np.diff(ds.time.values) > 0)
    with xr.open_dataset(run / "gauges_profiles.nc", decode_times=False) as ds:
        assert ds.sizes["time"] >= 2
    assert not list(run.glob(".*.tmp")) or summary["status"] == "running"
    return summary, len(parts)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"]
)
def test_signal_stops_within_a_step_with_a_final_state(
    tmp_path: Path, sig: signal.Signals, code: int
) -> None:
    proc, run = start_run(tmp_path)
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    waited = time.monotonic() - sent
    assert proc.returncode == code, err
    assert waited < 10.0
    assert err.count("\n") == 1 and f"stopped by {sig.name} at t = " in err, err
    summary, n_parts = check_files_readable(run)
    assert summary["status"] == "interrupted" and not summary["completed"]
    assert summary["error"].startswith(f"stopped by {sig.name}")
    # the state at the stop time is EPART, with its DT row, after every PART file
    dt = read_dt(run / "DT")
    assert len(dt) == n_parts + 1
    assert summary["last_output"] == "EPART"
    assert dt.time[-1] == pytest.approx(summary["sim_time"], rel=1e-12)
    assert dt.time[-2] < summary["sim_time"] < dt.time[-2] + 0.02 + 0.01  # not the next output time
    # RESTART names the last PART file, as in SPHysics; the checkpoint holds the stop state
    restart = (run / "RESTART").read_text().split()
    assert int(restart[2]) == n_parts and float(restart[1]) == pytest.approx(dt.time[-2], rel=1e-7)
    assert (run / "sphdrive-checkpoint.npz").is_file()
    assert read_particle_file(run / "EPART").shape[0] == read_indat(run / "INDAT").np


@pytest.mark.slow
def test_sigkill_leaves_readable_files_and_a_progress_record(tmp_path: Path) -> None:
    proc, run = start_run(tmp_path)
    time.sleep(0.3)
    proc.kill()
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    summary, n_parts = check_files_readable(run)
    assert summary["status"] == "running" and not summary["completed"]
    assert summary["last_output"].startswith("PART_") and summary["sim_time"] > 0
    # run.json is written after the files of its output: everything it names exists
    assert (run / summary["last_output"]).exists()
    assert n_parts >= int(summary["last_output"][5:])
