"""Run a regression case under MPI and save the results by particle id (not a test module).

``mpirun -np N python tests/mpi/run_case.py NAME OUT.npz STEPS... [name=value ...]``: rank 0
runs the case of ``tests/regression/cases.py`` through `pysph_driver.solver.parallel` (a
`DistributedSolver`; the other ranks serve it), with the configuration overrides given as
name=value, takes ``solver.step(n)`` for each n of STEPS, calls the case's ``finish``
methods (``density_filter``, ``evaluate_rates``) and writes the fields of `FIELDS` in the
original particle order, the run's scalars, the error message of a failed run
(``error``) and the per-rank decomposition statistics into OUT.npz. Run without mpirun it
makes the plain serial run.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "regression"))

from cases import CASES, build  # noqa: E402 - after the path

from pysph_driver.errors import SphdriveError  # noqa: E402
from pysph_driver.solver import parallel  # noqa: E402

FIELDS = ("x", "z", "u", "w", "rho", "p", "dudt", "dwdt", "drhodt", "iflag")


def main(argv: list[str]) -> int:
    name, out = argv[0], Path(argv[1])
    steps = [int(a) for a in argv[2:] if "=" not in a]
    overrides = dict(a.split("=", 1) for a in argv[2:] if "=" in a)

    def command() -> int:
        config, particles, kwargs = build(CASES[name])
        config = replace(config, **{k: type(getattr(config, k))(float(v)) for k, v in overrides.items()})
        solver = parallel.make_solver(config, particles, **kwargs)
        error = ""
        try:
            for n in steps:
                solver.step(n)
            for method in CASES[name].finish:  # e.g. density_filter(), evaluate_rates()
                getattr(solver, method)()
        except SphdriveError as exc:
            error = str(exc)
        result = {f: solver.field(f) for f in FIELDS}
        result["error"] = np.array(error)
        result["scalars"] = np.array([solver.time, solver.itime, solver.nlost, *solver.dt_record])
        result["energy"] = solver.energy()
        if isinstance(solver, parallel.DistributedSolver):
            stats = solver.decomposition()
            for key, values in stats.items():
                result[f"stat_{key}"] = np.array(values)
        np.savez(out, **result)
        return 0

    return parallel.launch(command)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
