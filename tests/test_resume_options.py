"""``--resume`` restores every run option that INDAT does not hold, and nothing else.

`pysph_driver.run.checkpoint.resumed_overrides` takes the `SolverConfig` fields that INDAT
does not set (`pysph_driver.solver.core.option_fields`, derived from the INDAT mapping) from
the checkpoint and the rest from INDAT, so that an edited INDAT is still detected. The
first test is parametrized over that derived list, so a field added to `SolverConfig`
later is covered without editing this file. The configurations go through a real
checkpoint file (its JSON), and are compared exactly: resuming must give the very
configuration of the run (any difference is refused by `start_solver`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.legacy import read_indat
from pysph_driver.run.checkpoint import (
    Checkpoint,
    LoopState,
    read_checkpoint,
    resumed_overrides,
    write_checkpoint,
)
from pysph_driver.solver.core import SolverConfig, option_fields
from pysph_driver.solver.numerics import MODERN
from pysph_driver.solver.shifting import SHIFTING_FIELDS

from .conftest import REPO

LEGACY = REPO / "tests" / "data" / "legacy_sphysics"
INDAT = read_indat(LEGACY / "case1_dambreak" / "INDAT")
OPTIONS = option_fields(INDAT)


def through_checkpoint(tmp_path: Path, config: SolverConfig) -> dict[str, object]:
    """``config`` as a resumed run reads it back from its checkpoint file."""
    cp = Checkpoint(
        np.zeros(1), np.zeros(1, dtype=np.int32), LoopState(), dataclasses.asdict(config), 0.0, 0, 1.0
    )
    path = write_checkpoint(tmp_path / "cp.npz", cp)
    return read_checkpoint(path).config


def resumed(config: dict[str, object], indat: object = INDAT) -> SolverConfig:
    """The configuration `resume_run` builds from a checkpoint's ``config`` and ``indat``."""
    return SolverConfig.from_indat(indat, **resumed_overrides(config, indat))  # type: ignore[arg-type]


def other_value(value: int | float) -> int | float:
    """A value of the same type that differs from ``value``."""
    return value + 1 if isinstance(value, int) else value * 1.5 + 0.125


def test_the_option_fields_are_those_indat_does_not_set() -> None:
    # a guard against a vacuous parametrization below: the known run options are in the list,
    # and no INDAT field is (it would hide an edited INDAT from the resume check)
    for name in (
        "i_compat",
        "i_sps",
        "i_budget",
        "i_density_diffusion",
        "i_pressure_gradient",
        *SHIFTING_FIELDS,
    ):
        assert name in OPTIONS
    for name in ("i_kernel", "i_algorithm", "dt", "h", "viscos_val", "i_density_filter", "i_riemann"):
        assert name not in OPTIONS
    every = {f.name for f in dataclasses.fields(SolverConfig)}
    assert set(OPTIONS) | set(SolverConfig.indat_values(INDAT)) == every


@pytest.mark.parametrize("name", OPTIONS)
def test_every_option_field_survives_a_resume(tmp_path: Path, name: str) -> None:
    base = SolverConfig.from_indat(INDAT)
    run = dataclasses.replace(base, **{name: other_value(getattr(base, name))})
    assert run != base
    assert resumed(through_checkpoint(tmp_path, run)) == run


def test_all_options_together_survive_a_resume(tmp_path: Path) -> None:
    base = SolverConfig.from_indat(INDAT)
    run = dataclasses.replace(base, **{name: other_value(getattr(base, name)) for name in OPTIONS})
    assert resumed(through_checkpoint(tmp_path, run)) == run


def test_a_checkpoint_without_an_option_gives_its_default(tmp_path: Path) -> None:
    config = through_checkpoint(tmp_path, SolverConfig.from_indat(INDAT, i_sps=1))
    del config["i_sps"]  # a checkpoint written before the field existed
    assert resumed(config).i_sps == 0


def test_the_modern_preset_and_its_overrides_of_indat_fields_survive_a_resume(tmp_path: Path) -> None:
    # a case file whose numerics differ from the preset's in every INDAT field it overrides
    indat = dataclasses.replace(INDAT, i_densityFilter=1, i_viscos=1, viscos_val=0.1, visc_wall=0.05)
    run = SolverConfig.from_indat(indat, **MODERN)
    overridden = [k for k in MODERN if k not in OPTIONS]  # INDAT fields the preset sets
    assert overridden and all(
        getattr(run, k) != getattr(SolverConfig.from_indat(indat), k) for k in overridden
    )
    config = through_checkpoint(tmp_path, run)
    assert resumed(config, indat) == run
    # an edit of INDAT in a field the preset overrides changes nothing the run uses ...
    edited = dataclasses.replace(indat, viscos_val=0.2, i_densityFilter=2, i_viscos=2, visc_wall=0.1)
    assert resumed(config, edited) == run
    # ... an edit of any other field is seen
    edited = dataclasses.replace(indat, dt=indat.dt * 2.0)
    assert resumed(config, edited) != run and resumed(config, edited).dt == 2.0 * run.dt


def test_an_edited_indat_field_is_not_taken_from_the_checkpoint(tmp_path: Path) -> None:
    run = SolverConfig.from_indat(INDAT, i_compat=1, i_shifting=2)
    config = through_checkpoint(tmp_path, run)
    for field, value in (("i_algorithm", 3 - INDAT.i_algorithm), ("i_viscos", 2), ("h", INDAT.h * 1.1)):
        again = resumed(config, dataclasses.replace(INDAT, **{field: value}))
        assert again != run and again.i_compat == 1 and again.i_shifting == 2


def test_a_riemann_case_resumes_with_its_own_density_filter_rule(tmp_path: Path) -> None:
    indat = read_indat(LEGACY / "case6_floating_riemann" / "INDAT")
    run = SolverConfig.from_indat(indat, i_compat=1)
    assert run.i_riemann > 0 and run.i_density_filter == 0
    assert resumed(through_checkpoint(tmp_path, run), indat) == run
