"""``run --resume`` continues a finished, interrupted or killed run bit for bit.

A run stopped at an output time (a shorter tmax), by SIGINT at an arbitrary step or by
SIGKILL, and then resumed, must leave exactly the files of the run that never stopped:
byte-identical PART_####, EPART, DT, ENERGY and RESTART, and the same NetCDF gauge
records (no gap, no duplicate time). Checked for the predictor-corrector (an
SF2005-like flume: piston, repulsive walls, laminar + SPS, Shepard filter, vorticity)
and the symplectic integrator (KGC, SPS, dynamic boundaries), and for the dam break
under signals.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver.cli import main
from pysph_driver.run.runner import resume_run, run_case

from .conftest import REPO

CASES = REPO / "tests" / "regression" / "cases"
COMPARED = ("EPART", "DT", "ENERGY", "RESTART")


def case_copy(tmp_path: Path, name: str, tmax: float, out: float) -> Path:
    """A regression case file with its own tmax and output interval."""
    lines = (CASES / f"{name}.txt").read_text().splitlines()
    for k, line in enumerate(lines):
        if "Input the tmax and out" in line:
            lines[k] = f"{tmax},{out}\t\tInput the tmax and out [s]"
    path = tmp_path / f"{name}.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def assert_same_run(a: Path, b: Path) -> None:
    """The legacy outputs of two run directories are byte-identical, the gauges equal."""
    parts_a = sorted(p.name for p in a.glob("PART_*"))
    assert parts_a == sorted(p.name for p in b.glob("PART_*")) and parts_a
    vort = sorted(p.name for p in a.glob("VORT_*"))
    for name in (*parts_a, *vort, *COMPARED):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    for nc in ("gauges.nc", "gauges_profiles.nc"):
        if not (a / nc).exists():
            continue
        with (
            xr.open_dataset(a / nc, decode_times=False) as da,
            xr.open_dataset(b / nc, decode_times=False) as db,
        ):
            assert np.array_equal(da.time.values, db.time.values), nc
            for var in da.data_vars:
                va, vb = da[var].values, db[var].values
                nan = va.dtype.kind == "f"
                assert np.array_equal(va, vb, equal_nan=nan), (nc, var)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sf2005_mini", "kgc_symplectic_sps"])
def test_a_finished_run_resumed_to_a_later_tmax_is_the_uninterrupted_run(tmp_path: Path, name: str) -> None:
    case = case_copy(tmp_path, name, tmax=0.05, out=0.01)
    gauges = tmp_path / "g.csv"
    gauges.write_text("name,x\nG1,0.1\nG2,0.3\n" if name == "sf2005_mini" else "name,x\nG1,0.1\n")
    run_case(case, tmp_path / "whole", gauges=gauges, progress=False)
    run_case(case, tmp_path / "parts", tmax=0.021, gauges=gauges, progress=False)
    summary = resume_run(tmp_path / "parts", tmax=0.05, progress=False)
    assert summary.completed and summary.resumed_from == pytest.approx(0.021, abs=0.002)
    assert_same_run(tmp_path / "whole", tmp_path / "parts")
    # and once more, in two further pieces: to an output time, then past the end
    run_case(case, tmp_path / "three", tmax=0.01, gauges=gauges, progress=False)
    resume_run(tmp_path / "three", tmax=0.03, progress=False)
    resume_run(tmp_path / "three", tmax=0.05, progress=False)
    assert_same_run(tmp_path / "whole", tmp_path / "three")


def test_resume_refusals(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = case_copy(tmp_path, "sf2005_mini", tmax=0.012, out=0.01)
    run_case(case, tmp_path / "r", progress=False)
    assert main(["run", "--resume", str(tmp_path / "r"), "-q"]) == 4  # already at the case's tmax
    assert "give a larger --tmax" in capsys.readouterr().err
    assert main(["run", str(case), "--resume", str(tmp_path / "r")]) == 2
    assert "CASE file, or --resume" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["solve", str(tmp_path / "empty"), "--resume"]) == 2
    assert "no INDAT or IPART" in capsys.readouterr().err
    indat = (tmp_path / "r" / "INDAT").read_text().splitlines()
    indat[1] = "3"  # another integrator: the checkpoint does not belong to these inputs
    (tmp_path / "r" / "INDAT").write_text("\n".join(indat) + "\n")
    assert main(["solve", str(tmp_path / "r"), "--resume", "--tmax", "0.05", "-q"]) == 4
    assert "differ from those of the checkpoint (i_algorithm)" in capsys.readouterr().err
    (tmp_path / "r" / "sphdrive-checkpoint.npz").write_bytes(b"not a checkpoint")
    assert main(["run", "--resume", str(tmp_path / "r"), "--tmax", "0.05", "-q"]) == 2
    assert "not a readable sphdrive checkpoint" in capsys.readouterr().err


def _start(run: Path, tmax: float) -> subprocess.Popen[str]:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pysph_driver.cli",
            "run",
            str(REPO / "inputs" / "dambreak.txt"),
            "-o",
            str(run),
            "--tmax",
            str(tmax),
            "--gauges",
            str(run.parent / "g.csv"),
            "-q",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_a_stopped_or_killed_run_resumes_bit_identically(tmp_path: Path, sig: signal.Signals) -> None:
    (tmp_path / "g.csv").write_text("name,x\nG1,0.05\nG2,0.3\n")
    tmax = 0.2
    whole = _start(tmp_path / "whole", tmax)
    stopped = _start(tmp_path / "stopped", tmax)
    deadline = time.monotonic() + 120
    while not (tmp_path / "stopped" / "PART_0003").exists():
        assert stopped.poll() is None and time.monotonic() < deadline, stopped.communicate()
        time.sleep(0.02)
    stopped.send_signal(sig)
    stopped.communicate(timeout=60)
    assert stopped.returncode in (130, -signal.SIGKILL)
    whole.communicate(timeout=300)
    assert whole.returncode == 0
    assert main(["run", "--resume", str(tmp_path / "stopped"), "-q"]) == 0
    assert_same_run(tmp_path / "whole", tmp_path / "stopped")
