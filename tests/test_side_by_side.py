"""Side by side with the original SPHysics 2-D v2.2 outputs (issue 4 item 10).

``sphdrive solve`` runs the reference case directories (INDAT, IPART, NORMALS.init,
wavemaker, ... as written by the original SPHYSICSgen2D) and must reproduce the
reference PART_0001/PART_0002: the same particle count, an RMS fluid-particle position
difference below 0.05 dx, and ENERGY rows within 1 %. The original runs in single
precision, so bitwise equality is not expected.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.legacy import read_dt, read_energy, read_indat, read_particle_file
from pysph_driver.run.runner import solve_directory

INPUTS = (
    "INDAT",
    "IPART",
    "NORMALS.init",
    "wavemaker",
    "gate",
    "Floating_Bodies.txt",
    "Tsunami_Landslide.txt",
    "Benchmark_4_run30.txt",
    "FocusWavePaddle.dat",
)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["case1_dambreak", "case3_flap_beach", "case4_wedge"])
def test_reproduces_reference_part_files(name: str, legacy_dir: Path, tmp_path: Path) -> None:
    ref = legacy_dir / name
    for f in INPUTS:
        if (ref / f).exists():
            shutil.copy(ref / f, tmp_path / f)
    indat = read_indat(ref / "INDAT")
    # just past the reference PART_0002 and its last ENERGY row
    t_end = max(read_dt(ref / "DT").time[1], read_energy(ref / "ENERGY").time[-1]) + 1e-4
    summary = solve_directory(tmp_path, tmax=t_end, progress=False)
    assert summary.completed and summary.particles_lost == 0
    for part in ("PART_0001", "PART_0002"):
        ours = read_particle_file(tmp_path / part)
        theirs = read_particle_file(ref / part)
        assert ours.shape == theirs.shape
        fluid = slice(indat.nb, None)
        d = np.hypot(ours[fluid, 0] - theirs[fluid, 0], ours[fluid, 1] - theirs[fluid, 1])
        rms = np.sqrt(np.mean(d**2))
        print(
            f"{name} {part}: RMS position difference {rms / indat.dx:.2e} dx, max {d.max() / indat.dx:.2e} dx"
        )
        assert rms < 0.05 * indat.dx
    e_ours = read_energy(tmp_path / "ENERGY").as_table()
    e_ref = read_energy(ref / "ENERGY").as_table()
    n = min(len(e_ours), len(e_ref))
    assert n >= 3
    # time, fluid kinetic and potential energy of every common row within 1 %
    np.testing.assert_allclose(e_ours[:n, 0], e_ref[:n, 0], rtol=0.01)
    np.testing.assert_allclose(e_ours[1:n, 1], e_ref[1:n, 1], rtol=0.01)
    np.testing.assert_allclose(e_ours[:n, 2], e_ref[:n, 2], rtol=0.01)


@pytest.mark.slow
def test_case1_output_times_match_the_original_under_compat(legacy_dir: Path, tmp_path: Path) -> None:
    """The PART times (DT rows) of Case1 (predictor-corrector, variable dt): the original adds the
    *next* step's dt to its clock (docs/spec/clocks.md §loop), so its labels run ahead of the
    integrated time by dt_{n+1} - dt_1, about 7e-5 s here for the same states. Under compat sphdrive's
    labels (two PART files and EPART) are the original's within 5e-6 s (its single-precision clock
    and dt: measured 0.3-1.4e-6 s). Without compat they are the integrated time: 7e-5 s behind, or
    (PART_0002, whose step is chosen by that clock) one step later, 1.0e-4 s ahead."""
    ref = legacy_dir / "case1_dambreak"
    t_ref = read_dt(ref / "DT").time
    times = {}
    for compat in (False, True):
        run = tmp_path / str(compat)
        run.mkdir()
        for f in INPUTS:
            if (ref / f).exists():
                shutil.copy(ref / f, run / f)
        solve_directory(run, progress=False, sphysics_compat=compat)  # INDAT's tmax, as the original
        times[compat] = read_dt(run / "DT").time
    np.testing.assert_allclose(times[True], t_ref, rtol=0, atol=5e-6)
    assert np.all(np.abs(t_ref - times[False]) > 5e-5)


@pytest.mark.slow
def test_case7_riemann_paddle_reproduces_part_and_epart(legacy_dir: Path, tmp_path: Path) -> None:
    # Case7: conservative Riemann solver (Vila) with MUSCL (beta_lim = 1.3), symplectic,
    # cubic kernel, laminar viscosity, repulsive walls, the prescribed paddle of
    # FocusWavePaddle.dat (whose times restart at 0.40 s), run by the original to
    # tmax = 0.08 s: PART_0001 (t = 0.040 s) and EPART (t = 0.080 s). Run with
    # --sphysics-compat (the original's momentum flux, laminar viscosity and ENERGY masses).
    # Measured: fluid positions RMS 7.9e-5 dx (PART_0001) and 1.6e-4 dx (EPART); the evolved
    # masses (column 7) within 7e-6 kg RMS of the original's (their spread is 7e-4 kg);
    # ENERGY rows within 0.15 % (kinetic) and 1e-5 (potential).
    ref = legacy_dir / "case7_riemann_paddle"
    for f in INPUTS:
        if (ref / f).exists():
            shutil.copy(ref / f, tmp_path / f)
    indat = read_indat(ref / "INDAT")
    summary = solve_directory(tmp_path, progress=False, sphysics_compat=True)
    assert summary.completed and summary.particles_lost == 0
    fluid = slice(indat.nb, None)
    for part in ("PART_0001", "EPART"):
        ours = read_particle_file(tmp_path / part)
        theirs = read_particle_file(ref / part)
        assert ours.shape == theirs.shape
        d = np.hypot(ours[fluid, 0] - theirs[fluid, 0], ours[fluid, 1] - theirs[fluid, 1])
        rms = np.sqrt(np.mean(d**2))
        dm = np.sqrt(np.mean((ours[fluid, 6] - theirs[fluid, 6]) ** 2))
        print(
            f"case7 {part}: RMS position difference {rms / indat.dx:.2e} dx, "
            f"max {d.max() / indat.dx:.2e} dx, mass RMS difference {dm:.2e} kg"
        )
        assert rms < 0.05 * indat.dx
        # the conservative formulation moves mass between particles: the same masses as the original
        assert dm < 0.1 * np.std(theirs[fluid, 6] - read_particle_file(ref / "IPART")[fluid, 6])
    e_ours = read_energy(tmp_path / "ENERGY").as_table()
    e_ref = read_energy(ref / "ENERGY").as_table()
    assert len(e_ours) == len(e_ref) == 2
    np.testing.assert_allclose(e_ours[:, 0], e_ref[:, 0], rtol=0.01)
    np.testing.assert_allclose(e_ours[1:, 1], e_ref[1:, 1], rtol=0.01)
    np.testing.assert_allclose(e_ours[:, 2], e_ref[:, 2], rtol=0.01)
