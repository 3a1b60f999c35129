"""gfortran number formats: Ew.d, ESw.d, list-directed output, and parsing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pysph_driver.legacy import (
    format_e,
    format_es,
    parse_fortran_float,
    parse_fortran_int,
)
from pysph_driver.legacy.fortran_format import _format_e_scalar, list_int, list_real
from tests.helpers.legacy import (  # noqa: F401
    CASES,
    FIXED_FILES,
    LEGACY,
    _assert_same,
    _copy_case,
    _write_lines,
)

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


def test_format_e_large_table() -> None:
    # A PART-sized table: 113 characters per row (7 x 16 + newline), every row the scalar
    # formatting of its values. (Its speed shows in the benchmarks' Python share, not here:
    # no timing assertions in tests.)
    table = np.random.default_rng(1).normal(size=(20_000, 7)) * 1e3
    text = format_e(table)
    assert len(text) == 20_000 * 113
    rows = text.splitlines()
    for k in (0, 9_999, 19_999):
        assert rows[k] == "".join(format_e(np.array([[v]])).rstrip("\n") for v in table[k])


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
