"""Particle shifting as a run option: the configuration of ``--shifting``.

The kernel's shifting (``fortran/sph_shift.f90``, `pysph_driver.options.Shifting`) moves the
fluid particles after every step by the Fickian shift of Lind et al. (2012) with the diffusion
coefficient of Skillen et al. (2013), removes its normal component near a free surface, caps it
and corrects density and velocity for the displacement (the ALE terms of Sun et al. 2019). It is
off by default; ``sphdrive run/solve --shifting`` (``shifting=True`` of `run_case` and
`solve_directory`) switches it on with the coefficients of `SolverConfig`'s defaults.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..options import Shifting

if TYPE_CHECKING:
    from .core import Solver

__all__ = ["BAND", "BULK", "ISOLATED", "SHIFTING_FIELDS", "shift_once", "shifting_overrides"]

#: The particle classes of `shift_once` (``sph_shift::shift_work%flag``).
BULK, ISOLATED, BAND = 0, 2, 3

#: The `SolverConfig` fields of particle shifting (carried over by ``--resume``).
SHIFTING_FIELDS: tuple[str, ...] = ("i_shifting", "shift_a", "shift_r", "shift_n", "shift_max", "shift_fs")


def shifting_overrides(shifting: bool) -> dict[str, int]:
    """The configuration overrides of a run with (``True``) or without particle shifting."""
    return {"i_shifting": int(Shifting.ALE if shifting else Shifting.OFF)}


def shift_once(solver: Solver, dt: float) -> NDArray[np.int32]:
    """Apply one shifting pass for a step of length ``dt`` [s] to ``solver``'s current state.

    The pass of the time step (``sph_step::shift_step``), outside it: for tests and studies of
    the shift alone. The solver's configuration must have shifting on (``i_shifting`` 1 or 2).

    Returns
    -------
    numpy.ndarray
        The class of every particle (original order): `BULK` (full shift), `BAND` (a free-surface
        or near-surface particle: normal component removed), `ISOLATED` (not shifted); boundary
        particles are `BULK` and never move.
    """
    from .native import _call, _data

    flags = np.zeros(solver.np, dtype=np.int32)
    _call(_data.shift_once, solver._handle, float(dt), solver.np, flags)
    return flags
