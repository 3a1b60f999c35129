"""The Python <-> Fortran interface: fields in the original order, solver instances, errors, threads."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.errors import SolverError
from pysph_driver.solver import core as library
from pysph_driver.solver.core import STATE_ARRAYS, Solver

from .conftest import REPO, fluid_particles, solver_config


def make_solver() -> Solver:
    x = np.array([0.0, 0.01, 0.02])
    return Solver(solver_config(), fluid_particles(x, np.zeros(3), 0.01))


def test_fields_round_trip_in_the_original_order() -> None:
    s = make_solver()
    for name in STATE_ARRAYS:
        v = s.field(name)
        assert v.shape == (3,)
        assert v.dtype == (np.int32 if name == "iflag" else np.float64), name
    # a field set from Python is seen by Fortran: move a particle out of range of the others
    x = s.field("x")
    x[2] = 10.0
    s.set_field("x", x)
    np.testing.assert_array_equal(s.field("x"), x)
    pairs = s.neighbour_pairs().tolist()
    assert [0, 2] not in pairs and [1, 2] not in pairs
    # the order seen from Python stays the original one after the kernel reorders its slots
    s.step(1)
    assert s.itime == 1 and s.reorders >= 1
    np.testing.assert_array_equal(s.field("mass"), make_solver().field("mass"))


def test_two_solvers_live_in_one_process() -> None:
    a, b = make_solver(), make_solver()
    b.set_field("u", 0.5)
    a.step(3)
    assert a.itime == 3 and b.itime == 0
    np.testing.assert_array_equal(b.field("u"), 0.5)
    del a
    c = make_solver()
    assert c.itime == 0 and b.itime == 0


def test_many_solvers_grow_the_handle_table_without_moving_a_run() -> None:
    runs = [make_solver() for _ in range(10)]  # the table starts with 4 entries
    for k, run in enumerate(runs):
        run.set_field("u", 0.01 * k)
    runs[0].step(2)
    assert runs[0].itime == 2
    for k, run in enumerate(runs[1:], start=1):
        np.testing.assert_array_equal(run.field("u"), 0.01 * k)
        assert run.itime == 0


def test_configuration_reaches_fortran() -> None:
    s = make_solver()
    handle = s._handle
    codes_int, codes_real = library._CONFIG_INT, library._CONFIG_REAL
    assert library._call(library._data.get_config_int, handle, codes_int["i_kernel"]) == 5
    h = library._call(library._data.get_config_real, handle, codes_real["h"])
    assert h == pytest.approx(0.92 * np.sqrt(2) * 0.01)


def test_python_defaults_match_the_fortran_ones() -> None:
    # Every SolverConfig field is a Fortran sph_config component, and the defaults agree.
    fortran = library.kernel_defaults()
    fields = {f.name: f for f in dataclasses.fields(library.SolverConfig)}
    assert set(fields) == set(fortran)
    for name, f in fields.items():
        if f.default is not dataclasses.MISSING:
            assert f.default == fortran[name], name
            assert isinstance(fortran[name], type(f.default)), name


def test_bad_configuration_is_a_solver_error() -> None:
    with pytest.raises(SolverError, match="unknown kernel i_kernel = 4"):
        Solver(solver_config(i_kernel=4), fluid_particles([0.0], [0.0], 0.01))
    with pytest.raises(SolverError, match="CFL number"):
        Solver(solver_config(cfl=1.5), fluid_particles([0.0], [0.0], 0.01))


def test_thread_count_can_be_set() -> None:
    before = library.get_num_threads()
    library.set_num_threads(1)
    assert library.get_num_threads() == 1
    library.set_num_threads(before)


def test_fortran_library_code_has_no_stop_common_or_io() -> None:
    # design.md §3-4: no stop/error stop, no COMMON, no print or file I/O; implicit none everywhere.
    forbidden = re.compile(
        r"^\s*((error\s+)?stop\b|common\s*/|print\b|open\s*\(|read\s*\(\s*\d|"
        r"write\s*\(\s*(\*|\d))",
        re.IGNORECASE,
    )
    sources = sorted((REPO / "fortran").glob("*.f90"))
    assert sources
    for path in sources:
        text = path.read_text()
        assert re.search(r"implicit\s+none", text, re.IGNORECASE), path.name
        for number, line in enumerate(text.splitlines(), 1):
            assert not forbidden.match(line), f"{path.name}:{number}: {line.strip()}"
        module = re.search(r"^\s*module\s+(\w+)", text, re.IGNORECASE | re.MULTILINE)
        assert module and module.group(1).lower() == path.stem.lower(), path.name
        assert re.search(r"^\s*private\s*$", text, re.IGNORECASE | re.MULTILINE), f"{path.name} not private"


def test_fortran_has_no_module_state_but_the_handle_table() -> None:
    # A run is a solver instance (sph_solver); the only module variable is sph_handles' table.
    module_var = re.compile(r"^\s*(real|integer|logical|type\s*\(|character)[^!]*\bsave\b", re.IGNORECASE)
    for path in sorted((REPO / "fortran").glob("*.f90")):
        hits = [n for n, line in enumerate(path.read_text().splitlines(), 1) if module_var.match(line)]
        if path.name == "sph_handles.f90":
            assert len(hits) == 1, f"sph_handles.f90: expected only the handle table, found lines {hits}"
        else:
            assert not hits, f"{path.name}: module state at lines {hits}"


def test_version_is_exposed() -> None:
    import pysph_driver

    assert re.fullmatch(r"\d+\.\d+\.\d+", pysph_driver.__version__)
    assert Path(library.__file__).name == "core.py"
