"""The slab decomposition without MPI: one rank, the same bits; refusals; the launch guard.

`pysph_driver.solver.parallel.attach` with ``fcomm = -1`` runs the decomposed code path of the kernel
(sph_decomp: the halo refresh, the agreed staleness and lost count, the rebuild with the
serial binning and reorder, the owned-and-ghost binning on the same grid, the reductions of the
step and the agreed stability check) over one rank with no peer, in the default (serial)
build. Tolerance: none; the runs with MPI are checked by tests/mpi (.ci/run_mpi).
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from pysph_driver import cli
from pysph_driver.errors import SolverError
from pysph_driver.solver import parallel
from pysph_driver.solver.core import Solver

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent / "regression"))
from cases import CASES, build  # noqa: E402 - after the path

FIELDS = ("x", "z", "u", "w", "rho", "p", "dudt", "dwdt", "drhodt", "iflag")


def _run(name: str, steps: int, decomposed: bool) -> dict[str, np.ndarray]:
    config, particles, kwargs = build(CASES[name])
    solver = Solver(config, particles, **kwargs)
    if decomposed:
        parallel.attach(solver, -1)
    solver.step(steps)
    out = {f: solver.field(f) for f in FIELDS}
    out["scalars"] = np.array([solver.time, solver.itime, solver.nlost, *solver.dt_record])
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "steps"), [("dambreak", 200), ("sf2005_mini", 150), ("morris_dbc_kgc", 150)]
)
def test_one_rank_decomposition_gives_the_serial_bits(name: str, steps: int) -> None:
    plain = _run(name, steps, False)
    one = _run(name, steps, True)
    for key, value in plain.items():
        assert np.array_equal(value, one[key]), f"{name}: {key} differs"


def test_the_serial_kernel_refuses_an_mpi_communicator() -> None:
    config, particles, kwargs = build(CASES["dambreak"])
    solver = Solver(config, particles, **kwargs)
    if parallel.kernel_has_mpi():  # the MPI build attaches to Open MPI's COMM_WORLD (handle 0) instead
        return
    with pytest.raises(SolverError, match="built without MPI: rebuild with meson option -Dmpi=true"):
        parallel.attach(solver, 0)


def test_an_x_periodic_run_is_refused() -> None:
    config, particles, kwargs = build(CASES["periodic_channel"])
    solver = Solver(config, particles, **kwargs)
    with pytest.raises(SolverError, match="X-periodic domains are not decomposed yet; run serially"):
        parallel.attach(solver, -1)


@pytest.mark.parametrize(
    ("override", "what"),
    [({"i_shifting": 1}, "particle shifting"), ({"i_viscos": 3, "i_sps": 1}, "the dynamic SPS model")],
)
def test_options_with_their_own_pair_passes_are_refused(override: dict[str, int], what: str) -> None:
    """Shifting and the dynamic SPS model sum over neighbours outside the decomposed evaluation."""
    config, particles, kwargs = build(CASES["dambreak"])
    solver = Solver(dataclasses.replace(config, **override), particles, **kwargs)
    with pytest.raises(SolverError, match=f"{what} is not decomposed yet; run serially"):
        parallel.attach(solver, -1)


def test_mpirun_without_an_mpi_build_stops_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: object
) -> None:
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", "0")
    if parallel.kernel_has_mpi():
        return
    code = cli.main(["run", "inputs/dambreak.txt", "-o", str(tmp_path), "--tmax", "0.001"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0
    assert err == [
        "sphdrive: launched under MPI with 2 ranks, but this sphdrive kernel was built without MPI: "
        "rebuild it with -Csetup-args=-Dmpi=true (see .ci/run_mpi), or run without mpirun"
    ]


def test_the_other_ranks_exit_quietly_with_the_same_status(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", "1")
    if parallel.kernel_has_mpi():
        return
    assert parallel.launch(lambda: 0) != 0
    assert capsys.readouterr().err == ""
