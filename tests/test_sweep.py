"""``sphdrive sweep`` on the local process pool: runs, a failing run, the summary, resume.

The sweep is the SF2005-like regression flume (252 particles) at a fixed time step for
0.03 s: dt = 1e-4 and 2e-4 s run, dt = 1e-2 s blows up at step 2 (density out of
range), so one run fails deterministically while the others finish. Each sweep starts
a pool of spawned worker processes (a few seconds).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver import open_gauges
from pysph_driver.cli import main
from pysph_driver.errors import SphdriveWarning
from pysph_driver.sweep import Backend, gauge_statistics, resume_sweep, run_sweep
from pysph_driver.sweep.local import LocalPool, WorkerDied
from pysph_driver.sweep.state import read_sweep

from .conftest import REPO

FLUME = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"
SPEC = """case = "flume.txt"
[set]
tmax = 0.03
ivar_dt = 0
[grid]
dt = [0.0001, 0.0002, 0.01]
[run]
threads = 1
"""


def sweep_folder(folder: Path) -> Path:
    shutil.copy(FLUME, folder / "flume.txt")
    (folder / "flume.gauges.csv").write_text("name,x\nG1,0.1\nG2,0.3\n")
    (folder / "s.toml").write_text(SPEC)
    return folder / "s.toml"


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str]:
    folder = tmp_path_factory.mktemp("sweep")
    spec = sweep_folder(folder)
    cwd = Path.cwd()
    os.chdir(folder)  # the default sweep directory is runs/<sweep name>
    try:
        code = main(["sweep", str(spec), "--workers", "2", "-q"])
    finally:
        os.chdir(cwd)
    return folder / "runs" / "s", code, ""


@pytest.mark.slow
def test_each_run_has_its_directory_and_a_failure_stops_no_other(swept: tuple[Path, int, str]) -> None:
    directory, code, _ = swept
    assert code == 9  # some runs failed
    state = read_sweep(directory)
    assert [r.name for r in state.runs] == ["0000-dt0.0001", "0001-dt0.0002", "0002-dt0.01"]
    assert [r.status for r in state.runs] == ["completed", "completed", "failed"]
    failed = state.runs[2]
    assert failed.exit_code == 6 and failed.error.startswith("numerical instability:")
    for run in state.runs:
        info = json.loads((directory / run.name / "run.json").read_text())
        assert info["threads"] == 1  # [run] threads reached the worker's kernel
        assert (directory / run.name / "INDAT").is_file()
        assert (directory / "inputs" / run.name / "flume.txt").is_file()
        assert info["completed"] is (run.status == "completed")
    steps = [json.loads((directory / r.name / "run.json").read_text())["steps"] for r in state.runs[:2]]
    # a fixed dt: tmax / dt steps, and one more where the summed dt falls short of tmax by round-off
    assert 300 <= steps[0] <= 301 and 150 <= steps[1] <= 151
    manifest = json.loads((directory / "sphdrive-manifest.json").read_text())["files"]
    assert {"sweep.json", "sweep.log", "sweep.toml", "summary.csv", "summary.nc"} <= set(manifest)


@pytest.mark.slow
def test_the_summary_opens_in_xarray_with_a_run_dimension(swept: tuple[Path, int, str]) -> None:
    directory = swept[0]
    with xr.open_dataset(directory / "summary.nc") as ds:
        assert ds.sizes == {"run": 3, "gauge": 2}
        assert list(ds.status.values) == ["completed", "completed", "failed"]
        assert list(ds.dt.values) == [0.0001, 0.0002, 0.01]
        assert list(ds.steps.values[:2]) == [
            int(json.loads((directory / n / "run.json").read_text())["steps"]) for n in ds.name.values[:2]
        ]
        assert list(ds.particles_lost.values) == [0, 0, 0]
        assert list(ds.exit_code.values) == [0, 0, 6]
        # the gauge statistics are those of each run's own gauges.nc; none for the failed run
        own = gauge_statistics(directory / "0000-dt0.0001" / "gauges.nc")
        assert ds.eta_max.sel(run=0, gauge="G2").item() == own["G2"]["eta_max"]
        assert np.isnan(ds.eta_max.sel(run=2)).all()
    eta = open_gauges(directory / "0001-dt0.0002" / "gauges.nc").eta.sel(gauge="G1").values
    rows = (directory / "summary.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert header[:4] == ["run", "name", "case", "tmax"] and header[-1] == "error"
    row = dict(zip(header, rows[2].split(","), strict=False))
    assert float(row["eta_range_G1"]) == float(np.max(eta) - np.min(eta))
    assert rows[3].split(",")[header.index("status")] == "failed"


def test_gauge_statistics_of_a_sine_record(tmp_path: Path) -> None:
    # eta = a sin(2 pi t / T), 4.5 periods sampled at T/200: zero-upcrossing height 2a within
    # the sampling of the crest (1 - cos(pi/200) ~ 1.2e-4 relative), period T to 1e-9
    a, period = 0.05, 1.5
    t = np.arange(0, 4.5 * period, period / 200)
    eta = np.stack([a * np.sin(2 * np.pi * t / period), np.zeros_like(t)], axis=1)
    ds = xr.Dataset({"eta": (("time", "gauge"), eta)}, coords={"time": t, "gauge": ["A", "B"]})
    ds.to_netcdf(tmp_path / "gauges.nc")
    stats = gauge_statistics(tmp_path / "gauges.nc", t_start=period)
    assert stats["A"]["eta_range"] == pytest.approx(2 * a, rel=2e-4)
    assert stats["A"]["H_mean"] == pytest.approx(2 * a, rel=2e-4)
    assert stats["A"]["T_mean"] == pytest.approx(period, rel=1e-9)
    assert stats["A"]["n_waves"] == 3  # up-crossings at T (sin(2 pi) < 0 in floating point), 2T, 3T, 4T
    assert stats["B"]["eta_range"] == 0 and stats["B"]["n_waves"] == 0


@pytest.mark.slow
def test_resume_runs_only_what_did_not_complete(tmp_path: Path) -> None:
    directory = tmp_path / "sw"
    first = run_sweep(sweep_folder(tmp_path), directory, backend=Backend(workers=2), progress=False)
    assert [r.status for r in first.runs] == ["completed", "completed", "failed"] and first.ran == 3
    # as a sweep killed half-way leaves it: run 1 was running (its run.json not completed),
    # run 0 had finished but the sweep had not recorded it yet
    state = json.loads((directory / "sweep.json").read_text())
    state["runs"][0]["status"] = state["runs"][1]["status"] = "running"
    (directory / "sweep.json").write_text(json.dumps(state))
    info_path = directory / "0001-dt0.0002" / "run.json"
    info = json.loads(info_path.read_text())
    info_path.write_text(json.dumps(info | {"completed": False, "status": "running"}))
    done_before = (directory / "0000-dt0.0001" / "run.json").stat().st_mtime_ns
    again = resume_sweep(directory, backend=Backend(workers=1), progress=False)
    assert again.ran == 1  # run 0 counts as done, the failed run 2 is not retried
    assert [r.status for r in again.runs] == ["completed", "completed", "failed"]
    assert [r.attempts for r in again.runs] == [1, 2, 1]
    assert (directory / "0000-dt0.0001" / "run.json").stat().st_mtime_ns == done_before
    assert json.loads(info_path.read_text())["completed"] is True
    retried = resume_sweep(directory, backend=Backend(workers=1), retry_failed=True, progress=False)
    assert retried.ran == 1 and [r.attempts for r in retried.runs] == [1, 2, 2]
    assert retried.runs[2].status == "failed"  # the same blow-up, recorded again
    assert resume_sweep(directory, progress=False).ran == 0


def test_command_line_refusals(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = sweep_folder(tmp_path)
    assert main(["sweep"]) == 2
    assert "sweep needs a SPEC file, or --resume DIR" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--retry-failed"]) == 2
    assert main(["sweep", "--resume", str(tmp_path)]) == 2
    assert f"{tmp_path} holds no sweep.json" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--scheduler", "tcp://x:1", "--workers", "2"]) == 2
    spec.write_text(SPEC.replace("dt = [", "dt_typo = ["))
    assert main(["sweep", str(spec), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{spec}:6: expected a case item" in err and not (tmp_path / "out").exists()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "mine.txt").write_text("a file of the user's")
    spec.write_text(SPEC)
    assert main(["sweep", str(spec), "-o", str(tmp_path / "full")]) == 4
    assert (tmp_path / "full" / "mine.txt").is_file()


@pytest.mark.slow
def test_an_interrupted_sweep_resumes_its_runs_from_their_checkpoints(tmp_path: Path) -> None:
    # SIGINT to `sphdrive sweep` while its one run is under way: the run stops with its final
    # state and checkpoint, --resume continues it; its DT and gauges are byte for byte those
    # of the same run made straight through (resume is bit-identical, tests/test_resume.py)
    spec = sweep_folder(tmp_path)
    # tmax: long enough that the run is still going when the signal lands on an idle machine
    # (0.3 s of flow finished first there: the 252-particle case runs ~1 s of flow per second)
    spec.write_text('case = "flume.txt"\n[set]\ntmax = 1.5\nout = 0.01\n[run]\nthreads = 1\n')
    directory = tmp_path / "sw"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    command = [sys.executable, "-m", "pysph_driver.cli", "sweep", str(spec), "-o", str(directory), "-q"]
    # SIGINT at its default in the child: a shell's background job (`pytest ... &`) ignores it,
    # and an ignored SIGINT is inherited, so Python would never raise KeyboardInterrupt
    proc = subprocess.Popen(
        command,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # noqa: PLW1509 - no threads here
    )
    info = directory / "0000" / "run.json"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:  # until the run is under way
        try:
            if json.loads(info.read_text()).get("last_output_time", 0.0) >= 0.05:
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    stopped = json.loads(info.read_text())
    assert stopped["status"] == "interrupted" and 0.05 <= stopped["sim_time"] < 1.5
    assert read_sweep(directory).runs[0].status == "interrupted"
    result = resume_sweep(directory, progress=False)
    assert [r.status for r in result.runs] == ["completed"] and result.runs[0].attempts == 2
    resumed = json.loads(info.read_text())
    assert resumed["resumed_from"] == stopped["sim_time"]
    from pysph_driver.run.runner import run_case

    inputs = directory / "inputs" / "0000"
    with pytest.warns(SphdriveWarning, match="still-water level"):  # as the sweep's run.log says
        run_case(
            inputs / "flume.txt", tmp_path / "straight", gauges=inputs / "flume.gauges.csv", progress=False
        )
    for name in ("DT", "EPART"):
        assert (directory / "0000" / name).read_bytes() == (tmp_path / "straight" / name).read_bytes(), name
    a, b = (open_gauges(d / "gauges.nc") for d in (directory / "0000", tmp_path / "straight"))
    assert np.array_equal(a.time.values, b.time.values) and np.array_equal(a.eta.values, b.eta.values)


@pytest.mark.slow
def test_the_local_pool_gives_each_call_a_process_and_a_dead_one_fails_alone() -> None:
    pool = LocalPool(workers=2, threads=3)
    try:
        dead = pool.submit(os.abort)  # SIGABRT in the call's own process
        env = pool.submit(os.getenv, "OMP_NUM_THREADS")
        pid = pool.submit(os.getpid)
        error = dead.exception(timeout=120)
        assert isinstance(error, WorkerDied) and error.exit_code == 128 + signal.SIGABRT
        assert "killed by SIGABRT" in str(error)
        assert env.result(timeout=120) == "3"  # set before the kernel could load
        assert pid.result(timeout=120) != os.getpid()
    finally:
        pool.shutdown()
