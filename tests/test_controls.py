"""Everyday run controls: --out, --no-part, --gauge-interval, the checkpoint clock, run.log, check.

Each control is checked on the SF2005-like regression flume (sf2005_mini: 252 particles,
piston, repulsive walls; a few seconds per run) against what it promises: the output clock
follows the override, a gauges-only run writes no PART file and still resumes bit for bit,
the gauge clock leaves the PART files byte-identical, a checkpoint taken by the wall clock
in the middle of a run resumes bit for bit, and run.log holds the progress lines and messages.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import pysph_driver.run.loop as solve_module
from pysph_driver.cli import main
from pysph_driver.errors import InputPathError
from pysph_driver.run.checkpoint import CHECKPOINT
from pysph_driver.run.controls import CheckpointClock, RunControls
from pysph_driver.run.rundir import read_manifest
from pysph_driver.run.runner import resume_run, run_case

from .conftest import REPO

CASES = REPO / "tests" / "regression" / "cases"
GAUGES = "name,x\nG1,0.1\nG2,0.3\n"


def case_copy(tmp_path: Path, tmax: float, out: float, name: str = "sf2005_mini") -> Path:
    """The regression case ``name`` with its own tmax and output interval."""
    lines = (CASES / f"{name}.txt").read_text().splitlines()
    for k, line in enumerate(lines):
        if "Input the tmax and out" in line:
            lines[k] = f"{tmax},{out}\t\tInput the tmax and out [s]"
    path = tmp_path / f"{name}.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def gauge_file(tmp_path: Path) -> Path:
    path = tmp_path / "g.csv"
    path.write_text(GAUGES)
    return path


def dt_times(run: Path) -> np.ndarray:
    """The time column of DT (one row per PART file, then EPART's)."""
    rows = (run / "DT").read_text().splitlines()[1:]
    return np.array([float(r.split()[0]) for r in rows if r.strip()])


def gauge_times(run: Path) -> np.ndarray:
    with xr.open_dataset(run / "gauges.nc", decode_times=False) as ds:
        return np.asarray(ds.time.values, dtype=np.float64)


def same_files(a: Path, b: Path, names: list[str]) -> None:
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def same_gauges(a: Path, b: Path) -> None:
    for nc in ("gauges.nc", "gauges_profiles.nc"):
        with (
            xr.open_dataset(a / nc, decode_times=False) as da,
            xr.open_dataset(b / nc, decode_times=False) as db,
        ):
            assert np.array_equal(da.time.values, db.time.values), nc
            for var in da.data_vars:
                va, vb = da[var].values, db[var].values
                assert np.array_equal(va, vb, equal_nan=va.dtype.kind == "f"), (nc, var)


def test_out_override_sets_the_part_and_energy_clocks(tmp_path: Path) -> None:
    case = case_copy(tmp_path, tmax=0.03, out=0.01)
    summary = run_case(case, tmp_path / "r", progress=False, controls=RunControls(out=0.005))
    run = tmp_path / "r"
    parts = sorted(p.name for p in run.glob("PART_*"))
    times = dt_times(run)[:-1]  # the EPART row last
    assert len(parts) == len(times) == summary.n_part_files
    # PART_k ends the first step that starts at or after k * out; a step is < 1e-3 s here
    k = np.arange(1, len(times) + 1)
    assert np.all(times >= k * 0.005) and np.all(times < k * 0.005 + 1e-3), times
    assert len(parts) in (5, 6)  # 0.03 / 0.005, the last one may fall after tmax
    energy = np.loadtxt(run / "ENERGY", ndmin=2)[:, 0]  # no header; a row at t = 0
    assert len(energy) >= 6 and np.all(np.diff(energy) > 0.005)  # one row per interval after the first
    assert json.loads((run / "run.json").read_text())["controls"]["out"] == 0.005


def test_gauges_only_writes_no_part_file_and_resumes_bit_for_bit(tmp_path: Path) -> None:
    case = case_copy(tmp_path, tmax=0.03, out=0.01)
    gauges = gauge_file(tmp_path)
    controls = RunControls(part_files=False)
    summary = run_case(case, tmp_path / "whole", gauges=gauges, progress=False, controls=controls)
    whole = tmp_path / "whole"
    assert not list(whole.glob("PART_*")) and not list(whole.glob("VORT_*"))
    assert not (whole / "RESTART").exists() and (whole / "EPART").is_file()
    assert len(dt_times(whole)) == 1 and summary.n_part_files == 0  # DT: the EPART row only
    times = gauge_times(whole)
    # the initial state (t = 0), the clock's records at 0.01 and 0.02 (a step that ends at or
    # after tmax ends the run before an output), and the final state (EPART, t >= tmax)
    assert len(times) == summary.gauge_records == 4 and times[0] == 0.0
    assert np.all(times[1:] >= 0.01 * np.arange(1, len(times))) and times[-1] >= 0.03
    run_case(case, tmp_path / "parts", tmax=0.015, gauges=gauges, progress=False, controls=controls)
    resumed = resume_run(tmp_path / "parts", tmax=0.03, progress=False)  # the checkpoint's controls
    assert resumed.controls["part_files"] is False
    same_files(whole, tmp_path / "parts", ["EPART", "DT", "ENERGY"])
    same_gauges(whole, tmp_path / "parts")


def test_the_gauge_clock_is_independent_of_the_part_files(tmp_path: Path) -> None:
    case = case_copy(tmp_path, tmax=0.03, out=0.01)
    gauges = gauge_file(tmp_path)
    run_case(case, tmp_path / "a", gauges=gauges, progress=False)
    run_case(case, tmp_path / "b", gauges=gauges, progress=False, controls=RunControls(gauge_interval=0.004))
    a, b = tmp_path / "a", tmp_path / "b"
    parts = sorted(p.name for p in a.glob("PART_*"))
    assert parts == sorted(p.name for p in b.glob("PART_*"))
    same_files(a, b, [*parts, "EPART", "DT", "ENERGY"])  # stopping for the gauges changes no step
    # default: on the PART steps (between the initial state at t = 0 and the final state, EPART)
    np.testing.assert_array_equal(gauge_times(a)[1:-1], dt_times(a)[:-1])
    tb = gauge_times(b)[1:-1]
    k = np.arange(1, len(tb) + 1)
    assert len(tb) == 7 and np.all(tb >= 0.004 * k) and np.all(tb < 0.004 * k + 1e-3), tb


def test_checkpoint_clock() -> None:
    now = [0.0]
    clock = CheckpointClock(60.0, clock=lambda: now[0])
    assert not clock.due()
    now[0] = 59.9
    assert not clock.due()
    now[0] = 60.0
    assert clock.due()
    clock.mark()
    assert not clock.due()
    assert CheckpointClock(0.0, clock=lambda: now[0]).due()  # 0: at every output step


def test_checkpoints_are_taken_at_start_end_and_on_the_wall_clock(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    case = case_copy(tmp_path, tmax=0.03, out=0.01)
    gauges = gauge_file(tmp_path)
    short = run_case(case, tmp_path / "default", gauges=gauges, progress=False)
    assert short.checkpoints == 2  # a short run: its start and its end only
    kept: list[Path] = []
    write = solve_module.write_checkpoint

    def write_and_keep(path: Path, cp: object) -> Path:
        write(path, cp)  # type: ignore[arg-type]
        copy = path.with_name(f"kept_{len(kept)}.npz")
        copy.write_bytes(path.read_bytes())
        kept.append(copy)
        return path

    monkeypatch.setattr(solve_module, "write_checkpoint", write_and_keep)
    every = run_case(
        case, tmp_path / "every", gauges=gauges, progress=False, controls=RunControls(checkpoint_interval=0)
    )
    monkeypatch.undo()
    assert every.checkpoints == len(kept) >= 5  # the start, each output step, the end
    # a run killed after a checkpoint in the middle resumes from it bit for bit
    run = tmp_path / "every"
    (run / CHECKPOINT).write_bytes(kept[2].read_bytes())
    for copy in kept:
        copy.unlink()
    resumed = resume_run(run, progress=False)
    assert 0 < resumed.resumed_from < 0.03  # type: ignore[operator]
    parts = sorted(p.name for p in (tmp_path / "default").glob("PART_*"))
    same_files(tmp_path / "default", run, [*parts, "EPART", "DT", "ENERGY", "RESTART"])
    same_gauges(tmp_path / "default", run)


def test_run_log_holds_progress_and_messages(tmp_path: Path) -> None:
    case = case_copy(tmp_path, tmax=0.02, out=0.01)  # fills to 0.06 m with h_SWL = 0.065 m: a warning
    with pytest.warns(UserWarning, match="filled water level"):
        run_case(case, tmp_path / "r", gauges=gauge_file(tmp_path), progress=False)
    run = tmp_path / "r"
    log = (run / "run.log").read_text().splitlines()
    assert "run.log" in read_manifest(run)
    text = "\n".join(log)
    assert "run started, 252 particles, " in text
    assert "to t = 0.02 s; PART every 0.01 s, gauges every 0.01 s" in text
    assert "warning: gauges: the still-water level is the filled water level z = 0.0600 m" in text
    assert sum(" t = " in line for line in log) >= 2  # progress lines, although progress=False
    assert "run completed" in text and "particles lost: 0" in text
    assert all(line[:4].isdigit() and line[19] == "Z" for line in log)  # UTC stamps
    resume_run(run, tmax=0.03, progress=False)
    more = (run / "run.log").read_text()
    assert more.startswith("\n".join(log)) and "resumed from t = " in more  # appended
    assert main(["run", str(case), "-o", str(run), "--overwrite", "-q", "--tmax", "0.005"]) == 0
    assert "resumed" not in (run / "run.log").read_text()  # --overwrite removed the old log


def test_controls_are_checked(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(InputPathError):
        RunControls(out=0.0)
    with pytest.raises(InputPathError):
        RunControls(checkpoint_interval=-1.0)
    case = case_copy(tmp_path, tmax=0.012, out=0.01)
    with pytest.raises(SystemExit) as stop:
        main(["run", str(case), "-o", str(tmp_path / "r"), "--out", "0", "-q"])
    assert stop.value.code == 2 and "must be positive" in capsys.readouterr().err
    assert main(["run", str(case), "-o", str(tmp_path / "r"), "-q"]) == 0
    capsys.readouterr()
    assert main(["run", "--resume", str(tmp_path / "r"), "--tmax", "0.03", "--gauge-interval", "0.01"]) == 2
    assert "output clocks of its checkpoint: no --gauge-interval" in capsys.readouterr().err


def test_help_lists_the_controls(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ("run", "solve"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        options = ("--out DT", "--no-part", "--gauge-interval DT", "--checkpoint-interval S", "--settle T")
        for option in options:
            assert option in text, (command, option)
        assert "filled water level" in text


def test_check_lists_every_unsupported_option_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = (REPO / "inputs" / "dambreak.txt").read_text().splitlines()
    assert "Equation of State" in lines[9] and "Riemann" in lines[36]
    lines[9] = "2" + lines[9][1:]  # the ideal gas: refused by the generator
    lines[36] = "2" + lines[36][1:]  # a Riemann solver with dynamic boundaries: refused by the solver
    lines.insert(37, "0, 1.0 \t\tUse TVD Riemann Solver, slope limiter (beta_lim)")
    case = tmp_path / "two.txt"
    case.write_text("\n".join(lines) + "\n")
    assert main(["check", str(case)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1  # one line, as every user error
    assert "2 unsupported option(s)" in err
    assert "two.txt:10: the ideal-gas equation of state" in err and "two.txt:37: a Riemann solver" in err


def test_solve_takes_the_same_controls(tmp_path: Path) -> None:
    case = case_copy(tmp_path, tmax=0.02, out=0.01)
    assert main(["generate", str(case), "-o", str(tmp_path / "dir")]) == 0
    gauges = gauge_file(tmp_path)
    code = main(
        [
            "solve",
            str(tmp_path / "dir"),
            "--out",
            "0.005",
            "--no-part",
            "--gauges",
            str(gauges),
            "--gauge-interval",
            "0.004",
            "--checkpoint-interval",
            "0",
            "-q",
        ]
    )
    assert code == 0
    run = tmp_path / "dir"
    assert not list(run.glob("PART_*")) and (run / "EPART").is_file()
    record = json.loads((run / "run.json").read_text())
    assert record["controls"] == {
        "out": 0.005,
        "part_files": False,
        "gauge_interval": 0.004,
        "checkpoint_interval": 0.0,
        "settle_time": 0.0,
    }
    # t = 0, the clock's records at 0.004 ... 0.016 (one at or after tmax ends the run first), EPART
    assert len(gauge_times(run)) == record["gauge_records"] == 6
    assert record["checkpoints"] > 2  # the start, every output step, the end
    assert "run.log" in read_manifest(run) and "run completed" in (run / "run.log").read_text()
    energy = np.loadtxt(run / "ENERGY", ndmin=2)[:, 0]
    assert len(energy) >= 4  # ENERGY follows --out: rows about 0.005 s apart


def test_the_output_writer_lets_two_tasks_wait() -> None:
    # an ENERGY row a few steps after a PART file must not wait for that PART file to be written
    import threading
    import time

    from pysph_driver.run.threads import OutputWriter

    writer = OutputWriter()
    release, order = threading.Event(), []
    writer.submit(lambda: (release.wait(10), order.append("part")))  # a slow PART file
    writer.add(lambda: order.append("energy"))
    start = time.monotonic()
    writer.flush()  # returns at once (not after the 10-s PART file): two tasks may wait
    assert time.monotonic() - start < 5.0
    third = threading.Thread(target=writer.submit, args=(lambda: order.append("next"),))
    third.start()
    third.join(0.2)
    assert third.is_alive()  # a third one waits for the oldest
    release.set()
    third.join(10)
    writer.wait()
    assert order == ["part", "energy", "next"]  # in submission order

    def fail() -> None:
        raise OSError(28, "No space left on device", "PART_0001")

    writer.submit(fail)
    with pytest.raises(OSError, match="No space"):
        writer.close()
