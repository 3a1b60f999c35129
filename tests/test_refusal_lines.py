"""The kernel's refusals of option combinations name the case-file or INDAT line of the option.

`pysph_driver.run.refusals` knows each combination message of the kernel by its start and
adds the line that set the case's side and the command-line option of the run's side. The
starts are checked against the Fortran sources (a reworded message fails here, not in a
user's run); the command line is checked on the regression flume (sf2005_mini: i_viscos on
line 7, i_kernelcorrection on line 6, iRiemannSolver on line 50; in INDAT i_viscos is line 4).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pysph_driver.cli import main
from pysph_driver.errors import NumericalInstability, SolverError, UnsupportedOptionError
from pysph_driver.run.refusals import COMBINATIONS, OptionSource, locate_refusal

from .conftest import REPO

FLUME = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"


def fortran_strings() -> str:
    """The Fortran sources with continued character literals joined (``'a' // &`` ``'b'``)."""
    text = "\n".join(p.read_text() for p in sorted((REPO / "fortran").glob("*.f90")))
    return re.sub(r"'\s*(//)?\s*&\s*\n\s*(//)?\s*'", "", text)


def test_every_combination_is_a_message_of_the_kernel() -> None:
    source = fortran_strings()
    missing = [c.start for c in COMBINATIONS if c.start not in source]
    assert not missing, f"no such kernel message (reworded?): {missing}"
    assert len({c.start for c in COMBINATIONS}) == len(COMBINATIONS)


def flume(tmp_path: Path, **lines: str) -> Path:
    """sf2005_mini with some lines replaced: ``L7="1"`` puts 1 in front of line 7's comment."""
    text = FLUME.read_text().splitlines()
    for key, value in sorted(lines.items(), key=lambda kv: -int(kv[0][1:])):
        k = int(key[1:]) - 1
        old = text[k].split(maxsplit=1)
        text[k : k + 1] = [f"{v:<17}{old[1] if n == 0 else 'extra'}" for n, v in enumerate(value.split("\n"))]
    path = tmp_path / "case.txt"
    path.write_text("\n".join(text) + "\n")
    return path


# L7 = 1: artificial viscosity; L6 = 2: KGC; L50 = 2 and its iTVD line: non-conservative Riemann
CASES = [
    ({"L7": "1", "L8": "0.1"}, ["--sps", "dynamic"], 7, "--sps dynamic: the dynamic SPS model needs"),
    ({"L6": "2"}, ["--numerics", "modern"], 6, "--numerics modern: the corrected pressure gradient"),
    ({"L7": "2", "L50": "2\n0,1.0"}, ["--shifting"], 50, "--shifting: particle shifting is not available"),
    ({"L7": "2", "L50": "2\n0,1.0"}, ["--numerics", "modern"], 50, "--numerics modern: particle shifting"),
]


@pytest.mark.slow
@pytest.mark.parametrize(("lines", "flags", "line", "text"), CASES, ids=["sps", "kgc", "shift", "preset"])
def test_run_names_the_case_file_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], lines: dict, flags: list, line: int, text: str
) -> None:
    case = flume(tmp_path, **lines)
    code = main(["run", str(case), "-o", str(tmp_path / "r"), "--tmax", "0.001", "-q", *flags])
    lines_out = capsys.readouterr().err.strip().splitlines()
    # the modern preset's caveat (a warning) may come first; the refusal is one line, the last
    assert all(w.startswith("sphdrive: warning: --numerics modern") for w in lines_out[:-1]), lines_out
    err = lines_out[-1]
    assert code == 2, err
    assert err.startswith(f"sphdrive: {text}") and err.endswith(f"(case.txt:{line})"), err


@pytest.mark.slow
def test_solve_names_the_indat_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = flume(tmp_path, L7="1", L8="0.1")
    assert main(["generate", str(case), "-o", str(tmp_path / "d")]) == 0
    capsys.readouterr()
    code = main(["solve", str(tmp_path / "d"), "--tmax", "0.001", "-q", "--sps", "dynamic"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.endswith("(INDAT:4)") and "--sps dynamic: the dynamic SPS" in err, err


def test_locate_refusal_of_each_kind(tmp_path: Path) -> None:
    source = OptionSource.of_indat(tmp_path / "INDAT")
    assert source.lines["i_kernel"] == 1 and source.lines["iRiemannSolver"] == 41
    # a case-file option: its line
    got = locate_refusal(
        SolverError("the Riemann solvers need repulsive boundaries (iBC = 1), as in SPHysics"), source, {}
    )
    assert isinstance(got, UnsupportedOptionError) and (got.line, Path(got.file).name) == (5, "INDAT")
    assert str(got).endswith("(INDAT:5)")
    # a run option alone (MPI): its command-line option, the class and code kept
    msg = "MPI decomposition: particle shifting is not decomposed yet; run serially"
    got = locate_refusal(SolverError(msg, 1), source, {"i_shifting": 1})
    assert type(got) is SolverError and str(got) == f"--shifting: {msg}" and got.code == 1
    # an option of the Python API only: named by its value
    got = locate_refusal(
        SolverError("the energy budget needs the Tait or Morris equation of state"), source, {"i_budget": 1}
    )
    assert isinstance(got, UnsupportedOptionError) and str(got).startswith("i_budget = 1: the energy budget")
    # not a combination, or not a set-up error: unchanged
    other = SolverError("unknown kernel i_kernel = 4 (expected 1, 2, 3 or 5)")
    assert locate_refusal(other, source, {}) is other
    blow_up = NumericalInstability("a Riemann solver cannot be combined with artificial viscosity", 0.0, 1, 1)
    assert locate_refusal(blow_up, source, {}) is blow_up
