"""Shared fixtures: paths to the reference data and a minimal solver set-up; the test tiers.

Every collected test gets the marker of its module's tier from ``tests/tiers.py``; a module
without one fails collection with the line to add there.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import SolverConfig
from tests.tiers import TIER_NAMES, TIERS, TierError, module_key, tier_of, untiered_message

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"  # copies of ../shared with their provenance (tests/data/README.md)
LEGACY = DATA / "legacy_sphysics"
VALIDATION_DATA = DATA / "validation_data"


def solver_config(**overrides: float) -> SolverConfig:
    """A dam-break-like configuration (dx = 0.01 m, Tait with coef 10, h_SWL 0.2 m)."""
    dx = overrides.pop("dx", 0.01)
    h_swl = overrides.pop("h_swl", 0.2)
    coef = overrides.pop("coef", 10.0)
    values = dict(
        i_kernel=5,
        i_algorithm=1,
        i_density_filter=0,
        ndt_filter=30,
        i_kernel_correction=0,
        i_viscos=1,
        viscos_val=0.1,
        i_eos=1,
        h_swl=h_swl,
        coef=coef,
        b_tait=coef**2 * 1000.0 * 9.81 * h_swl / 7.0,
        gamma=7.0,
        rho0=1000.0,
        eps=0.5,
        ibc=2,
        visc_wall=0.0,
        ndt_dbc=1,
        lattice=1,
        dx=dx,
        dz=dx,
        h=0.92 * np.sqrt(2.0) * dx,
        dt=1e-4,
        ivar_dt=1,
        cfl=0.2,
    )
    values.update(overrides)
    return SolverConfig(**values)


def fluid_particles(x: np.ndarray, z: np.ndarray, dx: float, nb: int = 0) -> ParticleSet:
    """Particles at rest with density rho0 and mass rho0 dx^2 (the first nb are boundaries)."""
    n = len(x)
    rho = np.full(n, 1000.0)
    return ParticleSet(
        np.asarray(x, float),
        np.asarray(z, float),
        np.zeros(n),
        np.zeros(n),
        rho,
        np.zeros(n),
        rho * dx * dx,
        nb=nb,
        nbf=nb,
    )


@pytest.fixture
def legacy_dir() -> Path:
    return LEGACY


def read_validation_csv(path: Path) -> np.ndarray:
    """A ``tests/data/validation_data`` table: '#' comment lines, one header line, then numbers."""
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


@pytest.fixture(params=["case1_dambreak", "case3_flap_beach"])
def case_dir(request: pytest.FixtureRequest) -> Path:
    """Each of the two reference SPHysics run directories."""
    return LEGACY / request.param


@pytest.hookimpl(tryfirst=True)  # before -k/-m deselect: every collected module needs a tier
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark every test with its module's tier (``tests/tiers.py``); stop on a module without one."""
    untiered: set[str] = set()
    for item in items:
        try:
            tier = tier_of(item.path)
        except TierError as err:
            if module_key(item.path) in TIERS:  # an entry with a wrong tier name
                raise pytest.UsageError(str(err)) from None
            untiered.add(module_key(item.path))
            continue
        own = {m.name for m in item.iter_markers() if m.name in TIER_NAMES} - {tier}
        if own:
            raise pytest.UsageError(
                f"{item.nodeid}: expected only the tier of tests/tiers.py ({tier}), found also {sorted(own)}"
            )
        item.add_marker(getattr(pytest.mark, tier))
    if untiered:
        raise pytest.UsageError(untiered_message(sorted(untiered)))
