"""The run set-up built in memory (`RunSetup.from_generated`): ``sphdrive run`` reads back no legacy input.

``run_case`` writes INDAT, IPART, NORMALS.init and the object files into the run directory for
provenance (and for ``solve`` and ``--resume``); the solver's set-up comes from the generated
objects. These tests check that the in-memory set-up is the one the files describe, and that a
run opens none of the legacy inputs it wrote.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.generator import generate_all
from pysph_driver.run.case_dir import write_case_directory
from pysph_driver.run.rundir import INPUT_NAMES
from pysph_driver.run.runner import run_case
from pysph_driver.run.setup import RunSetup, read_ipart

from .conftest import LEGACY

DEMO = LEGACY / "demo_cases"
# Case2: a gate; Case3: repulsive walls (NORMALS.init) and a flap; Case4: the sliding wedge
# (Tsunami_Landslide.txt and its table); Case6: floating bodies; Case7: a type-3 paddle table.
CASES = ("Case2", "Case3", "Case4", "Case6", "Case7")

# NORMALS.init holds the generator's single-precision normals and positions as e16.8: 8
# significant digits, so a value read back is within half a unit of the 8th digit of the
# in-memory one (relative 5e-8 at the worst, for a mantissa of 0.1).
NORMALS_RTOL = 5e-8


def _fields_equal(a: Any, b: Any, where: str) -> None:
    """Field-by-field equality of two set-up parts (dataclasses, arrays, numbers)."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert dataclasses.is_dataclass(b), where
        for f in dataclasses.fields(a):
            _fields_equal(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, tuple | list):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            _fields_equal(x, y, f"{where}[{k}]")
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


@pytest.mark.parametrize(
    "name", [pytest.param(c, marks=pytest.mark.slow) if c == "Case7" else c for c in CASES]
)  # Case7's generation takes about 3 s on the loaded VM
def test_the_setup_in_memory_is_the_one_the_files_hold(name: str, tmp_path: Path) -> None:
    generated = generate_all(parse_case_file(DEMO / f"{name}.txt"))
    write_case_directory(generated, tmp_path)
    memory = RunSetup.from_generated(generated)
    files = RunSetup.from_directory(tmp_path, generated.indat)
    for part in ("paddle", "gate", "bodies", "wedge", "wavemaker"):
        _fields_equal(getattr(memory, part), getattr(files, part), f"{name}: {part}")
    if memory.wedge is not None:  # its table is not compared by WedgeMotion's ==
        np.testing.assert_array_equal(memory.wedge.table, files.wedge.table)  # type: ignore[union-attr]
    if memory.paddle is not None and memory.paddle.table is not None:
        np.testing.assert_array_equal(memory.paddle.table, files.paddle.table)  # type: ignore[union-attr]
    assert memory.paddle_x == files.paddle_x
    assert (memory.normals is None) == (files.normals is None)
    if memory.normals is not None:
        for f in dataclasses.fields(memory.normals):
            a, b = getattr(memory.normals, f.name), getattr(files.normals, f.name)
            if np.issubdtype(np.asarray(a).dtype, np.integer):
                np.testing.assert_array_equal(a, b, err_msg=f.name)
            else:
                np.testing.assert_allclose(a, b, rtol=NORMALS_RTOL, atol=0, err_msg=f.name)
    ipart = read_ipart(tmp_path, generated.indat)
    assert (ipart.nb, ipart.nbf, ipart.nbfm) == (
        generated.particles.nb,
        generated.particles.nbf,
        generated.particles.nbfm,
    )


def _legacy_reads(run_dir: Path, opened: list[tuple[str, Any, int]]) -> list[str]:
    """The legacy input files of ``run_dir`` among the files opened for reading."""
    found = []
    for path, mode, flags in opened:
        p = Path(os.fsdecode(path)) if isinstance(path, str | bytes | os.PathLike) else None
        if p is None or p.parent.resolve() != run_dir.resolve():
            continue
        legacy = INPUT_NAMES.fullmatch(p.name) or p.name in ("Benchmark_4_run30.txt", "FocusWavePaddle.dat")
        reading = (
            ("r" in mode and "+" not in mode)
            if isinstance(mode, str)
            else not flags & (os.O_WRONLY | os.O_RDWR)
        )
        if legacy and reading:
            found.append(p.name)
    return sorted(set(found))


_OPENED: list[tuple[str, Any, int]] = []
_WATCHING = [False]


def _audit(event: str, args: tuple[Any, ...]) -> None:
    if _WATCHING[0] and event == "open":
        _OPENED.append((args[0], args[1], args[2]))


sys.addaudithook(_audit)  # an audit hook cannot be removed: it records only while _WATCHING


@pytest.mark.parametrize("name", CASES)
def test_run_reads_none_of_the_legacy_inputs_it_writes(name: str, tmp_path: Path) -> None:
    """Every legacy input of the run directory is written by the run and opened by nobody after."""
    case = parse_case_file(DEMO / f"{name}.txt")
    run_dir = tmp_path / "run"
    _OPENED.clear()
    _WATCHING[0] = True
    try:
        summary = run_case(DEMO / f"{name}.txt", run_dir, tmax=2.5 * case.run.dt, progress=False)
    finally:
        _WATCHING[0] = False
    assert summary.completed and summary.steps >= 2
    written = sorted(p.name for p in run_dir.iterdir() if INPUT_NAMES.fullmatch(p.name))
    assert {"INDAT", "IPART", "wavemaker", "gate", "Floating_Bodies.txt"} <= set(written)
    assert _legacy_reads(run_dir, _OPENED) == []
