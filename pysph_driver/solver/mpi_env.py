"""What an MPI launcher says in the environment (no import of MPI or of the kernel).

`pysph_driver.cli` asks `launched_ranks` before every command, so that only a launch with
more than one rank imports `pysph_driver.solver.parallel` (mpi4py and the kernel).
"""

from __future__ import annotations

import os

__all__ = ["RANK_VARIABLES", "SIZE_VARIABLES", "launched_rank", "launched_ranks"]

SIZE_VARIABLES = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE")
"""Environment variables in which the MPI launchers (Open MPI, MPICH/Hydra) give the rank count."""
RANK_VARIABLES = ("OMPI_COMM_WORLD_RANK", "PMI_RANK")
"""... and this process's rank."""


def _first_int(names: tuple[str, ...], default: int) -> int:
    for name in names:
        value = os.environ.get(name, "")
        if value.isdigit():
            return int(value)
    return default


def launched_ranks() -> int:
    """The rank count the MPI launcher announces (1 without a launcher)."""
    return _first_int(SIZE_VARIABLES, 1)


def launched_rank() -> int:
    """This process's rank as the launcher announces it (0 without a launcher)."""
    return _first_int(RANK_VARIABLES, 0)
