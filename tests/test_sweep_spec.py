"""Sweep files: parameter names on the case model, the expansion into runs, and the errors.

Every error is a `SweepSpecError` at the sweep file's line of the offending key
(``file:line: expected ..., found '...'``), raised before anything is written; the
expanded cases are compared with the case file parsed and edited by hand.
"""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.sweep import SweepSpecError, expand_runs, parse_sweep_text
from pysph_driver.sweep.params import apply_parameter
from pysph_driver.sweep.spec import key_lines

from .conftest import REPO

FLUME = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"  # BEACH, one piston, dx = dz = 0.01


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    shutil.copy(FLUME, tmp_path / "flume.txt")
    shutil.copy(REPO / "inputs" / "dambreak.txt", tmp_path / "db.txt")
    return tmp_path


def spec_of(folder: Path, body: str, head: str = 'case = "flume.txt"\n'):
    path = folder / "s.toml"
    path.write_text(head + body)
    return parse_sweep_text(path.read_text(), path)


def error_of(folder: Path, body: str, head: str = 'case = "flume.txt"\n') -> str:
    with pytest.raises(SweepSpecError) as info:
        expand_runs(spec_of(folder, body, head))
    return str(info.value)


def test_grid_and_zip_expand_in_order_with_the_values_in_each_case(folder: Path) -> None:
    spec = spec_of(
        folder,
        "[set]\ntmax = 0.05\n"
        '[zip]\n"wavemaker.period" = [0.2, 0.3]\n"wavemaker.amplitude" = [0.004, 0.006]\n'
        "[grid]\ndx = [0.01, 0.02]\n",
    )
    runs = expand_runs(spec)
    assert [r.name for r in runs] == [
        "0000-period0.2-amplitude0.004-dx0.01",
        "0001-period0.2-amplitude0.004-dx0.02",
        "0002-period0.3-amplitude0.006-dx0.01",
        "0003-period0.3-amplitude0.006-dx0.02",
    ]
    base = parse_case_file(FLUME)
    run = runs[3]
    wm = base.geometry.wavemakers[0]  # type: ignore[union-attr]
    component = replace(wm.components[0], period=0.3, amplitude=0.006)
    geometry = replace(base.geometry, dx=0.02, dz=0.02, wavemakers=(replace(wm, components=(component,)),))
    assert run.case == replace(base, geometry=geometry, run=replace(base.run, tmax=0.05))
    assert run.parameters == {"tmax": 0.05, "wavemaker.period": 0.3, "wavemaker.amplitude": 0.006, "dx": 0.02}
    assert parse_case_file(FLUME).run.tmax == 0.1  # the case file is left alone


def test_full_paths_and_short_names_reach_the_same_items(folder: Path) -> None:
    case = parse_case_file(FLUME)
    a = apply_parameter(case, "geometry.wavemakers[0].components[0].period", 0.4)
    assert a == apply_parameter(case, "wavemaker.period", 0.4)
    assert apply_parameter(case, "coef", 20) == apply_parameter(case, "numerics.coef", 20.0)
    assert apply_parameter(case, "geometry.fill_flat.z_max", 0.05).geometry.fill_flat.z_max == 0.05  # type: ignore[union-attr]
    spaced = apply_parameter(case, "geometry.dx", 0.02)
    assert (spaced.dx, spaced.dz) == (0.02, 0.01)  # geometry.dx alone; dx sets both
    assert (apply_parameter(case, "dx", 0.02).dx, apply_parameter(case, "dx", 0.02).dz) == (0.02, 0.02)


def test_several_case_files_are_crossed_with_the_parameters(folder: Path) -> None:
    spec = spec_of(folder, "[grid]\ntmax = [0.01, 0.02]\n", head='cases = ["flume.txt", "db.txt"]\n')
    runs = expand_runs(spec)
    assert [r.name for r in runs] == [
        "0000-flume-tmax0.01",
        "0001-flume-tmax0.02",
        "0002-db-tmax0.01",
        "0003-db-tmax0.02",
    ]
    assert [r.case_file.name for r in runs] == ["flume.txt"] * 2 + ["db.txt"] * 2


@pytest.mark.parametrize(
    ("body", "line", "expected"),
    [
        ('[grid]\n"wavemaker.perod" = [1.0]\n', 3, "expected a field of the wavemaker (paddle_type,"),
        ("[grid]\nnonsense = [1.0]\n", 3, "expected a case item: numerics.*, run.*"),
        ("[grid]\ni_kernel = [2, 4]\n", 3, "expected i_kernel (integer: kernel: 1 Gaussian"),
        ("[grid]\ni_kernel = [2.5]\n", 3, "expected a whole number for i_kernel, found '2.5'"),
        ('[set]\ndx = "a"\n', 3, "expected a number for dx, found '\"a\"'"),
        ("[grid]\ndx = [0.01, -0.01]\n", 3, "(run 0001-dx-0.01 of flume.txt), found '-0.01'"),
        ("[grid]\ndx = []\n", 3, "expected a non-empty list of numbers for dx"),
        ("[grid]\ndx = [0.01, 0.01]\n", 3, "expected distinct values for dx"),
        ("[zip]\ndx = [0.01]\n\ntmax = [1.0, 2.0]\n", 5, "expected 1 values, as for dx, found '2'"),
        ("[set]\ndx = 0.01\n[grid]\n'geometry.dz' = [0.02]\n", 5, "expected an item not set by dx too"),
        ("[set]\ntmax = 1.0\n[grid]\ntmax = [2.0]\n", 5, "expected tmax in one table only (it is in [set])"),
        ('[set]\n"geometry.fill_flat.z_max" = 0.5\n', 3, "fill region ZZmin, ZZmax inside [0.0, 0.12]"),
        ('[set]\n"geometry.periodic" = 1\n', 3, "expected a number-valued case item"),
        ('[set]\n"gate.x_wall" = 1\n', 3, "expected a case with one gate for gate.x_wall"),
        ("[run]\nthreads = 0\n", 3, "expected threads (a whole number >= 1), found '0'"),
        ("[run]\nspeed = 1\n", 3, "expected a run option (threads,"),
        ("[summary]\nt_end = 1\n", 3, "expected a summary key (t_start)"),
        ("[grid\nx = 1\n", 2, "expected TOML, found 'Expected ']'"),
        ("colour = 1\n", 2, "expected a sweep key (case, cases,"),
    ],
)
def test_bad_parameters_are_file_line_errors(folder: Path, body: str, line: int, expected: str) -> None:
    message = error_of(folder, body)
    assert message.startswith(f"{folder / 's.toml'}:{line}: "), message
    assert expected in message, message


def test_missing_or_doubled_case_keys(folder: Path) -> None:
    assert "expected case: an existing file, found 'nope.txt'" in error_of(
        folder, "", head='case = "nope.txt"\n'
    )
    both = error_of(folder, "", head='case = "flume.txt"\ncases = ["db.txt"]\n')
    assert ":1: expected exactly one of case" in both


def test_the_error_names_the_parameter_that_broke_the_case(folder: Path) -> None:
    # i_kernel = 3 is valid, ndt_FilterPerform = 0 is not (the flume filters every 20 steps):
    # the message is at the second parameter's line, not the first's
    message = error_of(folder, "[set]\ni_kernel = 3\nndt_FilterPerform = 0\n")
    assert ":4: expected ndt_FilterPerform" in message, message


def test_key_lines_follow_tables_dotted_keys_and_multiline_arrays() -> None:
    text = (
        'case = "a"\n[grid]\ndx = [\n  0.01,\n  0.02,\n]\nwavemaker.period = [1]\n[grid.gate]\nx_wall = [1]\n'
    )
    lines = key_lines(text)
    assert lines[".case"] == 1 and lines["grid"] == 2 and lines["grid.dx"] == 3
    assert lines["grid.wavemaker.period"] == 7 and lines["grid.gate.x_wall"] == 9


def test_the_example_sweep_files_expand() -> None:
    example = REPO / "inputs" / "SF2005.sweep.toml"
    runs = expand_runs(parse_sweep_text(example.read_text(), example))
    assert len(runs) == 6 and runs[5].name == "0005-period2.42-amplitude0.1045"
    assert {r.case.run.tmax for r in runs} == {25.0}
    readme = (REPO / "README.md").read_text()
    block = readme.split("```toml\n", 1)[1].split("```", 1)[0]  # the README's sweep file
    spec = parse_sweep_text(block, REPO / "inputs" / "readme.toml")
    names = [r.name for r in expand_runs(spec)]
    assert names == [
        "0000-period1.5-amplitude0.05-dx0.02",
        "0001-period1.5-amplitude0.05-dx0.01",
        "0002-period2.0-amplitude0.08-dx0.02",
        "0003-period2.0-amplitude0.08-dx0.01",
    ]
    assert spec.options.part_files is False and spec.t_start == 10.0
