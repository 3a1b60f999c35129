"""sphdrive deletes only files it wrote, and a new run never leaves an earlier run's outputs behind.

Each case of issue 14's list is here: ``run CASE -o . --overwrite`` (the current
directory), the case file's own folder, a parent of the case file, a run
directory that also holds a user's file, ``solve`` twice in one directory with
a shorter tmax, and ``solve -o``. Every refusal must leave the directory exactly
as it was.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from pysph_driver.cli import main
from pysph_driver.legacy import read_dt, read_indat, read_particle_file
from pysph_driver.run.rundir import MANIFEST, read_manifest

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"
SHORT = "0.045"  # two PART files (out = 0.02 s) in about a second on one thread


def listing(root: Path) -> dict[str, bytes]:
    """Every file below ``root`` (relative path -> content), and every folder (-> b'<dir>')."""
    out = {}
    for path in sorted(root.rglob("*")):
        out[str(path.relative_to(root))] = b"<dir>" if path.is_dir() else path.read_bytes()
    return out


def cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    """Run the CLI in-process; return the exit code and stderr."""
    code = main([*args, "-q"] if args[0] in ("run", "solve") else list(args))
    return code, capsys.readouterr().err


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A user's folder: a case file, a note and a subfolder with a file; it is the current directory."""
    shutil.copyfile(DAMBREAK, tmp_path / "dambreak.txt")
    (tmp_path / "notes.txt").write_text("my notes\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "data.csv").write_text("1,2\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_current_directory_is_never_replaced(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = listing(workdir)
    code, err = cli(capsys, "run", "dambreak.txt", "-o", ".", "--overwrite", "--tmax", SHORT)
    assert code == 4 and err.count("\n") == 1
    assert "current directory" in err
    assert listing(workdir) == before


def test_folder_above_the_current_directory_is_refused(
    workdir: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(workdir / "sub")
    before = listing(workdir)
    code, err = cli(capsys, "run", "../dambreak.txt", "-o", "..", "--overwrite", "--tmax", SHORT)
    assert code == 4 and "above the current directory" in err
    assert listing(workdir) == before


def test_case_files_folder_and_its_parents_are_refused(
    workdir: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    case_dir = workdir / "cases" / "db"
    case_dir.mkdir(parents=True)
    shutil.copyfile(DAMBREAK, case_dir / "dambreak.txt")
    monkeypatch.chdir(workdir / "sub")  # neither folder is the current directory
    before = listing(workdir)
    for target in (case_dir, workdir / "cases"):
        code, err = cli(
            capsys, "run", str(case_dir / "dambreak.txt"), "-o", str(target), "--overwrite", "--tmax", SHORT
        )
        assert code == 4, err
        assert "an input of this run" in err
        assert listing(workdir) == before


@pytest.mark.slow
def test_overwrite_replaces_only_sphdrive_files(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = workdir / "runs" / "db"
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(run), "--tmax", "0.065")
    assert code == 0, err
    assert {"dambreak.txt", "INDAT", "IPART", "PART_0003", "run.json"} <= set(read_manifest(run))
    # a file of the user's in the run directory: refused, nothing deleted
    (run / "my_plot.png").write_bytes(b"png")
    before = listing(run)
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(run), "--overwrite", "--tmax", SHORT)
    assert code == 4 and "did not write (my_plot.png)" in err and "nothing was deleted" in err
    assert listing(run) == before
    # a subfolder is not sphdrive's either
    (run / "my_plot.png").unlink()
    (run / "figures").mkdir()
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(run), "--overwrite", "--tmax", SHORT)
    assert code == 4 and "figures" in err
    (run / "figures").rmdir()
    # only its own files: replaced, and the shorter run leaves no stale PART_0003
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(run), "--overwrite", "--tmax", SHORT)
    assert code == 0, err
    assert sorted(p.name for p in run.glob("PART_*")) == ["PART_0001", "PART_0002"]
    assert len(read_dt(run / "DT")) == 3
    assert (workdir / "notes.txt").read_text() == "my notes\n"


@pytest.mark.slow
def test_a_symlink_in_the_run_directory_is_not_followed_or_removed(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = workdir / "run"
    assert cli(capsys, "run", "dambreak.txt", "-o", str(run), "--tmax", SHORT)[0] == 0
    (run / "PART_0009").symlink_to(workdir / "notes.txt")  # an output name, but a link
    code, err = cli(capsys, "run", "dambreak.txt", "-o", str(run), "--overwrite", "--tmax", SHORT)
    assert code == 4 and "PART_0009" in err
    assert (workdir / "notes.txt").read_text() == "my notes\n" and (run / "PART_0009").is_symlink()


@pytest.mark.slow
def test_solve_twice_in_place_refuses_then_replaces_the_outputs(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = workdir / "case"
    assert cli(capsys, "generate", "dambreak.txt", "-o", str(case))[0] == 0
    inputs = {n: (case / n).read_bytes() for n in ("INDAT", "IPART", "wavemaker")}
    code, err = cli(capsys, "solve", str(case), "--tmax", "0.065")
    assert code == 0, err
    assert (case / "PART_0003").exists()
    code, err = cli(capsys, "solve", str(case), "--tmax", SHORT)
    assert code == 4 and "outputs of an earlier run" in err and "--overwrite" in err
    assert (case / "PART_0003").exists()  # refused: nothing touched
    code, err = cli(capsys, "solve", str(case), "--tmax", SHORT, "--overwrite")
    assert code == 0, err
    assert sorted(p.name for p in case.glob("PART_*")) == ["PART_0001", "PART_0002"]
    dt = read_dt(case / "DT")
    assert len(dt) == 3 and dt.time[-1] <= float(SHORT) + 0.01
    assert {n: (case / n).read_bytes() for n in inputs} == inputs  # the inputs are never removed


@pytest.mark.slow
def test_solve_into_a_new_directory(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = workdir / "case"
    assert cli(capsys, "generate", "dambreak.txt", "-o", str(case))[0] == 0
    before = listing(case)
    out = workdir / "out"
    code, err = cli(capsys, "solve", str(case), "--tmax", SHORT, "-o", str(out))
    assert code == 0, err
    assert listing(case) == before  # the source directory is untouched
    indat = read_indat(out / "INDAT")
    assert read_particle_file(out / "EPART").shape == (indat.np, 7)
    assert {"INDAT", "IPART", "wavemaker", "PART_0002", "DT"} <= set(read_manifest(out))
    code, err = cli(capsys, "solve", str(case), "--tmax", SHORT, "-o", str(out))
    assert code == 4 and "--overwrite" in err
    assert cli(capsys, "solve", str(case), "--tmax", SHORT, "-o", str(out), "--overwrite")[0] == 0


def test_manifest_of_another_program_is_not_trusted(tmp_path: Path) -> None:
    (tmp_path / MANIFEST).write_text('{"written_by": "someone", "files": ["thesis.tex"]}')
    assert read_manifest(tmp_path) == []
    (tmp_path / MANIFEST).write_text('{"written_by": "sphdrive", "files": ["../x", "ok"]}')
    assert read_manifest(tmp_path) == ["ok"]  # names only, never paths
    (tmp_path / MANIFEST).write_bytes(b"\x00\xff")
    assert read_manifest(tmp_path) == []
    assert os.listdir(tmp_path) == [MANIFEST]
