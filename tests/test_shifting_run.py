"""``--shifting`` on ``run`` and ``solve``: it reaches the kernel, and a resumed run keeps it.

Case: ``tests/regression/cases/sf2005_mini.txt`` (the SF2005 flume in miniature: piston,
repulsive walls, laminar + SPS, Shepard filter) for 0.03 s with PART files every 0.005 s. A
run stopped at 0.01 s and resumed to 0.03 s must write byte-identical PART, DT and ENERGY
files to the run that never stopped (the shift carries nothing between steps: the checkpoint
of the kernel state is enough); the shifted run must differ from the run without shifting.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pysph_driver.cli import main
from pysph_driver.options import Shifting
from pysph_driver.run.checkpoint import CHECKPOINT, read_checkpoint
from pysph_driver.run.runner import resume_run, run_case, solve_directory

from .conftest import REPO

CASE = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"


def _case(tmp_path: Path, tmax: float = 0.03, out: float = 0.01) -> Path:
    lines = CASE.read_text().splitlines()
    for k, line in enumerate(lines):
        if "Input the tmax and out" in line:
            lines[k] = f"{tmax},{out}\t\tInput the tmax and out [s]"
    path = tmp_path / "mini.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def _outputs(run: Path) -> dict[str, bytes]:
    names = sorted(p.name for p in run.glob("PART_*")) + ["DT", "ENERGY"]
    return {name: (run / name).read_bytes() for name in names}


@pytest.mark.slow
def test_shifting_reaches_the_kernel_and_resumes_bit_identically(tmp_path: Path) -> None:
    case = _case(tmp_path, tmax=0.03, out=0.005)
    assert main(["run", str(case), "-o", str(tmp_path / "whole"), "--shifting", "-q"]) == 0
    config = read_checkpoint(tmp_path / "whole" / CHECKPOINT).config
    assert config["i_shifting"] == Shifting.ALE
    run_case(case, tmp_path / "legacy", progress=False)
    assert read_checkpoint(tmp_path / "legacy" / CHECKPOINT).config["i_shifting"] == Shifting.OFF
    whole = _outputs(tmp_path / "whole")
    last = sorted(n for n in whole if n.startswith("PART_"))[-1]
    assert whole[last] != _outputs(tmp_path / "legacy")[last]

    run_case(case, tmp_path / "parts", tmax=0.01, shifting=True, progress=False)
    resume_run(tmp_path / "parts", tmax=0.03, progress=False)
    assert read_checkpoint(tmp_path / "parts" / CHECKPOINT).config["i_shifting"] == Shifting.ALE
    assert _outputs(tmp_path / "parts") == whole

    # solve on a run directory's inputs (IPART as written, so not the bits of `run`'s particles)
    assert main(["solve", str(tmp_path / "legacy"), "-o", str(tmp_path / "solved"), "--shifting", "-q"]) == 0
    assert read_checkpoint(tmp_path / "solved" / CHECKPOINT).config["i_shifting"] == Shifting.ALE
    solve_directory(tmp_path / "legacy", output=tmp_path / "solved_off", progress=False)
    assert read_checkpoint(tmp_path / "solved_off" / CHECKPOINT).config["i_shifting"] == Shifting.OFF
    assert _outputs(tmp_path / "solved")[last] != _outputs(tmp_path / "solved_off")[last]


def test_resume_refuses_a_new_shifting_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = _case(tmp_path, tmax=0.002, out=0.001)
    run_case(case, tmp_path / "r", progress=False)
    assert main(["run", "--resume", str(tmp_path / "r"), "--tmax", "0.004", "--shifting"]) == 2
    assert "--shifting" in capsys.readouterr().err
