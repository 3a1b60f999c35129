"""SPHysics' own restarts (``i_restartRun`` 1, 3, and a resubmitted 2) work as in the original.

docs/spec/clocks.md §legacy-restart: the run continues from RESTART's step, time and dt and
from PART_<ngrab>; PART numbering goes on; DT is appended to (1, 3; the earlier EPART
line stays) or recreated (2); ENERGY starts again at the restart time. PART files hold 8
significant digits, so the continuation matches an uninterrupted run only to about that
precision: the original itself differs by up to 3e-7 m, 1.4e-5 m/s and 1.6e-3 kg/m3
after 0.02 s on Case2 (docs/spec/clocks.md §legacy-restart). The tolerances below are those bounds times about
3, for
0.04 s of continuation. A piston paddle is placed correctly by default; under
``--sphysics-compat`` it is displaced twice, as in the original.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.cli import main
from pysph_driver.legacy import read_dt, read_particle_file, read_wavemaker
from pysph_driver.run.runner import run_case, solve_directory
from tests.helpers.restarts import max_diff, set_mode

from .conftest import REPO


@pytest.mark.slow
@pytest.mark.parametrize("mode", [1, 3])
def test_restart_continues_the_run_to_output_precision(tmp_path: Path, mode: int) -> None:
    case = REPO / "inputs" / "dambreak.txt"
    run_case(case, tmp_path / "whole", tmax=0.085, progress=False)
    run_case(case, tmp_path / "first", tmax=0.045, progress=False)
    restart = (tmp_path / "first" / "RESTART").read_text().split()
    assert restart[2] == "2"  # RESTART names PART_0002, not EPART
    set_mode(tmp_path / "first", mode)
    solve_directory(tmp_path / "first", tmax=0.085, progress=False)
    whole, cont = tmp_path / "whole", tmp_path / "first"
    for name in ("PART_0003", "PART_0004"):
        assert max_diff(whole / name, cont / name, slice(0, 2)) < 1e-6
        assert max_diff(whole / name, cont / name, slice(2, 4)) < 5e-5
        assert max_diff(whole / name, cont / name, slice(4, 5)) < 5e-3
    assert (whole / "RESTART").read_text() == (cont / "RESTART").read_text()  # same step, time, dt
    dt_whole, dt_cont = read_dt(whole / "DT"), read_dt(cont / "DT")
    # the earlier run's rows, its EPART line, then the continuation's rows
    assert len(dt_cont) == len(dt_whole) + 1
    np.testing.assert_allclose(np.delete(dt_cont.time, 2), dt_whole.time, rtol=1e-6)
    energy = (cont / "ENERGY").read_text().splitlines()
    assert float(energy[0].split()[0]) == pytest.approx(float(restart[1]), rel=1e-7)


def test_a_piston_paddle_is_placed_once_unless_compat(tmp_path: Path) -> None:
    case = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"
    text = case.read_text().replace("0.1,0.01 ", "0.09,0.02 ")
    assert "0.09,0.02" in text
    (tmp_path / "c.txt").write_text(text)
    run_case(tmp_path / "c.txt", tmp_path / "whole", progress=False)
    run_case(tmp_path / "c.txt", tmp_path / "first", tmax=0.05, progress=False)
    shutil.copytree(tmp_path / "first", tmp_path / "compat")
    wm = read_wavemaker(tmp_path / "first" / "wavemaker")
    paddle = slice(wm.nwavemaker_ini - 1, wm.nwavemaker_end)
    t_r = float((tmp_path / "first" / "RESTART").read_text().split()[1])
    for run, compat in ((tmp_path / "first", False), (tmp_path / "compat", True)):
        set_mode(run, 1)
        solve_directory(run, progress=False, sphysics_compat=compat)
        a = read_particle_file(tmp_path / "whole" / "PART_0004")[paddle, 0]
        b = read_particle_file(run / "PART_0004")[paddle, 0]
        if compat:  # the original adds X(t_r) = A sin(2 pi t_r / T) a second time (to within the
            # paddle's motion over one step, ~1e-5 m: the two runs' PART_0004 times differ by < dt)
            x_r = wm.components[0].A_wavemaker * math.sin(2 * math.pi * t_r / wm.components[0].Period)
            np.testing.assert_allclose(b - a, x_r, atol=1e-5)
            assert abs(x_r) > 1e-3
        else:
            np.testing.assert_allclose(b, a, atol=1e-6)


@pytest.mark.slow
def test_restart_refusals_and_mode_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = REPO / "inputs" / "dambreak.txt"
    run_case(case, tmp_path / "r", tmax=0.045, progress=False)
    set_mode(tmp_path / "r", 1)
    assert main(["solve", str(tmp_path / "r"), "--overwrite", "-q"]) == 4
    assert "continues the earlier run's outputs" in capsys.readouterr().err
    (tmp_path / "r" / "RESTART").rename(tmp_path / "RESTART.saved")
    assert main(["solve", str(tmp_path / "r"), "-q"]) == 2
    assert "needs the RESTART file" in capsys.readouterr().err
    (tmp_path / "RESTART.saved").rename(tmp_path / "r" / "RESTART")
    # a resubmitted mode-2 job resumes too, and recreates DT (its header and the new rows only)
    set_mode(tmp_path / "r", 2)
    solve_directory(tmp_path / "r", tmax=0.065, progress=False)
    dt = read_dt(tmp_path / "r" / "DT")
    assert len(dt) == 2 and dt.time[0] == pytest.approx(0.06, abs=0.001)  # PART_0003 and EPART
    assert (tmp_path / "r" / "PART_0003").exists()
    # ... unless --overwrite asks for a new run
    solve_directory(tmp_path / "r", tmax=0.025, progress=False, overwrite=True)
    assert sorted(p.name for p in (tmp_path / "r").glob("PART_*")) == ["PART_0001"]
    # `run` of a case file has nothing to restart
    lines = case.read_text().splitlines()
    lines[0] = "1" + lines[0][1:]
    (tmp_path / "restart.txt").write_text("\n".join(lines) + "\n")
    assert main(["run", str(tmp_path / "restart.txt"), "-o", str(tmp_path / "x"), "-q"]) == 2
    assert "restart.txt:1" in capsys.readouterr().err
