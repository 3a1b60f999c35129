"""The tier of every test module: the one table that ``tests/conftest.py`` marks the tests from.

Every test is in exactly one tier, given by its module here (``tests/test_suite_rules.py`` checks
that each module on disk has an entry and each collected test exactly one tier marker; a
module missing from the table fails collection with the line to add):

- ``unit``: one component against hand-computed or exact answers (parsers, kernels, the
  equation of state, neighbour search, gauges and analysis on synthetic data, errors, the
  estimate, input checks, the fuzzer); no run of more than a few steps.
- ``physics``: solver runs judged against a physical answer (analytic, experimental or a
  conservation law): boundaries, integrators, options, floating bodies, motion, dam break.
- ``io``: files and the command line: legacy readers and writers, the generator against the
  original's files, NetCDF, convert, plots, the CLI and its exit codes, output safety,
  resume and restarts, signals, the README.
- ``regression``: agreement with frozen references: ``tests/regression`` (the pre-rewrite
  kernel) and the side-by-side runs against the original SPHysics outputs.

Orthogonal to the tiers, ``@pytest.mark.slow`` (set on the test itself) marks the tests that
take seconds each: 2.5 s or more in ``--durations`` (setup included) of a full run on the
shared 2-core VM. ``python -m pytest -m "not slow"`` is the fast loop; the default run (CI)
runs everything.
"""

from __future__ import annotations

from pathlib import Path

TIER_NAMES = ("unit", "physics", "io", "regression")

TESTS_DIR = Path(__file__).resolve().parent

# key: the module's path below tests/, without ".py"
TIERS: dict[str, str] = {
    # unit
    "test_analysis": "unit",
    "test_reflection": "unit",
    "test_api": "unit",
    "test_mpi_cost_model": "unit",
    "test_public_api": "unit",
    "test_casefile": "unit",
    "test_divide": "unit",
    "test_eos": "unit",
    "test_errors": "unit",
    "test_options": "unit",
    "test_estimate": "unit",
    "test_fuzz": "unit",
    "test_fuzz_findings": "unit",
    "test_gauges": "unit",
    "test_input_checks": "unit",
    "test_kernel": "unit",
    "test_suite_rules": "unit",
    "test_sweep_spec": "unit",
    # physics
    "test_boundaries": "physics",
    "test_conservation": "physics",
    "test_dambreak": "physics",
    "test_floating_friction": "physics",
    "test_floating_tank": "physics",
    "test_floating_bcc_wall": "physics",
    "test_hydrostatic": "physics",
    "test_integrators": "physics",
    "test_motion": "physics",
    "test_physics_options": "physics",
    "test_poiseuille": "physics",
    "test_riemann": "physics",
    "test_shifting": "physics",
    "test_standing_wave": "physics",
    "test_wedge": "physics",
    "test_modern_scheme": "physics",
    "test_modern_standing_wave": "physics",
    # io
    "test_case_dir": "io",
    "test_shifting_run": "io",
    "test_cli": "io",
    "test_convert": "io",
    "test_detail": "io",
    "test_exit_codes": "io",
    "test_external_geometry": "io",
    "test_fortran_format": "io",
    "test_generator": "io",
    "test_generator_antifer": "unit",
    "test_generator_beach": "io",
    "test_solitary_wave": "io",
    "test_solitary_wave_physics": "physics",
    "test_legacy_io": "io",
    "test_legacy_objects": "io",
    "test_legacy_restart": "io",
    "test_legacy_restart_bodies": "io",
    "test_netcdf": "io",
    "test_numerics_preset": "io",
    "test_output_safety": "io",
    "test_plots": "io",
    "test_readme": "io",
    "test_sweep": "io",
    "test_sweep_dask": "io",
    "test_sweep_orphans": "io",
    "test_spec_citations": "unit",
    "checked/check_fpe_traps": "unit",  # run by .ci/run_checked only
    "mpi/check_mpi": "regression",  # run by .ci/run_mpi only
    "test_parallel": "regression",
    "test_controls": "io",
    "test_energy_budget": "physics",
    "test_sps_dynamic": "physics",
    "test_sps_cli": "io",
    "test_gauge_files": "io",
    "test_plot_properties": "io",
    "test_repulsive_wall": "physics",
    "test_start_up": "physics",
    "test_vtk": "io",
    "test_run_setup": "io",
    "test_resume": "io",
    "test_resume_options": "io",
    "test_refusal_lines": "io",
    "test_signals": "io",
    # regression
    "test_case6_side_by_side": "regression",
    "test_floating_side_by_side": "regression",
    "test_generator_side_by_side": "regression",
    "test_side_by_side": "regression",
    "regression/test_checkpoint": "regression",
    "regression/test_regression": "regression",
    "regression/test_threads": "regression",
}


class TierError(Exception):
    """A test module without a tier, or with a tier that is not one of `TIER_NAMES`."""


def module_key(path: Path) -> str:
    """The `TIERS` key of a test module: its path below ``tests/``, POSIX, without ``.py``."""
    return Path(path).resolve().relative_to(TESTS_DIR).with_suffix("").as_posix()


def untiered_message(keys: list[str]) -> str:
    """What to add to `TIERS` for test modules that have no entry."""
    lines = [f'    "{key}": "<{"|".join(TIER_NAMES)}>",' for key in sorted(keys)]
    files = ", ".join(f"tests/{key}.py" for key in sorted(keys))
    return (
        f"{files}: no test tier. Add to TIERS in tests/tiers.py (choose one tier, see its docstring):\n"
        + "\n".join(lines)
    )


def tier_of(path: Path) -> str:
    """The tier of the test module at ``path``; `TierError` with the line to add if it has none."""
    key = module_key(path)
    tier = TIERS.get(key)
    if tier is None:
        raise TierError(untiered_message([key]))
    if tier not in TIER_NAMES:
        raise TierError(f'tests/tiers.py: expected a tier of {TIER_NAMES} for "{key}", found "{tier}"')
    return tier
