"""MPI slabs along x: rank 0 drives the run, the other ranks follow (docs/mpi.md).

``mpirun -np N sphdrive run CASE`` (or ``solve``) starts N copies of the command. Rank 0 runs
the command as usual; ranks 1..N-1 never run the driver: they serve the solver calls that
rank 0 broadcasts (`serve`). A solver made by `make_solver` under MPI is a
`DistributedSolver`: every rank builds the same replicated run from the same arguments, the
kernel then splits it into slabs along x (``sph_api::set_decomposition``, `sph_decomp`),
and each call that runs the kernel is made on every rank, in the same order. Before rank 0
reads fields (output, gauges, checkpoints) it gathers every particle from its owner
(``gather_state``), so the existing writers run unchanged on rank 0 only.

MPI is initialised by mpi4py (thread level "serialized": the kernel thread and the main thread
of rank 0 take turns); the kernel attaches to ``comm.py2f()``. Launched with more than one
rank but without an MPI kernel or mpi4py, the command stops with one error line.
"""

from __future__ import annotations

import signal
from collections.abc import Callable
from itertools import count
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import MissingDependencyError, SphdriveError
from .core import Solver
from .mpi_env import launched_rank, launched_ranks
from .native import _api, _call, _data

__all__ = [
    "DistributedSolver",
    "attach",
    "kernel_has_mpi",
    "launch",
    "launched_ranks",
    "make_solver",
    "mpi_library_version",
    "serve",
]

N_STATS = 15
STAT_NAMES = (
    "size",
    "rank",
    "owned",
    "ghosts",
    "halo_bytes",
    "halo_messages",
    "migrated_in",
    "list_rebuilds",
    "evaluations",
    "comm_seconds",
    "x_lo",
    "x_hi",
    "rebalances",
    "collectives",
    "collective_bytes",
)
"""The columns of `DistributedSolver.decomposition` (``sph_api::get_decomposition``)."""

_COMM: Any = None  # the communicator of this process's run (rank 0 of an MPI launch), else None
_KEYS = count(1)
_MODULES = {"api": _api, "data": _data}


def kernel_has_mpi() -> bool:
    """Whether the kernel was built with the meson option ``mpi``."""
    return int(_api.mpi_info()[0]) == 1


def mpi_library_version() -> str:
    """The kernel's MPI library version string ("none ..." without MPI)."""
    version = _api.mpi_info()[1]
    return (version.decode() if isinstance(version, bytes) else str(version)).strip()


def _world() -> Any:
    """MPI.COMM_WORLD when launched with more than one rank, else None; one error line otherwise."""
    n = launched_ranks()
    if n <= 1:
        return None
    if not kernel_has_mpi():
        raise MissingDependencyError(
            f"launched under MPI with {n} ranks, but this sphdrive kernel was built without MPI: "
            "rebuild it with -Csetup-args=-Dmpi=true (see .ci/run_mpi), or run without mpirun"
        )
    try:
        import mpi4py
    except ImportError:
        raise MissingDependencyError(
            f"launched under MPI with {n} ranks, but mpi4py is not installed: "
            "pip install --no-binary mpi4py mpi4py (built against the kernel's MPI)"
        ) from None
    mpi4py.rc.thread_level = "serialized"
    from mpi4py import MPI

    return MPI.COMM_WORLD


def launch(command: Callable[[], int]) -> int:
    """Run a CLI command, on rank 0 of an MPI launch (the others serve it); returns the exit status."""
    global _COMM
    try:
        comm = _world()
    except MissingDependencyError as exc:
        if launched_rank() != 0:
            return exc.exit_code  # rank 0 says it, once
        raise
    if comm is None or comm.Get_size() == 1:
        return command()
    if comm.Get_rank() != 0:
        return serve(comm)
    _COMM = comm
    try:
        return command()
    finally:
        comm.bcast(("quit",), root=0)
        _COMM = None


def make_solver(*args: Any, **kwargs: Any) -> Solver:
    """A `Solver`, or a `DistributedSolver` on rank 0 of an MPI launch (same arguments)."""
    if _COMM is None:
        return Solver(*args, **kwargs)
    return DistributedSolver(_COMM, *args, **kwargs)


def serve(comm: Any) -> int:
    """Ranks 1..N-1: make the solvers and calls that rank 0 broadcasts, until it says quit.

    An error of a call is rank 0's too (every rank runs the same call on the same replicated
    run, and the kernel agrees on its errors), so rank 0 reports it; here it is dropped.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):  # rank 0 handles the signals; the kernel agrees on a stop
        signal.signal(sig, signal.SIG_IGN)
    solvers: dict[int, Solver] = {}
    while True:
        message = comm.bcast(None, root=0)
        what = message[0]
        if what == "quit":
            return 0
        try:
            if what == "new":
                _, key, args, kwargs = message
                solvers[key] = Solver(*args, **kwargs)
                _decompose(solvers[key], comm)
            elif what == "kernel":  # a kernel routine of sph_api / sph_api_data on the run
                _, key, module, name, args = message
                _call(getattr(_MODULES[module], name), solvers[key]._handle, *args)
            elif what == "call":  # a Solver method
                _, key, name, args = message
                getattr(Solver, name)(solvers[key], *args)
            elif what == "gather":
                _call(_api.gather_state, solvers[message[1]]._handle)
            elif what == "stats":
                comm.gather(_stats(solvers[message[1]]), root=0)
        except SphdriveError:
            pass


def attach(solver: Solver, fcomm: int) -> None:
    """Decompose ``solver``'s run over the communicator with Fortran handle ``fcomm``.

    ``comm.py2f()`` of an mpi4py communicator (collective: every rank holds the same run), or
    -1 for one rank without MPI (the decomposed code path with no peer). Refused with a
    `SolverError` for the options that are not decomposed yet.
    """
    _call(_api.set_decomposition, solver._handle, int(fcomm))


def _decompose(solver: Solver, comm: Any) -> None:
    attach(solver, int(comm.py2f()))


def _stats(solver: Solver) -> list[float]:
    values = np.zeros(N_STATS)
    _call(_api.get_decomposition, solver._handle, N_STATS, values)
    return [float(v) for v in values]


class DistributedSolver(Solver):
    """Rank 0's side of a run decomposed over the ranks of ``comm`` (see the module docstring).

    Same interface as `Solver`: the calls that run the kernel are broadcast to the other
    ranks first; fields are read after gathering every particle on rank 0. Floating bodies,
    X-periodic domains, moving boundaries, Riemann SPH, KGC and the energy budget are
    refused by the kernel (one error line), as are `restore` and `neighbour_pairs` here.
    """

    def __init__(self, comm: Any, *args: Any, **kwargs: Any) -> None:
        self._comm = comm
        self._key = next(_KEYS)
        self._stale = True
        self._decomposed = False  # Solver.__init__'s own calls stay local (every rank makes them)
        comm.bcast(("new", self._key, args, kwargs), root=0)
        super().__init__(*args, **kwargs)
        _decompose(self, comm)
        self._decomposed = True

    def _kernel(self, module: str, name: str, *args: Any) -> Any:
        """Call the kernel routine ``name`` of sph_api ("api") or sph_api_data ("data") on every rank."""
        if self._decomposed:
            self._comm.bcast(("kernel", self._key, module, name, args), root=0)
        self._stale = True
        return _call(getattr(_MODULES[module], name), self._handle, *args)

    def _gather(self) -> None:
        if self._stale and self._decomposed:
            self._comm.bcast(("gather", self._key), root=0)
            _call(_api.gather_state, self._handle)
            self._stale = False

    # -- calls that run the kernel: on every rank -----------------------------------
    def advance(self, t_end: float, max_steps: int = 2**31 - 1) -> int:  # noqa: D102 - as Solver
        return int(self._kernel("api", "advance", float(t_end), int(max_steps)))

    def evaluate_rates(self) -> None:  # noqa: D102 - as Solver
        self._kernel("api", "evaluate_rates")

    def compute_vorticity(self) -> NDArray[np.float64]:  # noqa: D102 - as Solver
        self._kernel("api", "compute_vorticity")
        return self.field("vort")

    def place_boundaries_at(self, t: float) -> None:  # noqa: D102 - as Solver
        self._kernel("api", "place_boundaries_at", float(t))

    def density_filter(self) -> None:  # noqa: D102 - as Solver
        self._kernel("api", "density_filter")

    def apply_pending_filter(self) -> bool:  # noqa: D102 - as Solver
        return bool(self._kernel("api", "apply_pending_filter"))

    def set_restart_clock(self, time: float, itime: int, dt: float) -> None:  # noqa: D102 - as Solver
        self._kernel("data", "set_restart_clock", float(time), int(itime), float(dt))

    def set_field(self, name: str, values: ArrayLike) -> None:  # noqa: D102 - as Solver
        if self._decomposed:  # every rank sets the same values
            self._gather()
            self._comm.bcast(("call", self._key, "set_field", (name, values)), root=0)
            self._stale = True
        Solver.set_field(self, name, values)

    def restore(self, r: ArrayLike, iv: ArrayLike) -> None:  # noqa: D102 - as Solver
        raise SphdriveError("--resume is not supported under MPI yet: resume the run serially")

    def neighbour_pairs(self, max_pairs: int | None = None) -> Any:  # noqa: D102 - as Solver
        raise SphdriveError("neighbour_pairs is not available under MPI")

    # -- reads: on rank 0, after gathering ------------------------------------------
    def field(self, name: str) -> NDArray[Any]:  # noqa: D102 - as Solver
        self._gather()
        return super().field(name)

    def energy(self) -> NDArray[Any]:  # noqa: D102 - as Solver
        self._gather()
        return super().energy()

    def checkpoint(self) -> Any:  # noqa: D102 - as Solver
        self._gather()
        return super().checkpoint()

    def decomposition(self) -> dict[str, list[float]]:
        """Per-rank statistics of the decomposition (`STAT_NAMES`: one value per rank)."""
        self._comm.bcast(("stats", self._key), root=0)
        rows = self._comm.gather(_stats(self), root=0)
        return {name: [row[k] for row in rows] for k, name in enumerate(STAT_NAMES)}
