"""The sphdrive command line: every subcommand, and one-line errors with distinct exit codes."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver import __version__
from pysph_driver.cli import main
from pysph_driver.legacy import read_dt, read_energy, read_indat, read_particle_file
from tests.helpers.cli import run_cli

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"


def test_version_and_help(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"sphdrive {__version__}"
    for command in ("run", "check", "generate", "solve", "convert"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert command in capsys.readouterr().out


@pytest.mark.slow
def test_run_writes_legacy_outputs_and_refuses_to_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "db"
    res = run_cli("run", str(DAMBREAK), "-o", str(out), "--tmax", "0.045", "--threads", "1")
    assert res.returncode == 0, res.stderr
    assert "particles lost: 0" in res.stdout
    assert "t = " in res.stderr  # plain progress lines when stderr is not a terminal
    indat = read_indat(out / "INDAT")
    parts = sorted(p.name for p in out.glob("PART_*"))
    assert parts == ["PART_0001", "PART_0002"]
    for name in (*parts, "EPART", "IPART"):
        assert read_particle_file(out / name).shape == (indat.np, 7)
    assert len(read_dt(out / "DT")) == 3  # two PART files and EPART
    energy = read_energy(out / "ENERGY")
    assert energy.time[0] == 0.0 and len(energy) >= 3
    # every 7E16.8 row is 112 characters
    assert {len(line) for line in (out / "PART_0001").read_text().splitlines()} == {112}

    again = run_cli("run", str(DAMBREAK), "-o", str(out), "--tmax", "0.01")
    assert again.returncode == 4
    assert again.stderr.count("\n") == 1 and "--overwrite" in again.stderr
    assert "Traceback" not in again.stderr


@pytest.mark.slow
def test_bad_case_file_is_one_line_exit_2(tmp_path: Path) -> None:
    lines = DAMBREAK.read_text().splitlines()
    lines[1] = "x5\t\t\tKernel"  # garbled integer on line 2
    bad = tmp_path / "bad.txt"
    bad.write_text("\n".join(lines) + "\n")
    for command in (
        ["check", str(bad)],
        ["run", str(bad), "-o", str(tmp_path / "r")],
        ["generate", str(bad), "-o", str(tmp_path / "g")],
    ):
        res = run_cli(*command)
        assert res.returncode == 2, res.stderr
        assert res.stderr.count("\n") == 1
        assert f"{bad}:2: expected" in res.stderr and "found 'x5'" in res.stderr
        assert "Traceback" not in res.stderr
    missing = run_cli("check", str(tmp_path / "nope.txt"))
    assert missing.returncode == 2 and "No such file" in missing.stderr


def test_unsupported_option_names_its_line(tmp_path: Path) -> None:
    # SPHysics has Riemann pair terms only for repulsive walls: with the dam break's dynamic
    # boundaries the combination is refused, naming the Riemann line (37) of the case file
    lines = DAMBREAK.read_text().splitlines()
    assert lines[36].startswith("0") and "Riemann" in lines[36]
    lines[36] = "2" + lines[36][1:]
    lines.insert(37, "0, 1.0 \t\tUse TVD Riemann Solver, slope limiter (beta_lim)")
    case = tmp_path / "riemann_dbc.txt"
    case.write_text("\n".join(lines) + "\n")
    res = run_cli("run", str(case), "-o", str(tmp_path / "r"))
    assert res.returncode == 2, res.stderr
    assert "needs repulsive boundaries" in res.stderr and "riemann_dbc.txt:37" in res.stderr
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_check_generate_solve_convert(tmp_path: Path) -> None:
    res = run_cli("check", str(DAMBREAK))
    assert res.returncode == 0 and "kernel: Wendland quintic" in res.stdout
    case_dir = tmp_path / "case"
    res = run_cli("generate", str(DAMBREAK), "-o", str(case_dir))
    assert res.returncode == 0, res.stderr
    assert {"INDAT", "IPART", "wavemaker", "gate", "matlabin"} <= {p.name for p in case_dir.iterdir()}
    res = run_cli("solve", str(case_dir), "--tmax", "0.025", "-q")
    assert res.returncode == 0, res.stderr
    assert (case_dir / "PART_0001").exists() and (case_dir / "EPART").exists()
    gauges = tmp_path / "g.csv"
    gauges.write_text("name,x\nG1,0.3\nG2,0.05\n")
    res = run_cli("convert", str(case_dir), "--gauges", str(gauges), "-o", str(tmp_path / "db.nc"))
    assert res.returncode == 0, res.stderr
    ds = xr.open_dataset(tmp_path / "db.nc", decode_times=False)
    assert ds.sizes["gauge"] == 2 and list(ds.output.values) == ["IPART", "PART_0001", "EPART"]
    # eta is measured from h_SWL = 0.2 m: the column (0.2 m high) reads about 0 at x = 0.05,
    # and the gauge at x = 0.3 m is still dry (NaN) at t = 0.02 s (PART_0001)
    assert abs(ds.eta.values[1, 1]) < 0.01
    assert np.isnan(ds.eta.values[1, 0])


def test_solver_blow_up_reports_time_step_particle_and_keeps_outputs(tmp_path: Path) -> None:
    # A time step far above the stability limit, fixed: the run must fail cleanly.
    text = DAMBREAK.read_text().replace("0.0001,1 \t\tInput dt", "0.003,0 \t\tInput dt")
    assert "0.003,0" in text
    case = tmp_path / "unstable.txt"
    case.write_text(text)
    out = tmp_path / "u"
    res = run_cli("run", str(case), "-o", str(out), "-q")
    assert res.returncode == 6, res.stderr
    assert "numerical instability" in res.stderr and "step" in res.stderr and "t = " in res.stderr
    # one warning before the run (the fixed dt is above the CFL estimate), one line for the blow-up
    warning, error = res.stderr.splitlines()
    assert warning.startswith(f"sphdrive: warning: {case}:34: fixed time step dt") and "CFL" in warning
    assert error.startswith("sphdrive: numerical instability") and "Traceback" not in res.stderr
    # what was written is valid
    assert read_indat(out / "INDAT").np > 0
    assert read_energy(out / "ENERGY").time[0] == 0.0
    summary = (out / "run.json").read_text()
    assert '"completed": false' in summary and "numerical instability" in summary


@pytest.mark.slow
def test_vorticity_files_when_requested(tmp_path: Path) -> None:
    text = DAMBREAK.read_text().replace("0 \t\t\tVorticity printing", "1 \t\t\tVorticity printing")
    assert "1 \t\t\tVorticity printing" in text
    case = tmp_path / "vort.txt"
    case.write_text(text)
    out = tmp_path / "v"
    assert run_cli("run", str(case), "-o", str(out), "--tmax", "0.025", "-q").returncode == 0
    vort = np.loadtxt(out / "VORT_0001")
    indat = read_indat(out / "INDAT")
    assert vort.shape == (indat.np,)
    assert np.all(vort[: indat.nb] == 0) and np.any(vort[indat.nb :] != 0)
    shutil.rmtree(out)


@pytest.mark.slow
def test_analyze_and_plot(tmp_path: Path) -> None:
    from tests.helpers.records import T, synthetic

    eta_ds, prof = synthetic(dry=0, x=(1.0, 1.5, 2.0, 2.6))
    eta_ds.to_netcdf(tmp_path / "gauges.nc")
    prof.to_netcdf(tmp_path / "gauges_profiles.nc")
    res = run_cli("analyze", str(tmp_path / "gauges.nc"), "--period", str(T))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "analysis.nc").exists() and (tmp_path / "analysis.csv").exists()
    res = run_cli("plot", str(tmp_path / "analysis.nc"))
    assert res.returncode == 0, res.stderr
    assert len(list((tmp_path / "figures").glob("*.png"))) >= 4
    # a window shorter than one period is a one-line error with its own exit code
    res = run_cli("analyze", str(tmp_path / "gauges.nc"), "--period", "1000")
    assert res.returncode == 7 and res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
