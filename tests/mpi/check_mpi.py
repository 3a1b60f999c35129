"""MPI slabs against the serial run (run by .ci/run_mpi only, against build/mpi).

Not collected by the main suite (the file name does not start with ``test_``): it needs the MPI
kernel (meson option ``mpi``), mpi4py and ``mpirun``. Each test launches
``mpirun -np N [--oversubscribe]`` on the regression cases (`tests/mpi/run_case.py`) or on the
``sphdrive`` command line and compares with the serial run of the same build in this process
or a plain subprocess. N = 2 uses both cores of the CI machine; N = 3 (oversubscribed) gives
the middle rank two neighbours.

Tolerance: none. The decomposition keeps the serial slot order and cell grid on every rank,
so each particle sums its neighbours in the serial order, and every global reduction is exact
(sph_decomp): fields, time, step count, DT rows and ENERGY must be equal bit for bit, and the
legacy files byte for byte.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.solver import parallel

from ..conftest import REPO

RUN_CASE = Path(__file__).resolve().parent / "run_case.py"
SPHDRIVE = [sys.executable, "-m", "pysph_driver.cli"]
ENV = dict(
    os.environ,
    OMP_NUM_THREADS="1",
    OMPI_ALLOW_RUN_AS_ROOT="1",
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
    OMPI_MCA_btl_vader_single_copy_mechanism="none",  # single-copy fails in containers (open-mpi/ompi #4948)
    OMPI_MCA_mpi_yield_when_idle="1",  # a waiting rank yields the core (2 cores, loaded machine)
    OMPI_MCA_rmaps_base_oversubscribe="1",
)
TIMEOUT = 600  # s: a hang (a collective that some rank never reaches) fails instead of blocking CI

# (ranks, case, steps): every option family the kernel decomposes (the regression net's cases
# but the X-periodic ones, refused): PC/Verlet/symplectic/Beeman, DBC and repulsive walls,
# Shepard and MLS filters, KC and KGC, laminar+SPS, Morris and ideal-gas EoS, paddles and gate.
CASES = [
    (2, "dambreak", 300),
    (2, "sf2005_mini", 300),
    (2, "morris_dbc_kgc", 250),
    (2, "cubic_beeman_kc", 250),
    (3, "dambreak", 300),
    (3, "sloshing_repulsive", 250),
    (3, "gate", 300),
    (3, "ideal_gas", 80),
    (3, "beach_trapezoid", 250),
    (3, "gaussian_verlet", 250),
    (3, "bcc_dbc_period", 250),
    (3, "flap_beach", 250),
]


def mpirun(n: int, *args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    """``mpirun -np n`` of a command of this environment's Python."""
    return subprocess.run(
        ["mpirun", "-np", str(n), *args], cwd=cwd, env=ENV, capture_output=True, text=True, timeout=TIMEOUT
    )


def run_case(tmp_path: Path, ranks: int, name: str, *args: str) -> dict[str, np.ndarray]:
    """The results of run_case.py NAME under ``ranks`` ranks (1: no mpirun)."""
    out = tmp_path / f"{name}-{ranks}.npz"
    command = [sys.executable, str(RUN_CASE), name, str(out), *args]
    if ranks == 1:
        proc = subprocess.run(command, cwd=REPO, env=ENV, capture_output=True, text=True, timeout=TIMEOUT)
    else:
        proc = mpirun(ranks, *command)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with np.load(out) as data:
        return {k: data[k] for k in data.files}


def test_the_kernel_is_the_mpi_build() -> None:
    assert parallel.kernel_has_mpi()
    assert "Open MPI" in parallel.mpi_library_version() or "MPICH" in parallel.mpi_library_version()


@pytest.mark.slow
@pytest.mark.parametrize(("ranks", "name", "steps"), CASES)
def test_slabs_give_the_serial_bits(tmp_path: Path, ranks: int, name: str, steps: int) -> None:
    serial = run_case(tmp_path, 1, name, str(steps))
    slabs = run_case(tmp_path, ranks, name, str(steps))
    assert str(serial["error"]) == "" and str(slabs["error"]) == ""
    for key in ("x", "z", "u", "w", "rho", "p", "dudt", "dwdt", "drhodt", "iflag", "scalars", "energy"):
        assert np.array_equal(serial[key], slabs[key]), f"{name}, {ranks} ranks: {key} differs from serial"
    # The decomposition was real: every rank owned particles and held ghosts, and together they
    # own every active particle exactly once.
    assert list(slabs["stat_size"]) == [ranks] * ranks
    assert np.all(slabs["stat_owned"] > 0) and np.all(slabs["stat_ghosts"] > 0)
    assert slabs["stat_owned"].sum() == np.count_nonzero(slabs["iflag"])
    assert np.all(slabs["stat_halo_messages"] > 0)
    # Every rank takes part in every collective (the same count on each), and each list rebuild
    # all-gathers (id, x, z, iflag) of every particle: at least 32 B per particle and rebuild.
    assert len(set(slabs["stat_collectives"])) == 1 and slabs["stat_collectives"][0] > 0
    rebuild_bytes = 32 * slabs["iflag"].size * slabs["stat_list_rebuilds"]
    assert np.all(slabs["stat_collective_bytes"] >= rebuild_bytes)


@pytest.mark.slow
def test_the_cuts_follow_the_dam_break_front_and_stay_bit_identical(tmp_path: Path) -> None:
    # In 1000 steps the front runs along the floor: the slabs' counts drift apart by more than
    # 5 %, the cuts move to the new quantiles and the particles migrate. None of this changes
    # the sums: the results stay the serial bits.
    slabs = run_case(tmp_path, 3, "dambreak", "1000")
    serial = run_case(tmp_path, 1, "dambreak", "1000")
    assert np.all(slabs["stat_rebalances"] > 0) and slabs["stat_migrated_in"].sum() > 0
    for key in ("x", "z", "u", "w", "rho", "scalars", "energy"):
        assert np.array_equal(serial[key], slabs[key]), key
    owned = slabs["stat_owned"]
    assert owned.max() * len(owned) <= 1.05 * owned.sum() + len(owned)  # balanced at the last rebalance check


@pytest.mark.slow
def test_a_blow_up_is_agreed_by_every_rank(tmp_path: Path) -> None:
    # A density limit of 2 % trips in the dam break after ~80 steps: every rank leaves at the
    # same step with the owner's message (no hang: the launch has a timeout), as in serial.
    serial = run_case(tmp_path, 1, "dambreak", "300", "rho_max_ratio=1.02")
    slabs = run_case(tmp_path, 3, "dambreak", "300", "rho_max_ratio=1.02")
    assert str(serial["error"]).startswith("numerical instability: particle")
    assert str(slabs["error"]) == str(serial["error"])
    assert np.array_equal(serial["scalars"], slabs["scalars"])


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [2, 3])
def test_sphdrive_run_under_mpirun_writes_the_serial_files(tmp_path: Path, ranks: int) -> None:
    args = ["run", str(REPO / "inputs" / "dambreak.txt"), "--tmax", "0.03", "--out", "0.01", "-q"]
    serial = subprocess.run(
        [*SPHDRIVE, *args, "-o", str(tmp_path / "serial")],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert serial.returncode == 0, serial.stderr
    proc = mpirun(ranks, *SPHDRIVE, *args, "-o", str(tmp_path / "slabs"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    names = ["DT", "ENERGY", "EPART", "RESTART", "PART_0001", "PART_0002"]
    for name in names:
        one, many = (tmp_path / d / name for d in ("serial", "slabs"))
        assert one.read_bytes() == many.read_bytes(), f"{name} differs under {ranks} ranks"


@pytest.mark.slow
def test_an_option_not_decomposed_is_refused_on_one_line(tmp_path: Path) -> None:
    proc = mpirun(2, sys.executable, str(RUN_CASE), "periodic_channel", str(tmp_path / "p.npz"), "10")
    assert proc.returncode != 0
    lines = [line for line in proc.stderr.splitlines() if "X-periodic" in line]
    assert lines and "not decomposed yet" in lines[0]


@pytest.mark.slow
def test_the_flume_with_its_paddle_and_gauges_is_the_serial_run(tmp_path: Path) -> None:
    # SF2005 (piston paddle, repulsive walls, laminar+SPS, Shepard filter) for 0.02 s with its
    # in-situ gauges: the legacy files byte for byte, every NetCDF gauge variable bit for bit.
    import netCDF4

    args = ["run", str(REPO / "inputs" / "SF2005.txt"), "--tmax", "0.02", "--out", "0.01", "-q"]
    serial = subprocess.run(
        [*SPHDRIVE, *args, "-o", str(tmp_path / "serial")],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert serial.returncode == 0, serial.stderr
    proc = mpirun(2, *SPHDRIVE, *args, "-o", str(tmp_path / "slabs"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for name in ["DT", "ENERGY", "EPART", "RESTART", "PART_0001"]:
        assert (tmp_path / "serial" / name).read_bytes() == (tmp_path / "slabs" / name).read_bytes(), name
    for name in ["gauges.nc", "gauges_profiles.nc"]:
        with (
            netCDF4.Dataset(tmp_path / "serial" / name) as one,
            netCDF4.Dataset(tmp_path / "slabs" / name) as many,
        ):
            assert set(one.variables) == set(many.variables)
            for var in one.variables:
                assert np.array_equal(np.asarray(one[var][:]), np.asarray(many[var][:])), f"{name}: {var}"


@pytest.mark.slow
def test_hybrid_mpi_and_openmp_give_the_serial_bits(tmp_path: Path) -> None:
    # 2 ranks x 2 OpenMP threads (the MPI calls are outside the parallel regions) against
    # 1 rank x 1 thread: the pair loops are gather-only, so the threads change nothing either.
    serial = run_case(tmp_path, 1, "sf2005_mini", "300")
    out = tmp_path / "hybrid.npz"
    proc = subprocess.run(
        [
            "mpirun",
            "-np",
            "2",
            "--bind-to",
            "none",
            sys.executable,
            str(RUN_CASE),
            "sf2005_mini",
            str(out),
            "300",
        ],
        cwd=REPO,
        env=dict(ENV, OMP_NUM_THREADS="2"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with np.load(out) as hybrid:
        for key in ("x", "z", "u", "w", "rho", "p", "scalars", "energy"):
            assert np.array_equal(serial[key], hybrid[key]), key
