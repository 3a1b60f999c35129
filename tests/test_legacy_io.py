"""Tests of pysph_driver.legacy: gfortran number formats and every legacy SPHysics file reader/writer."""

from __future__ import annotations

import math
import os
import shutil
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pysph_driver.errors import LegacyFormatError
from pysph_driver.legacy import (
    DtLog,
    EnergyLog,
    FloatingBodies,
    FloatingBody,
    Gate,
    Indat,
    Matlabin,
    Normals,
    Obstacle,
    RectObstacle,
    Restart,
    TsunamiLandslide,
    WaveComponent,
    Wavemaker,
    find_part_files,
    format_e,
    format_es,
    format_indat,
    parse_fortran_float,
    parse_fortran_int,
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
    read_vort,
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
    write_vort,
    write_wavemaker,
)
from pysph_driver.legacy.fortran_format import _format_e_scalar, list_int, list_real
from pysph_driver.particles import ParticleSet


def _shared_legacy() -> Path:
    here = Path(__file__).resolve()
    for cand in (here.parents[1].parent / "shared", here.parents[2] / "shared", Path("/work/shared")):
        if (cand / "legacy_sphysics").is_dir():
            return cand / "legacy_sphysics"
    pytest.skip("shared/legacy_sphysics not available")


LEGACY = _shared_legacy()
CASES = ["case1_dambreak", "case3_flap_beach"]
FIXED_FILES = ["IPART", "PART_0001", "PART_0002", "EPART", "ENERGY"]


@pytest.fixture(params=CASES)
def case_dir(request: pytest.FixtureRequest) -> Path:
    return LEGACY / request.param


def _copy_case(case: str, tmp_path: Path) -> Path:
    dst = tmp_path / case
    shutil.copytree(LEGACY / case, dst)
    for p in dst.iterdir():
        p.chmod(0o644)
    dst.chmod(0o755)
    return dst


# ------------------------------------------------------------------------------------ fortran_format

# produced by gfortran 12.2: write(*,'(8eW.D)') 1.5, -1.5, 0, 1d-120, -1d150, NaN, -Inf, 123.456
GFORTRAN_E = {
    (16, 8): "  0.15000000E+01 -0.15000000E+01  0.00000000E+00  0.10000000-119 -0.10000000+151"
    "             NaN       -Infinity  0.12345600E+03",
    (15, 8): " 0.15000000E+01-0.15000000E+01 0.00000000E+00 0.10000000-119-0.10000000+151"
    "            NaN      -Infinity 0.12345600E+03",
    (14, 8): "0.15000000E+01-.15000000E+010.00000000E+000.10000000-119-.10000000+151"
    "           NaN     -Infinity0.12345600E+03",
    (13, 8): ".15000000E+01*************.00000000E+00.10000000-119*************"
    "          NaN    -Infinity.12345600E+03",
    (10, 3): " 0.150E+01-0.150E+01 0.000E+00 0.100-119-0.100+151       NaN -Infinity 0.123E+03",
    (6, 1): ".2E+01******.0E+00.1-119******   NaN  -Inf.1E+03",
    (3, 1): "***************NaN******",
    (
        12,
        4,
    ): "  0.1500E+01 -0.1500E+01  0.0000E+00  0.1000-119 -0.1000+151         NaN   -Infinity  0.1235E+03",
}
E_VALUES = [1.5, -1.5, 0.0, 1e-120, -1e150, math.nan, -math.inf, 123.456]


@pytest.mark.parametrize("wd", list(GFORTRAN_E))
def test_format_e_matches_gfortran(wd: tuple[int, int]) -> None:
    assert format_e(np.array(E_VALUES), *wd) == GFORTRAN_E[wd]


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (3.75, "  0.37500000E+01"),
        (-1.2345678e-4, " -0.12345678E-03"),
        (0.0, "  0.00000000E+00"),
        (-0.0, " -0.00000000E+00"),
        (1e100, "  0.10000000+101"),
        (1e-100, "  0.10000000E-99"),
        (9.999999995, "  0.10000000E+02"),
        (5e-324, "  0.49406565-323"),
        (1.7976931348623157e308, "  0.17976931+309"),
        (1.25e-5, "  0.12500000E-04"),
        (math.inf, "        Infinity"),
        (math.nan, "             NaN"),
    ],
)
def test_format_e_scalars(value: float, text: str) -> None:
    assert format_e(value) == text
    assert format_e(np.array([[value]])) == text + "\n"


def test_format_e_shapes() -> None:
    assert format_e(np.array([1.0, 2.0])) == "  0.10000000E+01  0.20000000E+01"
    assert format_e(np.empty((0, 7))) == ""
    assert format_e(np.ones((2, 3))).count("\n") == 2
    with pytest.raises(ValueError):
        format_e(np.ones((2, 2, 2)))
    with pytest.raises(ValueError):
        format_e(1.0, 16, 0)


def test_format_e_float32_exact_binary_value() -> None:
    # gfortran writes REAL*4 0.45 from its exact binary value 0.449999988...
    assert format_e(np.float32(0.45)) == "  0.44999999E+00"


_floats = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)


@settings(max_examples=300, deadline=None)
@given(st.lists(_floats, min_size=1, max_size=30), st.integers(1, 30), st.integers(1, 20))
def test_format_e_vectorised_equals_scalar(values: list[float], width: int, digits: int) -> None:
    assert format_e(np.array(values), width, digits) == "".join(
        _format_e_scalar(v, width, digits) for v in values
    )


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False))
def test_format_e_parse_roundtrip(x: float) -> None:
    text = format_e(x)
    assert len(text) == 16
    y = parse_fortran_float(text)
    assert y == pytest.approx(x, rel=5.0001e-8, abs=0.0) or abs(x) < 1e-300
    assert format_e(y) == text


def test_format_e_fast() -> None:
    table = np.random.default_rng(1).normal(size=(20_000, 7)) * 1e3
    start = time.perf_counter()
    text = format_e(table)
    elapsed = time.perf_counter() - start
    assert len(text) == 20_000 * 113
    assert elapsed < 0.5, f"format_e took {elapsed:.3f} s for 20000x7"


def test_format_es() -> None:
    assert format_es(1e-2) == "1.0000000E-02"
    assert format_es(0.0) == "0.0000000E+00"
    assert format_es(-1e-2) == "*************"
    assert format_es(1e100) == "1.0000000+100"


def test_list_directed_matches_gfortran() -> None:
    f32 = [2.0, 0.5, 280285.719, 1e-6, 0.0, -1.0, 0.06, 999999999.0, 0.1, 0.09999999, 123456789.0]
    expect = [
        "   2.00000000    ",
        "  0.500000000    ",
        "   280285.719    ",
        "   9.99999997E-07",
        "   0.00000000    ",
        "  -1.00000000    ",
        "   5.99999987E-02",
        "   1.00000000E+09",
        "  0.100000001    ",
        "   9.99999866E-02",
        "   123456792.    ",
    ]
    assert [list_real(float(np.float32(v))) for v in f32] == expect
    assert list_real(-0.0) == "  -0.00000000    "
    f64 = "".join(list_real(v, double=True) for v in [0.2, 1e-2, 0.0, 123456.7, -1.0, 1e20])
    assert f64 == (
        "  0.20000000000000001        1.0000000000000000E-002   0.0000000000000000     "
        "   123456.70000000000       -1.0000000000000000        1.0000000000000000E+020"
    )
    assert list_int(5) + list_int(-7) == "           5          -7"


@pytest.mark.parametrize(
    ("token", "value"),
    [
        ("1.", 1.0),
        (".5", 0.5),
        ("1.0d-6", 1e-6),
        ("1.0D+02", 100.0),
        ("1.0E-02", 0.01),
        ("0.10000000+100", 1e99),
        ("0.10000000-119", 1e-120),
        ("-0.1E+01", -1.0),
        ("  0.37500000E+01", 3.75),
        ("+7", 7.0),
        ("2q3", 2000.0),
        ("1e5", 1e5),
        ("-.5e1", -5.0),
    ],
)
def test_parse_fortran_float(token: str, value: float) -> None:
    assert parse_fortran_float(token) == value


def test_parse_fortran_float_specials_and_errors() -> None:
    assert math.isnan(parse_fortran_float("NaN"))
    assert parse_fortran_float("-Infinity") == -math.inf
    for bad in ["", ".", "1.0E", "E5", "1,0", "1_0", "0x10", "1.0E+0 1", "abc", "1..0", "--1"]:
        with pytest.raises(ValueError):
            parse_fortran_float(bad)


def test_parse_fortran_int() -> None:
    assert parse_fortran_int(" 5123") == 5123
    assert parse_fortran_int("5123.") == 5123
    assert parse_fortran_int("1.0E+03") == 1000
    for bad in ["5123.5", "NaN", "x", ""]:
        with pytest.raises(ValueError):
            parse_fortran_int(bad)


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
    if not src.exists():
        pytest.skip(f"{name} not in {case_dir.name}")
    data = reader(src)
    writer(tmp_path / name, data)
    again = reader(tmp_path / name)
    _assert_same(data, again)
    # gfortran layout reproduced, so even the bytes agree
    assert (tmp_path / name).read_bytes() == src.read_bytes()


def _assert_same(a: object, b: object) -> None:
    if isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b)
        for f in a.__dataclass_fields__:
            _assert_same(getattr(a, f), getattr(b, f))
    else:
        assert a == b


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
    # the reference run was shortened by hand: line 31 reads "0.15" instead of the generated 5.0 (§4.1)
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


def _write_lines(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n")
    return path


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


# -------------------------------------------------------------------------------- DT, ENERGY, RESTART


def test_read_dt(case_dir: Path) -> None:
    dt = read_dt(case_dir / "DT")
    assert len(dt) == 3 and np.all(np.diff(dt.time) > 0) and np.all(dt.dt_new > 0)
    if case_dir.name == "case3_flap_beach":
        assert dt.time[0] == 5.02200574e-02 and dt.time[1] == 0.100208789 and dt.dt_new[0] == 1.14078517e-04


def test_dt_errors(tmp_path: Path) -> None:
    lines = (LEGACY / "case3_flap_beach" / "DT").read_text().splitlines()
    with pytest.raises(LegacyFormatError, match="header") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[1:]))
    assert exc.value.row == 1
    with pytest.raises(LegacyFormatError, match="4 values") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[:2] + [lines[2].rsplit(maxsplit=1)[0]]))
    assert exc.value.row == 3
    with pytest.raises(LegacyFormatError, match="dt2") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[:2] + ["  0.1  0.2  bad  0.3"]))
    assert exc.value.row == 3


def test_energy_and_restart(case_dir: Path) -> None:
    e = read_energy(case_dir / "ENERGY")
    assert len(e) == 3 and e.time[0] == 0.0 and np.all(e.Epo_p > 0)
    r = read_restart(case_dir / "RESTART")
    assert r.ngrab == 2
    if case_dir.name == "case3_flap_beach":
        assert r == Restart(882, 0.10020879, 2, 0.11420279e-03)


def test_restart_errors(tmp_path: Path) -> None:
    p = tmp_path / "RESTART"
    p.write_text("     882  0.10020879E+00       2\n")
    with pytest.raises(LegacyFormatError, match="48"):
        read_restart(p)
    p.write_text("     8x2  0.10020879E+00       2  0.11420279E-03\n")
    with pytest.raises(LegacyFormatError, match="itime"):
        read_restart(p)
    p.write_text("")
    with pytest.raises(LegacyFormatError, match="empty"):
        read_restart(p)


def test_text_output_round_trips(tmp_path: Path) -> None:
    dt = DtLog([0.05, 0.1, 1e-9], [1e-3, 2e-3, 3.5], [4e-4, 5e-4, 6e-4], [1 / 3, 1e-4, 0.0])
    write_dt(tmp_path / "DT", dt)
    _assert_same(read_dt(tmp_path / "DT"), dt)
    e = EnergyLog(*np.arange(21.0).reshape(7, 3) / 8.0)
    write_energy(tmp_path / "ENERGY", e)
    _assert_same(read_energy(tmp_path / "ENERGY"), e)
    r = Restart(123456, 1.5, 42, 2.5e-5)
    write_restart(tmp_path / "RESTART", r)
    assert read_restart(tmp_path / "RESTART") == r
    vort = np.array([0.0, -1.25, 3.5e-7, 12.0])
    write_vort(tmp_path / "VORT_0001", vort)
    np.testing.assert_array_equal(read_vort(tmp_path / "VORT_0001", 4), vort)
    with pytest.raises(LegacyFormatError) as exc:
        read_vort(tmp_path / "VORT_0001", 5)
    assert exc.value.row == 5


# ------------------------------------------------------------------------------------- object files


def test_reference_objects() -> None:
    wm = read_wavemaker(LEGACY / "case3_flap_beach" / "wavemaker")
    assert (wm.iopt_wavemaker, wm.i_paddleType, wm.nwavemaker_ini, wm.nwavemaker_end) == (1, 2, 388, 418)
    assert (wm.stroke, wm.paddle_fileName, wm.Nfreq, wm.components[0].Period) == (
        0.242200002,
        "noPaddleFileName",
        1,
        1.39999998,
    )
    assert read_wavemaker(LEGACY / "case1_dambreak" / "wavemaker") == Wavemaker(0)
    for case in CASES:
        d = LEGACY / case
        assert read_gate(d / "gate") == Gate(0)
        assert read_obstacle(d / "obstacle") == Obstacle(0)
        assert read_tsunami_landslide(d / "Tsunami_Landslide.txt") == TsunamiLandslide(0)
        indat = read_indat(d / "INDAT")
        fb = read_floating_bodies(d / "Floating_Bodies.txt")
        assert fb.iopt_FloatingBodies == 0 and fb.bodies == () and fb.nbfm == indat.nb
        m = read_matlabin(d / "matlabin")
        assert (m.np, m.vlx, m.vly, m.vlz, m.out, m.nb, m.nbf) == (
            indat.np,
            indat.vlx,
            indat.vly,
            indat.vlz,
            indat.out,
            indat.nb,
            indat.nbf,
        )


def test_read_normals_case3() -> None:
    n = read_normals(LEGACY / "case3_flap_beach" / "NORMALS.init", nb=418)
    assert len(n) == 418 and n.iabs.dtype == np.int64
    np.testing.assert_array_equal(n.iabs, np.arange(1, 419))
    assert (n.xnb[0], n.znb[0], n.i_minus1[0], n.i_plus1[0], n.x[0], n.z[0]) == (-1.0, 0.0, 1, 2, 3.75, 0.2)
    assert (n.xnb[387], n.i_minus1[387], n.i_plus1[387]) == (0.92006278, 389, 388)
    with pytest.raises(LegacyFormatError, match="nb = 419") as exc:
        read_normals(LEGACY / "case3_flap_beach" / "NORMALS.init", nb=419)
    assert exc.value.row == 419


def test_object_errors(tmp_path: Path) -> None:
    lines = (LEGACY / "case3_flap_beach" / "wavemaker").read_text().splitlines()
    with pytest.raises(LegacyFormatError, match="twinitial") as exc:
        read_wavemaker(_write_lines(tmp_path / "wavemaker", lines[:-1]))
    assert exc.value.row == 16
    lines[3] = "41x"
    with pytest.raises(LegacyFormatError, match="nwavemaker_end") as exc:
        read_wavemaker(_write_lines(tmp_path / "wavemaker", lines))
    assert exc.value.row == 4
    with pytest.raises(LegacyFormatError, match="extra"):
        read_gate(_write_lines(tmp_path / "gate", ["0", "5"]))
    with pytest.raises(LegacyFormatError, match="8 values") as exc:
        read_normals(_write_lines(tmp_path / "NORMALS.init", [" 1.0 0.0 1 0 1 2 3.0"]))
    assert exc.value.row == 1
    with pytest.raises(LegacyFormatError, match="i_plus1"):
        read_normals(_write_lines(tmp_path / "NORMALS.init", [" 1.0 0.0 1 0 1 2.5 3.0 4.0"]))
    with pytest.raises(LegacyFormatError, match="nbf"):
        read_matlabin(_write_lines(tmp_path / "matlabin", ["10", "1.", "0.", "1.", "0.1", "5"]))


def test_object_writers_round_trip(tmp_path: Path) -> None:
    wm = Wavemaker(
        1,
        1,
        388,
        418,
        0.13,
        0.1211,
        0.15,
        0.1344,
        0.2422,
        0.5,
        "FocusWavePaddle.dat",
        (WaveComponent(0.01, 1.4, 0.0, 0.0), WaveComponent(0.02, 2.0 / 3.0, math.pi, 0.25)),
    )
    gate = Gate(1, 400, 430, 0.0, 1.5, 0.2, ("1", "431", "440", "   0.0 1.0", "0.3"))
    obst = Obstacle(
        1,
        (
            RectObstacle(1.0 / 3.0, 2.0, 0.0, 0.0, 0.0, 0.1 + 0.2, 0.5),
            RectObstacle(2.5, 3.0, 0.0, 0.0, -0.1, 0.4, 0.0),
        ),
    )
    body = FloatingBody(1, 12.5, 0.3, 0.2, 0.1, 800.0, 0.8, 0.1, 1.25, 0.35, 0.0, -0.01, 0.02, 450)
    fbs = FloatingBodies(1, 418, (body, replace(body, i_num_FB=2, Box_XC=2.0, nb_FB=480)))
    cases = [
        (wm, read_wavemaker, write_wavemaker),
        (Wavemaker(0), read_wavemaker, write_wavemaker),
        (gate, read_gate, write_gate),
        (Gate(0), read_gate, write_gate),
        (obst, read_obstacle, write_obstacle),
        (Obstacle(0), read_obstacle, write_obstacle),
        (fbs, read_floating_bodies, write_floating_bodies),
        (FloatingBodies(0, 9), read_floating_bodies, write_floating_bodies),
        (TsunamiLandslide(1, math.tan(0.5)), read_tsunami_landslide, write_tsunami_landslide),
        (TsunamiLandslide(0), read_tsunami_landslide, write_tsunami_landslide),
        (Matlabin(4063, 3.75, 0.0, 0.3, 0.05, 418, 387), read_matlabin, write_matlabin),
    ]
    for k, (obj, reader, writer) in enumerate(cases):
        path = tmp_path / f"obj{k}"
        writer(path, obj)
        assert reader(path) == obj, type(obj).__name__
    assert "   1.0000000000000000E-002" not in (tmp_path / "obj4").read_text()
    normals = Normals([-1.0, 0.6], [0.0, -0.8], [1, 2], [0, 0], [1, 1], [2, 2], [3.75, 1 / 3], [0.2, 0.0])
    write_normals(tmp_path / "NORMALS.init", normals)
    back = read_normals(tmp_path / "NORMALS.init", nb=2)
    _assert_same(
        back,
        Normals(
            normals.xnb,
            normals.znb,
            normals.iabs,
            normals.irank,
            normals.i_minus1,
            normals.i_plus1,
            [3.75, 0.33333333],
            [0.2, 0.0],
        ),
    )
    with pytest.raises(ValueError):
        write_wavemaker(tmp_path / "w", replace(wm, paddle_fileName="two words"))


def test_floating_bodies_pairs_split_over_lines(tmp_path: Path) -> None:
    text = "1\n418\n1\n12.5\n0.3\n0.2\n0.1\n800\n0.8\n0.1\n1.25 0.35\n0.0\n-0.01 0.02\n450\n"
    fb = read_floating_bodies(_write_lines(tmp_path / "Floating_Bodies.txt", text.splitlines()))
    assert fb.bodies[0].bigU == 0.0 and fb.bodies[0].bigW == -0.01 and fb.bodies[0].nb_FB == 450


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
