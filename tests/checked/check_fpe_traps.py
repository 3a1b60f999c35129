"""The checked build traps floating-point errors (run by .ci/run_checked only, against build/checked).

Not collected by the main suite (the file name does not start with ``test_``): the release
kernel has no traps, and a division by zero there gives inf, as it should for speed.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap

from pysph_driver import _sph

from ..conftest import REPO

PROGRAM = textwrap.dedent(
    """
    import numpy as np
    from pysph_driver.solver.core import Solver
    from tests.conftest import fluid_particles, solver_config
    s = Solver(solver_config(), fluid_particles(np.array([0.0, 0.01, 0.02]), np.zeros(3), 0.01))
    s.step(1)
    print("a clean step")
    rho = s.field("rho")
    rho[1] = {rho}
    s.set_field("rho", rho)
    s.step(1)
    print("stepped with rho =", {rho})
    """
)


def _run(rho: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-u", "-c", PROGRAM.format(rho=rho)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
        env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"},
    )


def test_this_is_the_checked_kernel() -> None:
    assert "build/checked" in _sph.__file__


def test_a_division_by_zero_in_the_kernel_stops_with_sigfpe() -> None:
    # rho = 0 for one particle: the pressure term p / rho**2 divides by zero in the first pair sum.
    done = _run("0.0")
    assert "a clean step" in done.stdout, done.stderr  # the traps do not fire on a sound state
    assert done.returncode == -signal.SIGFPE, (done.returncode, done.stdout, done.stderr[-2000:])


def test_a_sound_state_steps_without_a_trap() -> None:
    done = _run("1000.0")
    assert done.returncode == 0 and "stepped with rho = 1000.0" in done.stdout, done.stderr[-2000:]
