"""``--numerics modern`` on ``sphdrive run`` and ``sphdrive solve``, and its record in run.json."""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import pytest

from pysph_driver.errors import SphdriveWarning
from pysph_driver.solver.core import SolverConfig
from pysph_driver.solver.numerics import MODERN, apply_preset
from tests.helpers.cli import run_cli

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"


def numerics_of(run_dir: Path) -> tuple[str, dict]:
    record = json.loads((run_dir / "run.json").read_text())
    return record["numerics_preset"], record["numerics"]


@pytest.mark.slow
def test_run_and_solve_with_the_modern_preset_record_every_field(tmp_path: Path) -> None:
    out = tmp_path / "db"
    res = run_cli("run", str(DAMBREAK), "-o", str(out), "--tmax", "0.01", "--numerics", "modern", "-q")
    assert res.returncode == 0, res.stderr
    assert "--numerics modern is experimental" in res.stderr  # the measured caveat, every time
    preset, numerics = numerics_of(out)
    assert preset == "modern"
    assert set(numerics) == {f.name for f in dataclasses.fields(SolverConfig)}
    assert all(numerics[k] == v for k, v in MODERN.items())
    res = run_cli("run", "--resume", str(out), "--tmax", "0.02", "-q")  # the checkpoint keeps the preset
    assert res.returncode == 0, res.stderr
    assert numerics_of(out)[0] == "modern"
    case_dir = tmp_path / "case"
    assert run_cli("generate", str(DAMBREAK), "-o", str(case_dir)).returncode == 0
    res = run_cli("solve", str(case_dir), "--tmax", "0.01", "-q", "--numerics", "modern")
    assert res.returncode == 0, res.stderr
    assert numerics_of(case_dir)[0] == "modern"
    res = run_cli("solve", str(case_dir), "--tmax", "0.01", "-q", "--overwrite")
    assert res.returncode == 0, res.stderr
    preset, numerics = numerics_of(case_dir)
    assert (
        preset == "sphysics" and numerics["i_density_diffusion"] == 0 and numerics["i_pressure_gradient"] == 0
    )


@pytest.mark.slow
def test_modern_with_the_compatibility_mode_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "db"
    res = run_cli(
        "run", str(DAMBREAK), "-o", str(out), "--numerics", "modern", "--sphysics-compat", "--tmax", "0.01"
    )
    assert res.returncode != 0
    assert res.stderr.strip().endswith("--numerics modern cannot be combined with --sphysics-compat")
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert not out.exists()  # refused before anything is written


def test_apply_preset_adds_the_fields() -> None:
    overrides: dict[str, object] = {"i_compat": 0}
    with pytest.warns(SphdriveWarning, match="experimental: its corrected pressure gradient"):
        apply_preset(overrides, "modern")
    assert overrides == {"i_compat": 0, **MODERN}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the legacy scheme has no caveat
        apply_preset(overrides := {}, "sphysics")
    assert overrides == {}
