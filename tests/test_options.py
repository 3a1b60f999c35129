"""The Python option enumerations and constants against the Fortran kernel's tables.

And the version: written only in meson.build (pyproject.toml's is dynamic).

The Fortran codes are the ``integer, parameter`` tables of fortran/*.f90 (read from the
sources, which are part of the repository) and the error codes of ``sph_kinds`` (read through
the compiled API, against `pysph_driver.errors.FORTRAN_ERRORS`, the table that picks the
exception class of a kernel error by its code); the configuration component of each option
is looked up in the kernel's name table (``sph_fields::config_int_names``). Exact integer
equality: no tolerance applies.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pytest

import pysph_driver
from pysph_driver.constants import G
from pysph_driver.errors import FORTRAN_ERRORS, CapacityError, NumericalInstability, SolverError
from pysph_driver.options import (
    BoundaryCondition,
    DensityDiffusion,
    DensityFilter,
    EquationOfState,
    Integrator,
    Kernel,
    KernelCorrection,
    Option,
    PaddleType,
    ParticleKind,
    PressureGradient,
    Riemann,
    Shifting,
    SpsModel,
    Viscosity,
    label,
)
from pysph_driver.solver import core as library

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
    Shifting: ("shifting_", "i_shifting", {}),
    SpsModel: ("sps_", "i_sps", {}),
    DensityDiffusion: ("ddiff_", "i_density_diffusion", {}),
    PressureGradient: ("pgrad_", "i_pressure_gradient", {}),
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
    fortran = {
        name: int(getattr(kinds, f"get_err_{name}")()) for name in ("ok", "setup", "instability", "capacity")
    }
    assert fortran["ok"] == 0
    assert FORTRAN_ERRORS == {
        fortran["setup"]: SolverError,
        fortran["instability"]: NumericalInstability,
        fortran["capacity"]: CapacityError,
    }


def _raising(text: str) -> Callable[..., object]:
    def func(*args: object) -> object:
        raise RuntimeError(text)

    return func


@pytest.mark.parametrize(
    ("text", "cls", "code", "message"),
    [
        ("ierr=3: particle capacity exceeded", CapacityError, 3, "particle capacity exceeded"),
        (
            "ierr=1: numerical instability: not by its text",
            SolverError,
            1,
            "numerical instability: not by its text",
        ),
        ("ierr=2: no handle to read the time from", SolverError, 2, "no handle to read the time from"),
        ("ierr=7: a code without a class", SolverError, 7, "a code without a class"),
        ("an untagged f90wrap error", SolverError, 1, "an untagged f90wrap error"),
    ],
)
def test_the_exception_class_is_chosen_by_the_error_code(
    text: str, cls: type, code: int, message: str
) -> None:
    with pytest.raises(SolverError) as info:
        library._call(_raising(text))
    assert type(info.value) is cls and info.value.code == code and str(info.value) == message


def test_a_returned_error_code_is_not_dropped() -> None:
    with pytest.raises(CapacityError, match="^full$"):
        library._call(lambda: (5, 3, b"full   "))
    assert library._call(lambda: (5, 0, b"")) == 5


def test_a_kernel_error_arrives_with_its_code() -> None:
    handle = int(library._api.api_create())
    try:
        with pytest.raises(SolverError, match="^unknown integer configuration component code 999$") as info:
            library._call(library._data.set_config_int, handle, 999, 1)
        assert type(info.value) is SolverError and info.value.code == 1
    finally:
        library._api.api_destroy(handle)


def test_gravity_is_the_kernel_default() -> None:
    assert library.kernel_defaults()["g"] == G
    assert library.SolverConfig.g == G


def test_enum_members_compare_equal_to_their_codes_and_carry_labels() -> None:
    assert (
        Kernel.WENDLAND == 5 and 3 == PaddleType.TABLE and BoundaryCondition(1) is BoundaryCondition.REPULSIVE
    )
    assert Kernel.CUBIC.label == "cubic spline"
    assert label(Kernel, 4) == "4" and label(Riemann, 1) == "conservative (Vila)"


def test_the_version_is_written_once_in_meson_build() -> None:
    root = FORTRAN.parent
    meson = re.search(r"project\([^)]*?version:\s*'([^']+)'", (root / "meson.build").read_text(), re.DOTALL)
    assert meson is not None
    # the [project] table (up to the next table); tomllib would need Python 3.11
    project = (root / "pyproject.toml").read_text().split("[project]\n", 1)[1].split("\n[", 1)[0]
    assert re.search(r"^version\s*=", project, re.MULTILINE) is None
    assert re.search(r'^dynamic\s*=\s*\[[^]]*"version"', project, re.MULTILINE) is not None
    assert pysph_driver.__version__ == meson[1]
