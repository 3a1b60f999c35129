"""A run restored from a checkpoint continues bit for bit as the uninterrupted run.

`Solver.checkpoint` packs the whole run state (sph_checkpoint: every array that
carries information between steps, the integrator histories, the neighbour list in
its build order); `Solver.restore` puts it into a fresh solver built from the same
inputs. For every case of the regression net (every option value of the solver),
a run checkpointed half-way and continued in a new instance must give exactly the
same particles, step count, time and time-step record as the run that never stopped.
"""

from __future__ import annotations

import numpy as np
import pytest
from cases import CASES, _initial_state, build, field

from pysph_driver.errors import SolverError
from pysph_driver.solver.core import Solver

pytestmark = pytest.mark.regression


def _state(solver: Solver, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    out = {name: field(solver, name) for name in names}
    out["scalars"] = np.array([solver.time, solver.itime, solver.nlost, *solver.dt_record, solver.dt])
    out["energy"] = np.asarray(solver.energy())
    return out


@pytest.mark.parametrize("name", sorted(CASES))
def test_restored_run_continues_bit_identically(name: str) -> None:
    case = CASES[name]
    config, particles, kwargs = build(case)
    initial = _initial_state(case, particles, 0.0, np.arange(particles.np))
    total = sum(case.steps)
    first = max(total // 2, 1)

    uninterrupted = Solver(config, initial, **kwargs)
    uninterrupted.step(first)
    buffers = uninterrupted.checkpoint()
    uninterrupted.step(total - first)
    if case.advance_to is not None:
        uninterrupted.advance(case.advance_to)

    resumed = Solver(config, initial, **kwargs)
    resumed.restore(*buffers)
    assert resumed.itime == first
    resumed.step(total - first)
    if case.advance_to is not None:
        resumed.advance(case.advance_to)

    a, b = _state(uninterrupted, case.fields), _state(resumed, case.fields)
    for key in a:
        assert np.array_equal(a[key], b[key]), f"{name}: {key} differs after the restore"


def test_restore_refuses_another_run() -> None:
    by_size = sorted(CASES, key=lambda n: build(CASES[n])[1].np)
    small, large = build(CASES[by_size[0]]), build(CASES[by_size[-1]])
    solver = Solver(small[0], small[1], **small[2])
    r, iv = solver.checkpoint()
    with pytest.raises(SolverError, match="version"):
        bad = iv.copy()
        bad[0] += 1
        solver.restore(r, bad)
    with pytest.raises(SolverError, match="do not match"):
        solver.restore(r[:-1], iv)
    assert small[1].np != large[1].np
    with pytest.raises(SolverError, match="particle counts"):
        Solver(large[0], large[1], **large[2]).restore(r, iv)
