"""Kernel regression: the installed kernel reproduces committed reference outputs to round-off.

Every case of ``cases.CASES`` (an SPHysics case file in ``cases/`` plus overrides and a step
count) is generated and run with the ``pysph_driver`` of the test environment, and its final
state is compared with ``reference/<name>.npz``, written by ``regenerate.py`` with the
pre-rewrite kernel (commit c983bba; see ``reference/PROVENANCE.json``). The references are
committed, so the check needs no ``../shared``.

Tolerance rule
--------------
``itime``, ``nlost`` and ``np`` must match exactly. A float result may deviate from the
reference by at most

    tol = max(100 * roundoff, 1e-12 * scale),

where ``scale`` is the largest |value| of the reference field (for positions: about the domain
size; per component for the ``dt_record`` and ``energy`` vectors) and ``roundoff`` is the
field's round-off level, measured when the reference was made: the largest deviation, after
the same steps, of two reruns of the old kernel whose arithmetic differs only at the last
bits (initial fluid positions times 1 + 1e-15; the fluid particles shuffled, which changes
the summation order of every neighbour sum). The time, the time steps and the time column of
``energy`` also get 1e-9 relative (the variable time step follows maxima).

Why: a rewrite that changes the order of the floating-point operations (cell order, pair
order, threads, fused operations, algebraically equivalent formulas) moves the results by
about the measured round-off level (1e-16 to 1e-12 of the field's scale here); 100 times that
leaves room for the growth of such differences over the steps, and a change of physics (a
coefficient, a missing term, a differently lagged update) moves them by far more: a 1e-6
relative change of the XSPH epsilon fails ``dambreak`` by three to four orders of magnitude in
the positions, velocities, densities and rates. The 1e-12 floor covers the fields whose
measured round-off happens to be zero or tiny.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from cases import CASES, REFERENCE_DIR, RegressionCase, case_digest, options, run, tolerance
from numpy.typing import NDArray

pytestmark = pytest.mark.regression

INTEGERS = ("itime", "nlost", "np")
META = ("case_digest", "config_json")
REGENERATE = (
    "cd /tmp && OMP_NUM_THREADS=1 <python with the kernel to freeze> "
    "<repo>/tests/regression/regenerate.py NAME --commit SHA"
)


def load_reference(case: RegressionCase) -> dict[str, NDArray[Any]]:
    """The stored results of a case (fails with a hint when the file is missing)."""
    if not case.reference_file.exists():
        pytest.fail(f"{case.name}: no reference {case.reference_file}; create it with: {REGENERATE}")
    with np.load(case.reference_file, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _where(name: str, index: int, ref: NDArray[Any]) -> str:
    if name in ("dt_record", "energy"):
        return f"component {index}"
    return "" if ref.ndim == 0 else f"particle {index + 1} (1-based)"


def compare(case: RegressionCase, ref: dict[str, NDArray[Any]], got: dict[str, NDArray[Any]]) -> list[str]:
    """Every difference beyond tolerance between a run and its reference, as readable lines."""
    problems = []
    for name in INTEGERS:
        if int(got[name]) != int(ref[name]):
            problems.append(f"{name}: {int(got[name])}, reference {int(ref[name])} (must match exactly)")
    if int(got["np"]) != int(ref["np"]):
        return problems
    stored = [k for k in ref if not k.startswith("roundoff__") and k not in INTEGERS + META]
    for name in sorted(set(got) - set(stored) - set(INTEGERS)):
        problems.append(f"{name}: compared by the registry but not in the reference (regenerate the case)")
    for name in stored:
        r = np.asarray(ref[name], dtype=np.float64)
        if name not in got:
            problems.append(f"{name}: in the reference but not produced by the run")
            continue
        g = np.asarray(got[name], dtype=np.float64)
        if g.shape != r.shape:
            problems.append(f"{name}: shape {g.shape}, reference {r.shape}")
            continue
        tol = np.broadcast_to(tolerance(name, r, ref[f"roundoff__{name}"]), r.shape)
        dev = np.abs(g - r)
        bad = ~(dev <= tol)  # also catches NaN
        if np.any(bad):
            excess = np.where(bad, np.nan_to_num(dev, nan=np.inf) - tol, -np.inf)
            k = int(np.argmax(excess)) if r.ndim else 0
            at = _where(name, k, r)
            ro = np.broadcast_to(ref[f"roundoff__{name}"], r.shape).ravel()[k]
            problems.append(
                f"{name}: max deviation {dev.ravel()[k]:.3e} > tolerance {tol.ravel()[k]:.3e} "
                f"({int(bad.sum())} of {bad.size} values out){', at ' + at if at else ''}: "
                f"got {g.ravel()[k]:.17g}, reference {r.ravel()[k]:.17g}, round-off level {ro:.2e}"
            )
    return problems


@pytest.mark.parametrize("name", list(CASES))
def test_kernel_reproduces_reference(name: str) -> None:
    case = CASES[name]
    ref = load_reference(case)
    got = run(case)
    problems = compare(case, ref, got)
    if problems:
        note = ""
        if str(ref["case_digest"]) != case_digest(case):
            note = (
                "\nnote: the case file or registry entry changed since the reference was made "
                "(case digest differs); regenerate it if that change is intended."
            )
        pytest.fail(
            f"regression case {name!r} ({case.covers}) differs from {case.reference_file.name} "
            f"after {int(ref['itime'])} steps:\n  "
            + "\n  ".join(problems)
            + note
            + f"\nIf the change of physics is intended, regenerate: {REGENERATE}",
            pytrace=False,
        )


def test_references_are_committed_for_every_case_and_nothing_else() -> None:
    # One reference per registry entry; a stale npz of a removed case is an error too.
    stored = {p.stem for p in REFERENCE_DIR.glob("*.npz")}
    missing, stale = sorted(set(CASES) - stored), sorted(stored - set(CASES))
    assert not missing and not stale, f"missing: {missing}, stale: {stale}"
    for case in CASES.values():
        assert case.case_file.exists(), case.case_file


REQUIRED = {
    *(f"i_kernel={k}" for k in (1, 2, 3, 5)),
    *(f"i_algorithm={k}" for k in (1, 2, 3, 4)),
    *(f"i_density_filter={k}" for k in (0, 1, 2)),
    *(f"i_kernel_correction={k}" for k in (0, 1, 2)),
    *(f"i_viscos={k}" for k in (1, 2, 3)),
    *(f"i_eos={k}" for k in (1, 2, 3)),
    "ibc=1",
    "ibc=2",
    "ndt_dbc>1",
    "lattice=1",
    "lattice=2",
    "i_periodic_x=0",
    "i_periodic_x=1",
    "ivar_dt=0",
    "ivar_dt=1",
    "geometry=BOX",
    "geometry=BEACH",
    "paddle=piston",
    "paddle=piston-multi",
    "paddle=flap",
    "paddle=table",
    "gate",
    "obstacle",
    "trapezoid",
    "wall",
    "initial-velocity",
    "vorticity",
    "advance",
    "several-step-calls",
    "finish=density_filter",
    "finish=evaluate_rates",
}
"""Every option value the solver supports appears in at least one case."""


def test_every_option_value_is_covered() -> None:
    covered = set().union(*(options(c) for c in CASES.values()))
    assert REQUIRED <= covered, f"not covered by any case: {sorted(REQUIRED - covered)}"
