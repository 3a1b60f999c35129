"""The ParaView series (``--vtk``): VTP files and particles.pvd, read back with the vtk package.

Every comparison with the legacy files is exact: a VTP file holds float64, and the
values read back from it are either the very numbers parsed from a PART file
(``convert --vtk``) or, in a run, the in-memory state that the PART file was
formatted from, so re-formatting them as 7E16.8 must give the PART file byte for
byte (and VORT_#### likewise).
"""

from __future__ import annotations

import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.cli import main
from pysph_driver.errors import MissingDependencyError, RunDirectoryError
from pysph_driver.legacy import read_run_directory
from pysph_driver.legacy.fortran_format import format_e
from pysph_driver.legacy.particles_io import format_particle_table, read_particle_file
from pysph_driver.legacy.text_outputs import read_dt
from pysph_driver.paraview.series import PVD_NAME, particle_kinds, read_pvd, read_vtp, write_pvd
from pysph_driver.particles import ParticleSet
from pysph_driver.run.convert import convert_vtk
from pysph_driver.run.rundir import read_manifest
from pysph_driver.run.runner import resume_run, run_case

REPO = Path(__file__).resolve().parents[1]
CASE3 = REPO / "tests" / "data" / "legacy_sphysics" / "case3_flap_beach"
CASE1 = REPO / "tests" / "data" / "legacy_sphysics" / "case1_dambreak"


def small_dambreak(folder: Path) -> Path:
    """inputs/dambreak.txt at dx = 0.01 m (443 particles) with VORT files (i_vort = 1)."""
    lines = (REPO / "inputs" / "dambreak.txt").read_text().splitlines()
    assert lines[8].startswith("0 ") and "Vorticity" in lines[8]
    assert lines[17].startswith("0.005,0.005")
    lines[8] = "1" + lines[8][1:]
    lines[17] = "0.01,0.01" + lines[17][len("0.005,0.005") :]
    path = folder / "db.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def as_particles(vtp: dict[str, np.ndarray], like: ParticleSet) -> ParticleSet:
    pts, vel = vtp["points"], vtp["velocity"]
    return ParticleSet(
        pts[:, 0],
        pts[:, 1],
        vel[:, 0],
        vel[:, 1],
        vtp["density"],
        vtp["pressure"],
        vtp["mass"],
        nb=like.nb,
        nbf=like.nbf,
        nbfm=like.nbfm,
    )


def check_vtp_matches(vtp_path: Path, part_path: Path, like: ParticleSet, time: float) -> dict:
    """The VTP file holds the particles of ``part_path`` (byte-identical once formatted as 7E16.8)."""
    vtp = read_vtp(vtp_path)
    n = like.np
    assert vtp["points"].shape == (n, 3) and int(vtp["n_verts"]) == n
    np.testing.assert_array_equal(vtp["points"][:, 2], 0.0)
    np.testing.assert_array_equal(vtp["velocity"][:, 2], 0.0)
    assert format_particle_table(as_particles(vtp, like)) == part_path.read_text()
    np.testing.assert_array_equal(vtp["kind"], particle_kinds(like))
    np.testing.assert_array_equal(vtp["id"], np.arange(1, n + 1))
    assert vtp["TimeValue"].tolist() == [time]
    return vtp


@pytest.fixture(scope="module")
def vtk_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("vtkrun")
    run_case(small_dambreak(folder), folder / "run", tmax=0.045, threads=1, progress=False, vtk=True)
    return folder / "run"


def test_run_writes_one_vtp_per_output_and_a_collection(vtk_run: Path) -> None:
    entries = read_pvd(vtk_run / PVD_NAME)
    assert [name for _, name in entries] == ["IPART.vtp", "PART_0001.vtp", "PART_0002.vtp", "EPART.vtp"]
    times = [t for t, _ in entries]
    assert times[0] == 0.0 and all(b > a for a, b in zip(times, times[1:], strict=False))
    dt = read_dt(vtk_run / "DT")  # one DT row per PART and the last for EPART, printed to ~1e-8
    np.testing.assert_allclose(times[1:], dt.time, rtol=1e-7)
    root = ET.parse(vtk_run / PVD_NAME).getroot()
    assert root.attrib["type"] == "Collection" and len(root.find("Collection")) == 4
    # Every file sphdrive wrote is in the manifest (--overwrite and --resume rely on it).
    assert {n for _, n in entries} | {PVD_NAME} <= set(read_manifest(vtk_run))


def test_run_vtp_values_equal_the_part_and_vort_files(vtk_run: Path) -> None:
    run = read_run_directory(vtk_run)
    entries = dict((n, t) for t, n in read_pvd(vtk_run / PVD_NAME))
    for k, (_, particles) in enumerate(run.frames, start=1):
        vtp = check_vtp_matches(
            vtk_run / f"PART_{k:04d}.vtp", vtk_run / f"PART_{k:04d}", particles, entries[f"PART_{k:04d}.vtp"]
        )
        assert format_e(vtp["vorticity"].reshape(-1, 1), 16, 8) == (vtk_run / f"VORT_{k:04d}").read_text()
    assert run.epart is not None
    check_vtp_matches(vtk_run / "EPART.vtp", vtk_run / "EPART", run.epart, entries["EPART.vtp"])
    ipart = read_particle_file(vtk_run / "IPART", run.indat.nb, run.indat.nbf)
    check_vtp_matches(vtk_run / "IPART.vtp", vtk_run / "IPART", ipart, 0.0)
    assert "vorticity" not in read_vtp(vtk_run / "EPART.vtp")  # VORT files follow PART files only


def test_overwrite_removes_the_vtk_files_and_a_run_without_vtk_leaves_none(
    vtk_run: Path, tmp_path: Path
) -> None:
    run_dir = tmp_path / "run"
    shutil.copytree(vtk_run, run_dir)
    case = run_dir / "db.txt"
    shutil.copyfile(case, tmp_path / "db.txt")
    run_case(tmp_path / "db.txt", run_dir, tmax=0.025, threads=1, progress=False, overwrite=True)
    assert not list(run_dir.glob("*.vtp")) and not (run_dir / PVD_NAME).exists()


def test_resume_continues_the_series_as_an_uninterrupted_run(vtk_run: Path, tmp_path: Path) -> None:
    resumed = tmp_path / "resumed"
    shutil.copytree(vtk_run, resumed)
    resume_run(resumed, tmax=0.085, threads=1, progress=False)
    straight = tmp_path / "straight"
    run_case(vtk_run / "db.txt", straight, tmax=0.085, threads=1, progress=False, vtk=True)
    a, b = read_pvd(resumed / PVD_NAME), read_pvd(straight / PVD_NAME)
    assert a == b and [n for _, n in a][-1] == "EPART.vtp" and len(a) == 6
    for _, name in a:  # the same state, bit for bit
        va, vb = read_vtp(resumed / name), read_vtp(straight / name)
        assert va.keys() == vb.keys()
        for key in va:
            np.testing.assert_array_equal(va[key], vb[key], err_msg=f"{name}: {key}")


def test_convert_vtk_of_an_original_sphysics_run(tmp_path: Path) -> None:
    pvd = convert_vtk(CASE3, tmp_path / "vtk")
    entries = read_pvd(pvd)
    run = read_run_directory(CASE3)
    assert [n for _, n in entries] == ["IPART.vtp", "PART_0001.vtp", "PART_0002.vtp", "EPART.vtp"]
    assert [t for t, _ in entries] == [0.0, *run.times, run.epart_time]
    for (time, particles), path in zip(run.frames, run.part_files, strict=True):
        vtp = check_vtp_matches(tmp_path / "vtk" / f"{path.name}.vtp", path, particles, time)
        np.testing.assert_array_equal(vtp["density"], particles.rho)  # the parsed numbers themselves
        np.testing.assert_array_equal(vtp["points"][:, 1], particles.z)
    kinds = read_vtp(tmp_path / "vtk" / "PART_0001.vtp")["kind"]
    first = run.frames[0][1]
    assert (kinds == 2).sum() == first.nbfm - first.nbf > 0  # the flap paddle's particles
    assert (kinds == 4).sum() == first.n_fluid
    with pytest.raises(RunDirectoryError, match="not empty"):
        convert_vtk(CASE3, tmp_path / "vtk")
    convert_vtk(CASE3, tmp_path / "vtk", overwrite=True)


def test_convert_vtk_in_place_replaces_only_its_own_files(tmp_path: Path) -> None:
    run_dir = tmp_path / "case1"
    shutil.copytree(CASE1, run_dir)
    before = sorted(p.name for p in run_dir.iterdir())
    convert_vtk(run_dir, run_dir)
    with pytest.raises(RunDirectoryError, match="--overwrite"):
        convert_vtk(run_dir, run_dir)
    convert_vtk(run_dir, run_dir, overwrite=True)
    added = sorted(set(p.name for p in run_dir.iterdir()) - set(before))
    assert added == [
        "EPART.vtp",
        "IPART.vtp",
        "PART_0001.vtp",
        "PART_0002.vtp",
        PVD_NAME,
        "sphdrive-manifest.json",
    ]


def test_cli_convert_vtk_and_its_usage_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    assert main(["convert", str(CASE1), "--vtk", str(tmp_path / "v")]) == 0
    assert (tmp_path / "v" / PVD_NAME).is_file()
    capsys.readouterr()
    assert main(["convert", str(CASE1)]) == 2
    assert main(["convert", str(CASE1), "-o", str(tmp_path / "a.nc")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and "--gauges" in err
    monkeypatch.setitem(sys.modules, "vtkmodules.vtkIOXML", None)  # as if vtk were not installed
    with pytest.raises(MissingDependencyError, match="pip install"):
        convert_vtk(CASE1, tmp_path / "w")
    assert main(["convert", str(CASE1), "--vtk", str(tmp_path / "w")]) == 2
    assert "vtk package" in capsys.readouterr().err and not (tmp_path / "w").exists()


def test_cli_solve_vtk_writes_the_initial_and_final_states(tmp_path: Path) -> None:
    out = tmp_path / "solved"
    assert main(["solve", str(CASE1), "-o", str(out), "--tmax", "0.002", "--vtk", "-q"]) == 0
    assert [n for _, n in read_pvd(out / PVD_NAME)] == ["IPART.vtp", "EPART.vtp"]
    epart = read_particle_file(out / "EPART", *(lambda i: (i.nb, i.nbf))(read_run_directory(out).indat))
    check_vtp_matches(out / "EPART.vtp", out / "EPART", epart, read_pvd(out / PVD_NAME)[-1][0])
    assert main(["solve", str(out), "--resume", "--vtk"]) == 2


def test_pvd_names_are_quoted(tmp_path: Path) -> None:
    write_pvd(tmp_path / "a.pvd", [(0.5, 'odd "name" & <x>.vtp')])
    assert read_pvd(tmp_path / "a.pvd") == [(0.5, 'odd "name" & <x>.vtp')]


def test_solve_in_place_treats_the_vtk_files_as_outputs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case_dir = tmp_path / "case"
    assert main(["generate", str(small_dambreak(tmp_path)), "-o", str(case_dir)]) == 0
    assert main(["solve", str(case_dir), "--tmax", "0.025", "--vtk", "-q"]) == 0
    assert (case_dir / "PART_0001.vtp").is_file() and (case_dir / PVD_NAME).is_file()
    capsys.readouterr()
    assert main(["solve", str(case_dir), "--tmax", "0.025", "-q"]) == 4  # stale outputs, VTK ones too
    assert "earlier run" in capsys.readouterr().err
    assert main(["solve", str(case_dir), "--tmax", "0.025", "--overwrite", "-q"]) == 0
    assert not list(case_dir.glob("*.vtp")) and not (case_dir / PVD_NAME).exists()
