"""Every failure a user can provoke is a one-line message with its documented exit code.

Walks issue 14's list of ordinary user errors that used to end as "internal
error ... please report it" (exit 70), and checks that the exit codes are
documented in ``sphdrive --help`` and in the README, and that every error
class's code is one of them.
"""

from __future__ import annotations

import inspect
import os
import shutil
from pathlib import Path

import pytest

from pysph_driver import errors
from pysph_driver.cli import build_parser, main

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"


def cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    code = main(list(args))
    err = capsys.readouterr().err
    return code, err


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    shutil.copyfile(DAMBREAK, tmp_path / "dambreak.txt")
    (tmp_path / "g.csv").write_text("name,x\nG1,0.3\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def finished_run(work: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    code, err = cli(capsys, "run", "dambreak.txt", "-o", "r", "--gauges", "g.csv", "--tmax", "0.045", "-q")
    assert code == 0, err
    return work / "r"


def unwritable_dir(root: Path) -> Path:
    """A directory this process cannot create entries in (root ignores permission bits)."""
    if os.geteuid() != 0:
        locked = root / "locked"
        locked.mkdir()
        locked.chmod(0o555)
        return locked
    return Path("/proc/sphdrive-test")  # /proc accepts no new entries, even from root


def test_unwritable_output_path_is_exit_4(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(unwritable_dir(work) / "run"), "-q")
    assert code == 4 and one_line(err) and "cannot create" in err


def test_output_below_a_regular_file_is_exit_4(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (work / "notes.txt").write_text("x")
    code, err = cli(capsys, "run", "dambreak.txt", "-o", "notes.txt/run", "-q")
    assert code == 4 and one_line(err) and "is a file" in err
    code, err = cli(capsys, "generate", "dambreak.txt", "-o", "notes.txt")
    assert code == 4 and one_line(err) and "not a directory" in err


def test_solve_given_a_file_or_an_empty_folder_is_exit_2(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = cli(capsys, "solve", "dambreak.txt")
    assert code == 2 and one_line(err) and "is a file" in err
    (work / "empty").mkdir()
    code, err = cli(capsys, "solve", "empty")
    assert code == 2 and one_line(err) and "no INDAT" in err
    code, err = cli(capsys, "solve", "missing")
    assert code == 2 and one_line(err) and "no such directory" in err


def test_gauge_outside_the_flume_is_exit_2_before_anything_is_written(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (work / "far.csv").write_text("name,x\nG1,0.3\nFar,55.0\n")
    code, err = cli(capsys, "run", "dambreak.txt", "-o", "r", "--gauges", "far.csv", "-q")
    assert code == 2 and one_line(err)
    assert "Far (x = 55 m)" in err and "outside the flume" in err
    assert not (work / "r").exists()
    (work / "dup.csv").write_text("name,x\nG1,0.3\nG1,0.4\n")
    code, err = cli(capsys, "run", "dambreak.txt", "-o", "r", "--gauges", "dup.csv", "-q")
    assert code == 2 and one_line(err) and "dup.csv:3: expected a unique gauge name" in err
    code, err = cli(capsys, "run", "dambreak.txt", "-o", "r", "--gauges", "nope.csv", "-q")
    assert code == 2 and one_line(err) and "no such gauge file" in err


@pytest.mark.slow
def test_analyze_given_a_run_directory_or_a_profiles_file(
    finished_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = cli(capsys, "analyze", str(finished_run))
    assert code == 2 and one_line(err) and "give its gauge file" in err
    code, err = cli(capsys, "analyze", str(finished_run / "gauges_profiles.nc"))
    assert code == 7 and one_line(err) and "is a profiles file" in err
    code, err = cli(capsys, "analyze", str(finished_run / "INDAT"))
    assert code == 7 and one_line(err) and "not a NetCDF gauge file" in err
    code, err = cli(capsys, "plot", str(finished_run / "gauges.nc"))
    assert code == 7 and one_line(err) and "not an analysis" in err
    assert not (finished_run / "figures").exists()
    code, err = cli(capsys, "plot", str(finished_run))
    assert code == 2 and one_line(err) and "is a directory" in err


@pytest.mark.slow
def test_convert_into_a_missing_folder_is_exit_4(
    finished_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = cli(capsys, "convert", str(finished_run), "--gauges", "g.csv", "-o", "nowhere/x.nc")
    assert code == 4 and one_line(err) and "the folder nowhere does not exist" in err


def test_binary_case_file_is_exit_2_with_escaped_text(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (work / "junk.txt").write_bytes(b"\x1b[31m\x00\xff\xfe binary \x07\n" * 3)
    code, err = cli(capsys, "check", "junk.txt")
    assert code == 2 and one_line(err)
    assert "\x1b" not in err and "\x00" not in err and "\x07" not in err


def test_exit_codes_are_documented(capsys: pytest.CaptureFixture[str]) -> None:
    help_text = build_parser().format_help()
    readme = (REPO / "README.md").read_text()
    for code, meaning in errors.EXIT_CODES.items():
        assert f"{code:>3}  {meaning}" in help_text
        assert f"| {code} |" in readme, f"exit code {code} missing from the README's table"


def test_every_error_class_has_a_documented_code() -> None:
    from pysph_driver.analysis.window import AnalysisError
    from pysph_driver.gauges.definitions import GaugeFileError
    from pysph_driver.plots._common import MissingDataError

    members = inspect.getmembers(errors, inspect.isclass)
    classes = [c for _, c in members if issubclass(c, errors.SphdriveError)]
    classes += [AnalysisError, GaugeFileError, MissingDataError]
    for cls in classes:
        if cls is errors.SphdriveError or cls is errors.Interrupted:
            continue
        assert cls.exit_code in errors.EXIT_CODES and cls.exit_code not in (0, 70), cls
    assert errors.Interrupted("SIGINT").exit_code == 130
    assert errors.Interrupted("SIGTERM", 1.0, 10).exit_code == 143


def test_a_case_too_large_is_refused_before_anything_is_built(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = (work / "dambreak.txt").read_text().splitlines()
    assert lines[17].startswith("0.005,0.005")
    lines[17] = "0.00002,0.00002 \t\tSpacing dx,dz [m]"  # ~5e7 particles, ~70 GB
    (work / "huge.txt").write_text("\n".join(lines) + "\n")
    for command in (
        ["check", "huge.txt"],
        ["generate", "huge.txt", "-o", "g"],
        ["run", "huge.txt", "-o", "r", "-q"],
    ):
        code, err = cli(capsys, *command)
        assert code == 8 and one_line(err), err
        assert "47,622,717 particles" in err and "--max-particles" in err
    assert not (work / "g").exists() and not (work / "r").exists()
    code, err = cli(capsys, "run", "huge.txt", "-o", "r", "--max-particles", "1000", "-q")
    assert code == 8 and "the limit is 1,000 particles" in err


def test_check_counts_without_generating_and_warnings_are_one_line(
    work: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import pysph_driver.generator as generator
    import pysph_driver.generator.core as core

    def refuse(*args: object) -> None:
        raise AssertionError("check must not generate the particles")

    with monkeypatch.context() as patch:
        patch.setattr(generator, "generate_all", refuse)
        patch.setattr(core, "generate_all", refuse)
        assert main(["check", "dambreak.txt"]) == 0
    out = capsys.readouterr().out
    assert "particles: 1283" in out and "not generated" in out
    lines = (work / "dambreak.txt").read_text().splitlines()
    lines[10] = "0.3 \t\t\th_SWL"  # still-water level 0.3 m above the 0.2 m column
    (work / "high.txt").write_text("\n".join(lines) + "\n")
    code, err = cli(capsys, "run", "high.txt", "-o", "r", "--tmax", "0.005", "-q")
    assert code == 0
    warning_lines = [line for line in err.splitlines() if "warning" in line]
    assert warning_lines
    assert all(line.startswith("sphdrive: warning: high.txt:11: h_SWL") for line in warning_lines)
