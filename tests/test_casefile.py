"""Tests of the SPHysics case-file parser, renderer and validation (pysph_driver.casefile)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pysph_driver.casefile import (
    BeachGeometry,
    BoxGeometry,
    Obstacle,
    Trapezoid,
    parse_case_file,
    parse_case_text,
    render_case,
    validate_case,
)
from pysph_driver.casefile.tokens import convert, split_values
from pysph_driver.errors import CaseFileError

from .conftest import LEGACY

ROOT = Path(__file__).resolve().parents[1]
DEMO = LEGACY / "demo_cases"
DEMO_NAMES = ["Case1", "Case2", "Case3", "Case4", "Case6", "Case7", "Case8"]
DAMBREAK = ROOT / "inputs" / "dambreak.txt"


def demo_path(name: str) -> Path:
    return DEMO / f"{name}.txt"


def demo_lines(name: str) -> list[str]:
    return demo_path(name).read_text().splitlines()


def edit_line(name: str, line: int, text: str) -> str:
    lines = demo_lines(name)
    lines[line - 1] = text
    return "\n".join(lines) + "\n"


# --- parsing and round trip -------------------------------------------------------------------------


@pytest.mark.parametrize("name", DEMO_NAMES)
def test_demo_cases_parse_validate_and_round_trip(name: str) -> None:
    case = parse_case_file(demo_path(name))
    assert case.path == str(demo_path(name))
    validate_case(case)
    text = render_case(case)
    again = parse_case_text(text, "rendered.txt")
    assert again == case
    assert render_case(again) == text
    assert all("\t" in line for line in text.splitlines())


def test_dambreak_input_parses_validates_and_round_trips() -> None:
    case = parse_case_file(DAMBREAK)
    assert validate_case(case) == []
    assert parse_case_text(render_case(case)) == case
    g = case.geometry
    assert isinstance(g, BoxGeometry)
    assert (g.vlx, g.vlz, g.dx, g.dz) == (0.6, 0.3, 0.005, 0.005)
    assert case.numerics.i_kernel == 5 and case.numerics.iBC == 2 and case.numerics.ndt_DBCPerform == 1
    assert case.numerics.i_densityFilter == 1 and case.numerics.ndt_FilterPerform == 30
    assert case.run.tmax == 0.5 and case.run.out == 0.02 and case.run.CFL_number == 0.2
    assert case.run.i_compile_opt == 1 and case.run.i_Precision == 2


def test_case1_values() -> None:
    case = parse_case_file(demo_path("Case1"))
    g = case.geometry
    assert isinstance(g, BoxGeometry)
    assert g.dx == 0.03 and g.dz == 0.03 and (g.vlx, g.vlz) == (4.0, 4.0)
    n = case.numerics
    assert (n.i_kernel, n.i_algorithm, n.i_densityFilter, n.ndt_FilterPerform) == (5, 1, 2, 30)
    assert (n.iBC, n.ndt_DBCPerform, n.visc_wall, n.lattice, n.h_SWL, n.coef) == (2, 15, 0.0, 2, 2.0, 10.0)
    assert g.initial == 2 and len(g.fills) == 1
    assert (g.fills[0].x_min, g.fills[0].x_max, g.fills[0].z_min, g.fills[0].z_max) == (0.03, 1.0, 0.03, 2.0)
    assert (case.run.tmax, case.run.out, case.run.dt, case.run.ivar_dt) == (3.0, 0.02, 0.0001, 1)
    assert case.line_of("geometry.dx") == 18 and case.line_of("i_Precision") == 39


def test_case3_paddle() -> None:
    case = parse_case_file(demo_path("Case3"))
    g = case.geometry
    assert isinstance(g, BeachGeometry)
    (paddle,) = g.wavemakers
    assert paddle.paddle_type == 2 and paddle.x_centre == 0.13
    assert (paddle.paddle_swl, paddle.flap_length, paddle.z_min, paddle.z_max) == (0.15, 0.1344, 0.0, 0.3)
    assert len(paddle.components) == 1 and paddle.components[0].amplitude == 0.2422
    assert paddle.components[0].period == 1.4
    assert paddle.line == 22
    assert case.line_of("geometry.wavemakers[0].components[0].A_wavemaker") == 31
    assert g.fill_inclined is not None and g.fill_inclined.x_min == 1.01
    assert case.numerics.visc_wall == 1.0e-5 and case.numerics.viscos_val == 1.0e-6


def test_other_demo_features() -> None:
    case2 = parse_case_file(demo_path("Case2"))
    assert isinstance(case2.geometry, BoxGeometry)
    (gate,) = case2.geometry.gates
    assert (gate.x_wall, gate.z_min, gate.z_max, gate.vx, gate.vz, gate.tgate) == (0.388, 0, 0.16, 0, 1.5, 0)
    assert len(case2.geometry.fills) == 2 and case2.geometry.fills[1].line == 34

    case4 = parse_case_file(demo_path("Case4"))
    assert isinstance(case4.geometry, BeachGeometry) and case4.geometry.wedge is not None
    assert (case4.geometry.wedge.block_width, case4.geometry.wedge.dx_w) == (0.61, 0.04)

    case6 = parse_case_file(demo_path("Case6"))
    assert isinstance(case6.geometry, BeachGeometry)
    bodies = case6.geometry.floating_bodies
    assert len(bodies) == 3 and [b.line for b in bodies] == [37, 46, 55]
    assert bodies[2].omega == 10.0 and bodies[2].dims == (0.06, 0.06)
    assert (case6.run.iRiemannSolver, case6.run.iTVD, case6.run.beta_lim) == (1, 1, 1.3)

    case7 = parse_case_file(demo_path("Case7"))
    assert isinstance(case7.geometry, BeachGeometry)
    (trap,) = case7.geometry.obstacles
    assert isinstance(trap, Trapezoid) and (trap.x1, trap.z4) == (9.605, 0.457)
    assert case7.geometry.wavemakers[0].filename == "FocusWavePaddle.dat"
    assert case7.geometry.wavemakers[0].paddle_swl == 0.5

    case8 = parse_case_file(demo_path("Case8"))
    assert isinstance(case8.geometry, BoxGeometry)
    assert case8.geometry.periodic == (1, 0, 0)
    (obst,) = case8.geometry.obstacles
    assert isinstance(obst, Obstacle) and (obst.kind, obst.ndens, obst.slope_deg) == (2, 2, 90.0)
    assert len(case8.geometry.floating_bodies) == 2


# --- record rules -----------------------------------------------------------------------------------


def test_tokens_and_number_styles() -> None:
    assert split_values("3.0,0.02      \tInput") == ["3.0", "0.02", "Input"]
    assert split_values("0, 1.0   \t\tCube") == ["0", "1.0", "Cube"]
    assert split_values("   ") == []
    for text, value in [
        ("1.", 1.0),
        (".5", 0.5),
        ("1.0e-6", 1e-6),
        ("1.0d-6", 1e-6),
        ("-2D+1", -20.0),
        ("3", 3.0),
    ]:
        assert convert(text, "real") == value
    for bad in ["1.0.0", "e5", "abc", "1e999", "nan", ""]:
        assert convert(bad, "real") is None
    assert convert("12", "int") == 12 and convert("+3", "int") == 3
    for bad in ["1.", "1.0", "1e3", "x", "99999999999"]:
        assert convert(bad, "int") is None


def test_crlf_lf_cr_tabs_and_blank_lines() -> None:
    raw = demo_path("Case1").read_bytes().decode()
    assert "\r\n" in raw and "\t" in raw
    crlf = parse_case_text(raw)
    lf = parse_case_text(raw.replace("\r\n", "\n"))
    cr = parse_case_text(raw.replace("\r\n", "\r"))
    assert crlf == lf == cr
    lines = raw.replace("\r\n", "\n").splitlines()
    spaced = "\n".join(lines[:10] + ["", "   \t"] + lines[10:])
    case = parse_case_text(spaced)
    assert case == crlf
    assert case.line_of("i_vort") == 9 and case.line_of("h_SWL") == 13


# --- error messages ---------------------------------------------------------------------------------


def test_truncated_file_reports_end_of_file() -> None:
    text = "\n".join(demo_lines("Case1")[:20]) + "\n"
    with pytest.raises(CaseFileError) as info:
        parse_case_text(text, "Case1.txt")
    assert (
        str(info.value)
        == "Case1.txt:20: expected iopt_addwall (integer: add a wall: 0 no or 1 yes), found 'end of file'"
    )
    assert info.value.line == 20 and info.value.found == "end of file"


def test_garbled_integer() -> None:
    text = edit_line("Case1", 2, "5.0  \t\t\tKernel")
    with pytest.raises(CaseFileError) as info:
        parse_case_text(text, "Case1.txt")
    assert str(info.value) == (
        "Case1.txt:2: expected i_kernel (integer: kernel: 1 Gaussian, 2 quadratic, 3 cubic or 5 Wendland), "
        "found '5.0'"
    )


def test_missing_values() -> None:
    with pytest.raises(CaseFileError) as info:
        parse_case_text(edit_line("Case1", 18, "0.03"), "c.txt")
    assert str(info.value) == "c.txt:18: expected dz (real: particle spacing in z [m]), found 'end of line'"
    with pytest.raises(CaseFileError) as info:
        parse_case_text(edit_line("Case1", 18, "0.03\t\tSpacing dx,dz?"), "c.txt")
    assert str(info.value) == "c.txt:18: expected dz (real: particle spacing in z [m]), found 'Spacing'"
    with pytest.raises(CaseFileError) as info:
        parse_case_text(edit_line("Case1", 34, "0.0001  \t\tInput dt"), "c.txt")
    assert str(info.value) == (
        "c.txt:34: expected ivar_dt (integer: variable time step: 0 no or 1 yes), found 'Input'"
    )


def test_out_of_grammar_codes_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(CaseFileError, match=r"c.txt:10: expected i_EoS .*found '4'"):
        parse_case_text(edit_line("Case1", 10, "4"), "c.txt")
    with pytest.raises(CaseFileError, match=r"c.txt:24: expected i_paddleType .*found '7'"):
        parse_case_text(edit_line("Case3", 24, "7"), "c.txt")
    with pytest.raises(
        CaseFileError,
        match=r"c.txt:2: expected i_kernel \(integer: kernel: .* 5 Wendland\), "
        r"found '4'",
    ):
        parse_case_text(edit_line("Case1", 2, "4"), "c.txt")
    lattice = r"c.txt:16: expected lattice \(integer: fluid lattice: 1 SC or 2 BCC\), found '3'"
    with pytest.raises(CaseFileError, match=lattice):
        parse_case_text(edit_line("Case3", 16, "3"), "c.txt")
    with pytest.raises(CaseFileError, match="a readable case file"):
        parse_case_file(tmp_path / "nope.txt")


# --- validation -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "line", "text", "pattern"),
    [
        ("Case1", 18, "0.0,0.03", r"c.txt:18: expected dx \(particle spacing in x\) > 0, found '0.0'"),
        ("Case1", 17, "4.0,-1", r"c.txt:17: expected vlz \(box height\) > 0, found '-1.0'"),
        ("Case1", 35, "1.5", r"c.txt:35: expected CFL_number \(CFL number\) in \(0, 1\], found '1.5'"),
        ("Case1", 31, "0,0.02", r"c.txt:31: expected tmax \(run length\) > 0"),
        ("Case1", 31, "3.0,0", r"c.txt:31: expected out \(output interval\) > 0"),
        ("Case1", 34, "0,1", r"c.txt:34: expected dt \(time step\) > 0"),
        ("Case1", 28, "0.03,4.5", r"c.txt:28: expected fill region XXmin, XXmax inside \[0.0, 4.0\]"),
        ("Case1", 29, "0.03,5.0", r"c.txt:29: expected fill region ZZmin, ZZmax inside"),
        ("Case3", 25, "5.0", r"c.txt:25: expected X_PaddleCentre \(paddle inside the domain"),
    ],
)
def test_validation_errors(name: str, line: int, text: str, pattern: str) -> None:
    case = parse_case_text(edit_line(name, line, text), "c.txt")
    with pytest.raises(CaseFileError, match=pattern):
        validate_case(case)


def test_validation_warnings() -> None:
    case = parse_case_text(edit_line("Case1", 12, "5"), "c.txt")
    warnings = validate_case(case)
    assert any(w.startswith("c.txt:12: speed-of-sound coefficient 5") for w in warnings)
    deep = parse_case_text(edit_line("Case1", 11, "0.5"), "c.txt")
    warnings = validate_case(deep)
    assert any("c.txt:12: speed-of-sound coefficient" in w for w in warnings)
    assert any(w.startswith("c.txt:28: fill region top 2") for w in warnings)
    assert not any("speed-of-sound" in w for w in validate_case(parse_case_file(demo_path("Case1"))))


def test_model_equality_ignores_lines_and_path() -> None:
    case = parse_case_file(DAMBREAK)
    other = dataclasses.replace(case, path="elsewhere.txt", lines={})
    assert other == case
    changed = dataclasses.replace(case, run=dataclasses.replace(case.run, tmax=1.0))
    assert changed != case


# --- fuzzing ----------------------------------------------------------------------------------------

_EDIT_SOURCES = {name: demo_lines(name) for name in DEMO_NAMES}
_GARBAGE = st.sampled_from(
    ["", "x", "1.", "-1", "0", "1", "2", "3", "1e999", ",", ",,", "/", "2*3", "1d0", "é"]
)


@st.composite
def edited_case(draw: st.DrawFn) -> str:
    lines = list(_EDIT_SOURCES[draw(st.sampled_from(sorted(_EDIT_SOURCES)))])
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "garbage", "truncate", "replace_token"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "garbage":
            lines.insert(i, " ".join(draw(st.lists(_GARBAGE, max_size=4))))
        elif op == "truncate":
            lines = lines[:i]
        else:
            tokens = lines[i].split()
            lines[i] = " ".join([draw(_GARBAGE), *tokens[1:]])
    return "\r\n".join(lines)


@settings(max_examples=200, deadline=None)
@given(edited_case())
def test_random_edits_raise_only_case_file_errors(text: str) -> None:
    try:
        case = parse_case_text(text, "fuzz.txt")
    except CaseFileError as exc:
        assert str(exc).startswith("fuzz.txt:")
        return
    assert parse_case_text(render_case(case)) == case
    try:
        validate_case(case)
    except CaseFileError:
        pass


@settings(max_examples=40, deadline=None)
@given(edited_case())
def test_cli_on_random_edits_gives_one_line_and_no_traceback(text: str) -> None:
    # `sphdrive check` (parse, validate, generate) on a randomly damaged demo case: either it
    # succeeds, or it exits non-zero with exactly one line on stderr, and never reports an
    # internal error (a bug) or a traceback.
    import contextlib
    import io
    import tempfile

    from pysph_driver.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.txt"
        path.write_text(text)
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["check", str(path)])
    message = err.getvalue()
    if code != 0:
        assert message.count("\n") == 1, message
        assert "internal error" not in message and "Traceback" not in message, message
        assert message.startswith("sphdrive: ")
