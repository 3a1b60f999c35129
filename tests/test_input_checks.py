"""Inputs checked before work: case-file options where they are read, legacy row counts against
INDAT, warnings for inconsistent settings, and non-printable input shown escaped (issue 14, item 2)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from pysph_driver.casefile import parse_case_file, parse_case_text
from pysph_driver.check.case import case_warnings, cfl_time_step, check_case_file
from pysph_driver.check.estimate import estimate_case
from pysph_driver.errors import CaseFileError, LegacyFormatError
from pysph_driver.gauges import read_gauges
from pysph_driver.legacy.indat import read_indat
from pysph_driver.legacy.particles_io import check_particle_rows, count_rows, read_particle_file
from pysph_driver.legacy.run_dir import read_run_directory

from .conftest import LEGACY

DEMO = LEGACY / "demo_cases"
DEMO_NAMES = ["Case1", "Case2", "Case3", "Case4", "Case6", "Case7", "Case8"]
CASE1_DIR = LEGACY / "case1_dambreak"

# Every integer item of the grammar (docs/spec/options.md §codes, docs/spec/casefile.md §grammar), with its
# smallest value.
OPTIONS = {
    "i_restartRun", "i_kernel", "i_algorithm", "i_densityFilter", "i_kernelcorrection", "i_viscos",
    "i_vort", "i_EoS", "iBC", "i_geometry", "lattice", "i_obstacleShape", "iopt_kind", "i_paddleType",
    "i_FB_type", "initial", "i_correct_pb", "iopt_wavemaker", "iopt_RaichlenWedge", "i_water",
    "i_water2", "i_wave", "iRiemannSolver", "i_compile_opt", "i_Precision",
}  # fmt: skip
COUNTS = {"ndt_VerletPerform", "ndt_FilterPerform", "ndt_DBCPerform", "ndens", "Nfreq", "number"}


def demo_lines(name: str) -> list[str]:
    return (DEMO / f"{name}.txt").read_text().splitlines()


def with_line(lines: list[str], line: int, text: str) -> str:
    edited = list(lines)
    edited[line - 1] = text
    return "\n".join(edited) + "\n"


def integer_items(name: str) -> list[tuple[int, str]]:
    """(line, item) of every single-value integer line of a demo case, loop flags included."""
    case = parse_case_file(DEMO / f"{name}.txt")
    out = []
    for key, line in case.lines.items():
        item = re.sub(r"\[\d+\]", "", key.rsplit(".", 1)[-1])
        if item in OPTIONS or item in COUNTS or item.endswith("_flag"):
            out.append((line, item))
    return sorted(set(out))


@pytest.mark.parametrize("name", DEMO_NAMES)
def test_every_integer_option_is_range_checked_on_its_own_line(name: str) -> None:
    # Walk every integer line of the demo case: an out-of-range value (-3 fits no option, count
    # or flag) must be reported on that very line, before the parser reads on down a wrong branch.
    lines = demo_lines(name)
    items = integer_items(name)
    assert len(items) >= 20
    for line, item in items:
        rest = lines[line - 1].split(maxsplit=1)[1:]
        with pytest.raises(CaseFileError) as info:
            parse_case_text(with_line(lines, line, " ".join(["-3", *rest])), "c.txt")
        assert (info.value.line, info.value.found) == (line, "-3"), (item, str(info.value))
        assert str(info.value).startswith(f"c.txt:{line}: expected ")


@pytest.mark.parametrize(
    ("name", "line", "value", "item"),
    [
        ("Case1", 13, "3", "iBC"), ("Case1", 9, "2", "i_vort"), ("Case1", 15, "4", "i_geometry"),
        ("Case1", 1, "4", "i_restartRun"), ("Case1", 3, "5", "i_algorithm"),
        ("Case1", 4, "3", "i_densityFilter"), ("Case1", 5, "0", "ndt_FilterPerform"),
        ("Case1", 14, "-1", "ndt_DBCPerform"), ("Case1", 20, "0,2,0", "iperY"),
        ("Case1", 34, "0.0001,2", "ivar_dt"), ("Case1", 37, "3", "iRiemannSolver"),
        ("Case1", 38, "5", "i_compile_opt"), ("Case1", 39, "3", "i_Precision"), ("Case1", 26, "4", "initial"),
        ("Case1", 21, "2", "iopt_addwall"), ("Case3", 30, "0", "Nfreq"),
    ],
)  # fmt: skip
def test_out_of_range_values(name: str, line: int, value: str, item: str) -> None:
    lines = demo_lines(name)
    assert lines[line - 1].split()[0].count(",") == value.count(","), lines[line - 1]
    with pytest.raises(CaseFileError, match=rf"^c.txt:{line}: expected {item} \(integer: "):
        parse_case_text(with_line(lines, line, value + "\t\tcomment"), "c.txt")


@pytest.mark.parametrize(
    ("deleted", "line", "found"),
    [
        (8, 13, "15"),  # viscos_val gone: i_EoS reads h_SWL = 2 (ideal gas), iBC then reads 15
        (21, 25, "2"),  # the wall flag gone: the flags shift until the 'initial = 2' line
        (1, 1, "5"),  # i_restartRun gone: the kernel 5 is no start option
        (4, 4, "30"),  # i_densityFilter gone: the filter period 30 is no filter
        (26, 26, "0"),  # 'initial' gone: i_correct_pb = 0 is no initial condition
    ],
)
def test_a_deleted_line_is_reported_where_it_becomes_detectable(deleted: int, line: int, found: str) -> None:
    # Before the options were range-checked on reading, the first was reported at line 16
    # ('4.0' as the lattice) and the second at line 29: several lines late.
    lines = demo_lines("Case1")
    text = "\n".join(lines[: deleted - 1] + lines[deleted:]) + "\n"
    with pytest.raises(CaseFileError) as info:
        parse_case_text(text, "c.txt")
    assert (info.value.line, info.value.found) == (line, found), str(info.value)


def test_every_single_line_deletion_is_reported() -> None:
    # Each line of each demo case deleted in turn: always a CaseFileError (parse or validation),
    # never later than 9 lines after the deletion (runs of interchangeable real lines such as a
    # wavemaker's frequencies cannot be told apart before their kind changes), and on average
    # within 1.5 lines (1.27 now; it was 1.76 before the integer options were checked where they are read).
    from pysph_driver.casefile import validate_case

    lags = []
    for name in DEMO_NAMES:
        lines = demo_lines(name)
        last = parse_case_file(DEMO / f"{name}.txt").line_of("i_Precision")  # the rest is ignored
        for i in range(last):
            if not lines[i].strip():
                continue  # blank lines are skipped anyway
            text = "\n".join(lines[:i] + lines[i + 1 :]) + "\n"
            with pytest.raises(CaseFileError) as info:
                validate_case(parse_case_text(text, "c.txt"))
            lags.append(info.value.line - (i + 1))
    assert min(lags) >= -1 and max(lags) <= 9
    assert sum(lags) / len(lags) < 1.5, sum(lags) / len(lags)


# --- non-printable input ---------------------------------------------------------------------------


def test_utf8_bom_is_ignored_and_elsewhere_escaped(tmp_path: Path) -> None:
    data = (DEMO / "Case1.txt").read_bytes()
    path = tmp_path / "bom.txt"
    path.write_bytes(b"\xef\xbb\xbf" + data)
    assert parse_case_file(path) == parse_case_file(DEMO / "Case1.txt")
    assert parse_case_text("\ufeff" + data.decode()) == parse_case_file(DEMO / "Case1.txt")
    path.write_bytes(data.replace(b"\n1  ", b"\n\xef\xbb\xbf1  ", 1))
    with pytest.raises(CaseFileError) as info:
        parse_case_file(path)
    assert str(info.value).endswith("found '\\ufeff1'") and info.value.line == 3


def test_nul_byte_is_a_clean_error_and_escaped(tmp_path: Path) -> None:
    path = tmp_path / "nul.txt"
    path.write_bytes((DEMO / "Case1.txt").read_bytes().replace(b"0.3 ", b"0.3\x00", 1))
    with pytest.raises(CaseFileError) as info:
        parse_case_file(path)
    message = str(info.value)
    assert message.startswith(f"{path}:8: expected a text case file (this line holds a NUL byte")
    assert "found '0.3\\x00  \\t\\t\\tViscosity" in message
    assert "\x00" not in message and "\t" not in message


@pytest.mark.parametrize(
    "data",
    [
        bytes(range(256)) * 8,
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
        bytes(range(128, 256)),
        b"\xff\xfe0\x00\n\x00",
    ],
    ids=["all-bytes", "png", "high-bytes", "utf16"],
)
def test_binary_file_gives_a_clean_case_file_error(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "binary.txt"
    path.write_bytes(data)
    with pytest.raises(CaseFileError) as info:
        parse_case_file(path)
    message = str(info.value)
    assert message.isascii() and message.isprintable(), message
    assert info.value.exit_code == 2


def test_gauge_file_bom_binary_and_escaped_names(tmp_path: Path) -> None:
    path = tmp_path / "g.csv"
    path.write_bytes(b"\xef\xbb\xbfname,x\nWG1, 1.0\n")
    assert [g.name for g in read_gauges(path)] == ["WG1"]
    path.write_bytes(b"name,x\nWG\x071, 1.0\n")
    with pytest.raises(CaseFileError, match=r"g.csv:2: expected a non-empty printable ASCII gauge name, "
                                            r"found 'WG\\x071'"):  # fmt: skip
        read_gauges(path)
    path.write_bytes(b"name,x\nWG\xe91, 1.0\n")  # Latin-1 text
    with pytest.raises(CaseFileError, match=r"found 'WG\\xe91'"):
        read_gauges(path)
    path.write_bytes(b"name,x\nWG1,\x001.0\n")
    with pytest.raises(CaseFileError, match=r"g.csv:2: expected a text gauge file .*found 'WG1,\\x001.0'"):
        read_gauges(path)


# --- legacy row counts -----------------------------------------------------------------------------


def copy_case1(tmp_path: Path, outputs: bool = True) -> Path:
    d = tmp_path / "case1"
    shutil.copytree(CASE1_DIR, d)
    if not outputs:  # the inputs only, as SPHYSICSgen2D leaves them
        for name in ("DT", "ENERGY", "EPART", "RESTART", "PART_0001", "PART_0002"):
            (d / name).unlink()
    return d


def test_count_rows_ignores_trailing_blank_lines(tmp_path: Path) -> None:
    assert count_rows(CASE1_DIR / "IPART") == 5123
    p = tmp_path / "t"
    p.write_bytes(b"a\r\nb\n\n  \n\n")
    assert count_rows(p) == 2
    p.write_bytes(b"")
    assert count_rows(p) == 0


def test_truncated_ipart_is_refused_by_solve(tmp_path: Path) -> None:
    from pysph_driver.run.runner import solve_directory

    d = copy_case1(tmp_path, outputs=False)
    rows = (d / "IPART").read_text().splitlines(keepends=True)
    (d / "IPART").write_text("".join(rows[:3000]))
    with pytest.raises(LegacyFormatError) as info:
        solve_directory(d, tmax=1e-4, progress=False)
    assert str(info.value) == (
        f"{d / 'IPART'}:3001: IPART has 3000 rows, but INDAT says np = 5123 "
        "(801 boundary + 4322 fluid): the file is truncated (2123 missing)"
    )
    assert info.value.exit_code == 3
    assert not any((d / name).exists() for name in ("PART_0001", "DT", "run.json"))  # refused before work


def test_ipart_with_extra_rows_is_refused(tmp_path: Path) -> None:
    from pysph_driver.check.support import check_directory_supported

    d = copy_case1(tmp_path)
    rows = (d / "IPART").read_text().splitlines(keepends=True)
    (d / "IPART").write_text("".join(rows + rows[:7]))
    indat = read_indat(d / "INDAT")
    pattern = r"IPART:5124: IPART has 5130 rows, but INDAT says np = 5123 \(801 boundary \+ 4322 fluid\): "
    with pytest.raises(LegacyFormatError, match=pattern + "7 rows too many"):
        check_directory_supported(d, indat)
    with pytest.raises(LegacyFormatError, match="7 rows too many"):
        read_particle_file(d / "IPART", indat.nb, indat.nbf, n_particles=indat.np)


def test_truncated_part_file_is_refused_by_convert(tmp_path: Path) -> None:
    from pysph_driver.run.convert import convert_run

    d = copy_case1(tmp_path)
    rows = (d / "PART_0002").read_text().splitlines(keepends=True)
    (d / "PART_0002").write_text("".join(rows[:-1]))
    gauges = tmp_path / "g.csv"
    gauges.write_text("name,x\nG1,1.0\n")
    with pytest.raises(LegacyFormatError, match=r"PART_0002:5123: PART_0002 has 5122 rows, but INDAT says "
                                                r"np = 5123 .*truncated \(1 missing\)"):  # fmt: skip
        convert_run(d, gauges, tmp_path / "out.nc")
    with pytest.raises(LegacyFormatError, match="PART_0002 has 5122 rows"):
        read_run_directory(d)


def test_check_particle_rows_names_fixed_boundaries(tmp_path: Path) -> None:
    p = tmp_path / "PART_0001"
    p.write_text("x\n" * 10)
    with pytest.raises(LegacyFormatError, match=r"np = 12 \(5 boundary: 3 fixed \+ 7 fluid\)"):
        check_particle_rows(p, 12, 5, 3)
    assert check_particle_rows(p, 10) == 10


@pytest.mark.parametrize(
    ("field", "value", "row", "pattern"),
    [
        ("np", 0, 26, "np = 0: a case needs at least one particle"),
        ("nb", 6000, 27, "nb = 6000 boundary particles: expected 0 <= nb <= np = 5123"),
        ("nbf", 900, 28, "nbf = 900 fixed boundary particles: expected 0 <= nbf <= nb = 801"),
        ("nbf", -1, 28, "nbf = -1 fixed"),
    ],
)
def test_indat_counts_must_hold(tmp_path: Path, field: str, value: int, row: int, pattern: str) -> None:
    lines = (CASE1_DIR / "INDAT").read_text().splitlines()
    lines[row - 1] = f"  {value}"
    path = tmp_path / "INDAT"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(LegacyFormatError, match=rf"INDAT:{row}: {re.escape(pattern)}"):
        read_indat(path)


# --- warnings --------------------------------------------------------------------------------------


def test_fixed_dt_above_the_cfl_estimate_warns() -> None:
    lines = demo_lines("Case1")
    base = parse_case_text("\n".join(lines) + "\n", "c.txt")
    limit = cfl_time_step(base)
    # Case1: h = 0.92 sqrt(2) 0.03 = 0.039 m, c0 = 10 sqrt(9.81 x 2) = 44.3 m/s, CFL 0.2
    assert limit == pytest.approx(0.2 * 0.0390323 / 44.294, rel=1e-4)
    fixed = parse_case_text(with_line(lines, 34, f"{5 * limit:.6g},0"), "c.txt")
    warnings = case_warnings(fixed)
    assert any(w.startswith("c.txt:34: fixed time step dt = ") and " 5 x the CFL estimate" in w
               for w in warnings)  # fmt: skip
    ok = parse_case_text(with_line(lines, 34, f"{0.9 * limit:.6g},0"), "c.txt")
    assert not any("CFL estimate" in w for w in case_warnings(ok))
    variable = parse_case_text(with_line(lines, 34, f"{5 * limit:.6g},1"), "c.txt")
    assert any("initial time step (used by the first step)" in w for w in case_warnings(variable))
    # the warning reaches `check`
    assert not any("CFL" in w for w in check_case_file(DEMO / "Case1.txt").warnings)


def test_still_water_level_against_the_filled_water() -> None:
    lines = demo_lines("Case1")  # h_SWL = 2 m, water column filled to 2 m
    assert not any("h_SWL" in w for w in case_warnings(parse_case_text("\n".join(lines) + "\n", "c.txt")))
    high = parse_case_text(with_line(lines, 11, "2.5"), "c.txt")
    # the fill's top is nint(ZZmax/dz) dz = 67 x 0.03 = 2.01 m
    assert any(w.startswith("c.txt:11: h_SWL = 2.5 m is above the filled water level 2.01 m (fill region of "
                            "line 28)") for w in case_warnings(high))  # fmt: skip
    close = parse_case_text(with_line(lines, 11, "2.02"), "c.txt")  # within dx = 0.03
    assert not any("h_SWL" in w for w in case_warnings(close))


def test_other_inconsistent_settings_warn() -> None:
    lines = demo_lines("Case3")  # paddle_SWL 0.15, flap paddle z 0..0.6
    warnings = case_warnings(parse_case_file(DEMO / "Case3.txt"))
    assert any("c.txt" not in w and ":26: paddle_SWL = 0.15 m differs from the filled water level 0.18 m" in w
               for w in warnings)  # fmt: skip
    low = parse_case_text(with_line(lines, 28, "0.0,0.1"), "c.txt")
    assert any(w.startswith("c.txt:28: the paddle top z = 0.1 m is below the water level")
               for w in case_warnings(low))  # fmt: skip
    late = parse_case_text(with_line(lines, 29, "100"), "c.txt")
    assert any(w.startswith("c.txt:29: the wavemaker starts at t = 100 s") for w in case_warnings(late))
    first = parse_case_text(with_line(lines, 47, "50"), "c.txt")
    assert any(w.startswith("c.txt:47: the first output at trec_ini = 50 s") for w in case_warnings(first))
    dry_lines = demo_lines("Case1")
    dry = parse_case_text(with_line(dry_lines, 29, "0.0,0.01"), "c.txt")  # below the first row above the bed
    warnings = case_warnings(dry, estimate_case(dry))
    assert any(w.startswith("c.txt:28: no fluid particle") for w in warnings)


def test_summary_escapes_the_paddle_file_name() -> None:
    from pysph_driver.check.describe import describe_case

    lines = demo_lines("Case7")
    line = next(i for i, text in enumerate(lines, start=1) if text.startswith("FocusWavePaddle.dat"))
    case = parse_case_text(with_line(lines, line, "Focus\x1b[2JWave.dat\t\tfile"), "c.txt")
    text = describe_case(case, warnings=[])
    assert "motion from Focus\\x1b[2JWave.dat" in text and "\x1b" not in text
