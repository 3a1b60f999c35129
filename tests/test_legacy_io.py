"""Tests of pysph_driver.legacy: gfortran number formats and every legacy SPHysics file reader/writer."""

from __future__ import annotations

import os
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pysph_driver.errors import LegacyFormatError
from pysph_driver.legacy import (
    DtLog,
    Indat,
    find_part_files,
    format_e,
    format_indat,
    read_dt,
    read_energy,
    read_floating_bodies,
    read_gate,
    read_indat,
    read_matlabin,
    read_normals,
    read_obstacle,
    read_particle_file,
    read_particle_table,
    read_restart,
    read_run_directory,
    read_tsunami_landslide,
    read_wavemaker,
    write_dt,
    write_energy,
    write_floating_bodies,
    write_gate,
    write_indat,
    write_matlabin,
    write_normals,
    write_obstacle,
    write_particle_file,
    write_restart,
    write_tsunami_landslide,
    write_wavemaker,
)
from pysph_driver.particles import ParticleSet
from tests.helpers.legacy import (  # noqa: F401
    CASES,
    FIXED_FILES,
    LEGACY,
    _assert_same,
    _copy_case,
    _write_lines,
)

# ------------------------------------------------------------------------------- byte-identical files


@pytest.mark.parametrize("name", FIXED_FILES)
def test_reformatting_reference_files_is_byte_identical(case_dir: Path, name: str) -> None:
    original = (case_dir / name).read_bytes()
    table = (
        read_energy(case_dir / name).as_table() if name == "ENERGY" else read_particle_table(case_dir / name)
    )
    assert format_e(table, 16, 8).encode("ascii") == original


def test_rows_are_7_fields_of_16(case_dir: Path) -> None:
    lines = (case_dir / "IPART").read_text().splitlines()
    assert {len(ln) for ln in lines} == {112}


@pytest.mark.parametrize(
    ("name", "reader", "writer"),
    [
        ("wavemaker", read_wavemaker, write_wavemaker),
        ("gate", read_gate, write_gate),
        ("obstacle", read_obstacle, write_obstacle),
        ("matlabin", read_matlabin, write_matlabin),
        ("Floating_Bodies.txt", read_floating_bodies, write_floating_bodies),
        ("Tsunami_Landslide.txt", read_tsunami_landslide, write_tsunami_landslide),
        ("RESTART", read_restart, write_restart),
        ("DT", read_dt, write_dt),
        ("NORMALS.init", read_normals, write_normals),
        ("IPART", read_particle_table, write_particle_file),
        ("ENERGY", read_energy, write_energy),
    ],
)
def test_reference_files_write_read_back(case_dir: Path, tmp_path: Path, name: str, reader, writer) -> None:
    src = case_dir / name
    if name == "NORMALS.init" and read_indat(case_dir / "INDAT").iBC == 2:
        # written only for repulsive walls (docs/spec/formats.md §NORMALS): none in the DBC Case1
        assert not src.exists()
        return
    data = reader(src)
    writer(tmp_path / name, data)
    again = reader(tmp_path / name)
    _assert_same(data, again)
    # gfortran layout reproduced, so even the bytes agree
    assert (tmp_path / name).read_bytes() == src.read_bytes()


# --------------------------------------------------------------------------------------------- INDAT

CASE3_DOC = dict(
    i_kernel=3,
    i_algorithm=3,
    i_densityFilter=1,
    i_viscos=3,
    iBC=1,
    i_periodicOBs_x=0,
    i_periodicOBs_y=0,
    i_periodicOBs_z=0,
    lattice=1,
    i_EoS=1,
    h_SWL=0.200000003,
    B=71753.1406,
    gamma=7.0,
    coef=16.0,
    eps=0.5,
    rho0=1000.0,
    viscos_val=9.99999997e-07,
    visc_wall=9.99999975e-06,
    vlx=3.75,
    vly=0.0,
    vlz=0.300000012,
    dx=1e-2,
    dy=0.0,
    dz=1e-2,
    h=1.30107654e-02,
    np=4063,
    nb=418,
    nbf=387,
    ivar_dt=1,
    dt=4.50000007e-05,
    tmax=5.0,
    out=5.00000007e-02,
    trec_ini=0.0,
    dtrec_det=0.0,
    t_sta_det=1.0,
    t_end_det=-1.0,
    i_restartRun=0,
    CFL_number=0.200000003,
    TE0=0.0,
    i_kernelcorrection=0,
    iRiemannSolver=0,
    iTVD=0,
    beta_lim=0.0,
    i_vort=0,
    ndt_VerletPerform=0,
    ndt_FilterPerform=30,
    ndt_DBCPerform=0,
)


def test_read_indat_case3_documented_values() -> None:
    indat = read_indat(LEGACY / "case3_flap_beach" / "INDAT")
    # the reference run was shortened by hand: line 31 reads "0.15" instead of the generated 5.0
    # (docs/spec/formats.md §INDAT)
    assert indat == Indat(**{**CASE3_DOC, "tmax": 0.15})
    assert all(isinstance(getattr(indat, n), int) for n in ("np", "nb", "nbf", "iBC", "ndt_FilterPerform"))


def test_read_indat_case1() -> None:
    indat = read_indat(LEGACY / "case1_dambreak" / "INDAT")
    assert (indat.i_kernel, indat.iBC, indat.lattice, indat.np, indat.nb, indat.nbf) == (
        5,
        2,
        2,
        5123,
        801,
        801,
    )
    assert (indat.dx, indat.dz, indat.h, indat.ndt_DBCPerform) == (0.03, 0.03, 3.90322953e-02, 15)


def test_write_indat_case1_byte_identical(tmp_path: Path) -> None:
    src = LEGACY / "case1_dambreak" / "INDAT"
    write_indat(read_indat(src), tmp_path / "INDAT")
    assert (tmp_path / "INDAT").read_bytes() == src.read_bytes()
    lines = format_indat(read_indat(src)).splitlines()
    assert lines[21:24] == ["3.0000000E-02", "0.0000000E+00", "3.0000000E-02"]


def test_indat_round_trip(case_dir: Path, tmp_path: Path) -> None:
    indat = read_indat(case_dir / "INDAT")
    write_indat(indat, tmp_path / "INDAT")
    assert read_indat(tmp_path / "INDAT") == indat
    # float64 values that 9 digits cannot hold are written with 17 digits, exactly
    odd = replace(indat, h=0.1 + 1e-12, B=1 / 3, tmax=12345678.9012)
    write_indat(odd, tmp_path / "INDAT")
    assert read_indat(tmp_path / "INDAT") == odd
    with pytest.raises(ValueError, match="dx"):
        write_indat(replace(indat, dx=-0.01), tmp_path / "INDAT")


def _indat_lines(case: str = "case3_flap_beach") -> list[str]:
    return (LEGACY / case / "INDAT").read_text().splitlines()


def test_indat_missing_value(tmp_path: Path) -> None:
    p = _write_lines(tmp_path / "INDAT", _indat_lines()[:46])
    with pytest.raises(LegacyFormatError) as exc:
        read_indat(p)
    assert exc.value.file == str(p) and exc.value.row == 47
    assert "ndt_DBCPerform" in str(exc.value)


@pytest.mark.parametrize(
    ("lineno", "text", "match"),
    [(26, "4063.5", "np"), (26, "abc", "np"), (12, "7175x", "B"), (12, "NaN", "B"), (5, "1 2", "iBC")],
)
def test_indat_bad_values(tmp_path: Path, lineno: int, text: str, match: str) -> None:
    lines = _indat_lines()
    lines[lineno - 1] = text
    p = _write_lines(tmp_path / "INDAT", lines)
    with pytest.raises(LegacyFormatError, match=match) as exc:
        read_indat(p)
    assert exc.value.row == lineno and "INDAT" in exc.value.file


def test_indat_free_format_variants(tmp_path: Path) -> None:
    lines = _indat_lines()
    lines[25] = " 4063. "  # np as integral real
    lines[11] = "0.717531406D+05\r"  # D exponent, CRLF
    lines.insert(3, "")  # a blank line is skipped, as by Fortran
    indat = read_indat(_write_lines(tmp_path / "INDAT", lines))
    assert (indat.np, indat.B) == (4063, 71753.1406)
    with pytest.raises(LegacyFormatError, match="extra"):
        read_indat(_write_lines(tmp_path / "INDAT", _indat_lines() + ["0"]))


# ------------------------------------------------------------------------------------ particle files


def test_read_particle_file(case_dir: Path) -> None:
    indat = read_indat(case_dir / "INDAT")
    ps = read_particle_file(case_dir / "IPART", indat.nb, indat.nbf, n_particles=indat.np)
    assert isinstance(ps, ParticleSet)
    assert (ps.np, ps.nb, ps.nbf) == (indat.np, indat.nb, indat.nbf)
    assert np.all(ps.rho > 900) and np.all(ps.mass > 0)
    table = read_particle_file(case_dir / "PART_0001")
    assert table.shape == (indat.np, 7)
    with pytest.raises(TypeError):
        read_particle_file(case_dir / "IPART", indat.nb)


def test_case3_first_particle() -> None:
    t = read_particle_table(LEGACY / "case3_flap_beach" / "IPART")
    np.testing.assert_array_equal(t[0], [3.75, 0.2, 0.0, 0.0, 1000.0, 0.0, 0.099999994])


def _ipart_lines() -> list[str]:
    return (LEGACY / "case3_flap_beach" / "IPART").read_text().splitlines()


def test_truncated_ipart(tmp_path: Path) -> None:
    p = _write_lines(tmp_path / "IPART", _ipart_lines()[:4000])
    with pytest.raises(LegacyFormatError, match="4063") as exc:
        read_particle_file(p, 418, 387, n_particles=4063)
    assert exc.value.file == str(p) and exc.value.row == 4001
    with pytest.raises(LegacyFormatError) as exc:
        read_particle_table(_write_lines(tmp_path / "IPART", _ipart_lines() + _ipart_lines()[:1]), 4063)
    assert exc.value.row == 4064


@pytest.mark.parametrize(
    ("field", "text", "match"),
    [
        (2, "  0.3750000XE+01", "u"),
        (4, "  0.10000000E+0x", "rho"),
        (6, "             NaN", "NaN"),
        (0, "                ", "blank"),
        (3, "  0.375000 0E+01", "w"),
        (6, "        Infinity", "mass"),
        (1, "  0.1_0000000E+1", "z"),
    ],
)
def test_corrupt_particle_field(tmp_path: Path, field: int, text: str, match: str) -> None:
    lines = _ipart_lines()
    row = lines[9]
    lines[9] = row[: 16 * field] + text + row[16 * (field + 1) :]
    with pytest.raises(LegacyFormatError, match=match) as exc:
        read_particle_table(_write_lines(tmp_path / "PART_0001", lines))
    assert exc.value.row == 10 and exc.value.file.endswith("PART_0001")


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda r: r[:-16], "96 columns"),
        (lambda r: r + "  0.1E+01", "after column 112"),
        (lambda r: "", "blank line"),
        (lambda r: " ".join(r.split()), "columns"),
    ],
)
def test_particle_line_width_errors(tmp_path: Path, edit, match: str) -> None:
    lines = _ipart_lines()
    lines[99] = edit(lines[99])
    with pytest.raises(LegacyFormatError, match=match) as exc:
        read_particle_table(_write_lines(tmp_path / "IPART", lines))
    assert exc.value.row == 100


def test_particle_file_tolerates_crlf_trailing_blanks_and_d_exponent(tmp_path: Path) -> None:
    lines = _ipart_lines()[:5]
    lines[1] = lines[1] + "   "
    lines[2] = lines[2][:16] + "  0.21000000D+00" + lines[2][32:]
    lines[3] = lines[3][:16] + "  0.10000000+101" + lines[3][32:]
    p = tmp_path / "IPART"
    p.write_bytes(("\r\n".join(lines) + "\r\n\r\n").encode())
    t = read_particle_table(p, 5)
    assert t.shape == (5, 7) and t[2, 1] == 0.21 and t[3, 1] == 1e100


def test_particle_counts_inconsistent(tmp_path: Path) -> None:
    p = _write_lines(tmp_path / "IPART", _ipart_lines()[:10])
    with pytest.raises(LegacyFormatError, match="counts"):
        read_particle_file(p, nb=418, nbf=387)


def test_write_particle_file_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    table = rng.normal(size=(50, 7)).astype(np.float32).astype(np.float64) * 10.0 ** rng.integers(
        -8, 8, (50, 7)
    )
    ps = ParticleSet.from_table(table, nb=20, nbf=10, nbfm=15)
    write_particle_file(tmp_path / "PART_0003", ps)
    back = read_particle_file(tmp_path / "PART_0003", 20, 10, n_particles=50, nbfm=15)
    np.testing.assert_allclose(back.as_table(), table, rtol=5.0001e-8)
    write_particle_file(tmp_path / "PART_0004", back)
    assert (tmp_path / "PART_0004").read_bytes() == (tmp_path / "PART_0003").read_bytes()
    with pytest.raises(ValueError):
        write_particle_file(tmp_path / "bad", np.ones((3, 6)))


# -------------------------------------------------------------------------------------- atomic writes


def test_atomic_writes_leave_no_temp_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    indat = read_indat(LEGACY / "case3_flap_beach" / "INDAT")
    target = tmp_path / "INDAT"
    target.write_text("old\n")
    write_indat(indat, target)
    write_particle_file(tmp_path / "IPART", np.ones((3, 7)))
    write_dt(tmp_path / "DT", DtLog([0.1], [0.1], [0.1], [0.1]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["DT", "INDAT", "IPART"]
    umask = os.umask(0)
    os.umask(umask)
    assert (tmp_path / "IPART").stat().st_mode & 0o777 == 0o666 & ~umask  # not the 0o600 of mkstemp

    def boom(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_particle_file(target, np.zeros((2, 7)))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["DT", "INDAT", "IPART"]
    assert read_indat(target) == indat  # the old file is intact


# ------------------------------------------------------------------------------------- run directory


def test_find_part_files(tmp_path: Path) -> None:
    for name in ["PART_0010", "PART_0002", "PART_0001", "DETPART_0001", "PART_0001.vtu", "EPART", "PART_12"]:
        (tmp_path / name).write_text("")
    assert [p.name for p in find_part_files(tmp_path)] == ["PART_0001", "PART_0002", "PART_0010"]


def test_read_run_directory(case_dir: Path) -> None:
    run = read_run_directory(case_dir)
    dt = read_dt(case_dir / "DT")
    assert run.indat == read_indat(case_dir / "INDAT")
    assert [p.name for p in run.part_files] == ["PART_0001", "PART_0002"]
    assert run.times == [dt.time[0], dt.time[1]]
    assert run.epart is not None and run.epart_time == dt.time[2]
    for _, ps in run.frames:
        assert (ps.np, ps.nb, ps.nbf) == (run.indat.np, run.indat.nb, run.indat.nbf)
    np.testing.assert_array_equal(run.frames[0][1].as_table(), read_particle_table(case_dir / "PART_0001"))


def test_read_run_directory_case3_times() -> None:
    run = read_run_directory(LEGACY / "case3_flap_beach")
    assert run.times == [0.0502200574, 0.100208789]
    assert run.frames[0][1].nbfm == 418  # from Floating_Bodies.txt


def test_read_run_directory_errors(tmp_path: Path) -> None:
    d = _copy_case("case1_dambreak", tmp_path)
    lines = (d / "DT").read_text().splitlines()
    _write_lines(d / "DT", lines[:2])
    with pytest.raises(LegacyFormatError, match="PART_0002"):
        read_run_directory(d)
    _write_lines(d / "DT", lines)
    _write_lines(d / "PART_0002", (d / "PART_0002").read_text().splitlines()[:100])
    with pytest.raises(LegacyFormatError, match="PART_0002") as exc:
        read_run_directory(d)
    assert exc.value.row == 101
    shutil.copy(d / "PART_0001", d / "PART_0002")
    (d / "DETPART_0001").write_text("")
    with pytest.raises(LegacyFormatError, match="DETPART"):
        read_run_directory(d)


# -------------------------------------------------------------------------------------------- fuzzing

_FUZZ_FILES = [
    ("case3_flap_beach/INDAT", read_indat),
    ("case3_flap_beach/wavemaker", read_wavemaker),
    ("case3_flap_beach/DT", read_dt),
    ("case3_flap_beach/RESTART", read_restart),
    ("case1_dambreak/ENERGY", read_energy),
    ("case1_dambreak/Floating_Bodies.txt", read_floating_bodies),
    ("case1_dambreak/matlabin", read_matlabin),
]


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(_FUZZ_FILES),
    st.lists(
        st.tuples(st.floats(0, 1, exclude_max=True), st.sampled_from(list("0 .-+eEdDx\n\r,/*NaI\t"))),
        min_size=1,
        max_size=4,
    ),
)
def test_mutated_files_raise_only_legacy_format_error(tmp_path_factory, spec, edits) -> None:
    (name, reader) = spec
    text = list((LEGACY / name).read_text())
    for where, ch in edits:
        text[int(where * len(text))] = ch
    path = tmp_path_factory.mktemp("fuzz") / Path(name).name
    path.write_text("".join(text))
    try:
        reader(path)
    except LegacyFormatError as exc:
        assert exc.file == str(path) and exc.row >= 0


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 40 * 113 - 1), st.sampled_from(list("0 .-+eEdDx\n\r,N")), st.booleans())
def test_mutated_particle_file_raises_only_legacy_format_error(tmp_path_factory, pos, ch, delete) -> None:
    lines = (LEGACY / "case3_flap_beach" / "IPART").read_text().splitlines(keepends=True)[:40]
    text = "".join(lines)
    text = text[:pos] + ("" if delete else ch) + text[pos + 1 :]
    path = tmp_path_factory.mktemp("fuzz") / "IPART"
    path.write_text(text)
    try:
        table = read_particle_table(path, 40)
    except LegacyFormatError as exc:
        assert exc.file == str(path) and 1 <= exc.row <= 41
    else:
        assert table.shape == (40, 7) and np.isfinite(table).all()
