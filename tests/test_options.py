"""The Python option enumerations and constants against the Fortran kernel's tables.

The Fortran codes are the ``integer, parameter`` tables of fortran/*.f90 (read from the
sources, which are part of the repository) and the error codes of ``sph_kinds`` (read through
the compiled API); the configuration component of each option is looked up in the kernel's
name table (``sph_fields::config_int_names``). Exact integer equality: no tolerance applies.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pysph_driver import library
from pysph_driver.constants import G
from pysph_driver.errors import SolverError
from pysph_driver.options import (
    BoundaryCondition,
    DensityFilter,
    EquationOfState,
    Integrator,
    Kernel,
    KernelCorrection,
    Option,
    PaddleType,
    ParticleKind,
    Riemann,
    Viscosity,
    label,
)

FORTRAN = Path(__file__).resolve().parents[1] / "fortran"

# enumeration -> (Fortran parameter prefix, sph_config component, Fortran name of each member)
TWINS: dict[type[Option], tuple[str, str | None, dict[str, str]]] = {
    Kernel: ("kernel_", "i_kernel", {}),
    Integrator: ("algo_", "i_algorithm", {}),
    DensityFilter: ("filter_", "i_density_filter", {}),
    KernelCorrection: ("kc_", "i_kernel_correction", {"KERNEL": "shepard"}),
    Viscosity: ("visc_", "i_viscos", {}),
    EquationOfState: ("eos_", "i_eos", {}),
    BoundaryCondition: ("bc_", "ibc", {}),
    Riemann: ("riemann_", "i_riemann", {"NON_CONSERVATIVE": "nonconservative"}),
    PaddleType: ("paddle_", None, {}),
    ParticleKind: ("kind_", None, {}),
}


def fortran_parameters() -> dict[str, int]:
    """Every ``integer, parameter, public :: name = value`` of the kernel's sources."""
    pattern = re.compile(r"^\s*integer, parameter, public :: (\w+) = (-?\d+)\b", re.MULTILINE | re.IGNORECASE)
    out: dict[str, int] = {}
    for path in sorted(FORTRAN.glob("*.f90")):
        for name, value in pattern.findall(path.read_text()):
            out[name.lower()] = int(value)
    return out


@pytest.mark.parametrize("option", list(TWINS), ids=lambda o: o.__name__)
def test_every_option_code_has_its_fortran_twin(option: type[Option]) -> None:
    prefix, _, names = TWINS[option]
    fortran = {k[len(prefix) :]: v for k, v in fortran_parameters().items() if k.startswith(prefix)}
    python = {names.get(m.name, m.name.lower()): int(m) for m in option}
    assert python == fortran


@pytest.mark.parametrize("option", [o for o, t in TWINS.items() if t[1]], ids=lambda o: o.__name__)
def test_every_option_is_a_fortran_configuration_component(option: type[Option]) -> None:
    assert TWINS[option][1] in library._CONFIG_INT


def test_the_fortran_default_of_each_option_is_a_member() -> None:
    defaults = library.kernel_defaults()
    for option, (_, component, _) in TWINS.items():
        if component is not None:
            assert defaults[component] in {int(m) for m in option}, component


def test_error_codes_match_sph_kinds() -> None:
    kinds = library._wrap.sph_kinds
    assert {
        name: int(getattr(kinds, f"get_err_{name}")()) for name in ("ok", "setup", "instability", "capacity")
    } == {
        "ok": 0,
        "setup": SolverError("x").code,
        "instability": 2,
        "capacity": 3,
    }


def test_gravity_is_the_kernel_default() -> None:
    assert library.kernel_defaults()["g"] == G
    assert library.SolverConfig.g == G


def test_enum_members_compare_equal_to_their_codes_and_carry_labels() -> None:
    assert (
        Kernel.WENDLAND == 5 and 3 == PaddleType.TABLE and BoundaryCondition(1) is BoundaryCondition.REPULSIVE
    )
    assert Kernel.CUBIC.label == "cubic spline"
    assert label(Kernel, 4) == "4" and label(Riemann, 1) == "conservative (Vila)"
