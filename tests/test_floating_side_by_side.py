"""Floating bodies side by side with the original SPHysics 2-D v2.2 (issue 12 items 2 and 7).

Case8 (X-periodic box, obstacle, two floating squares, DBC, predictor-corrector) as generated
and run by the original to t = 0.06 s (``tests/data/legacy_sphysics/case8_periodic_floating``).
``sphdrive solve --sphysics-compat`` on that directory must reproduce its PART files (fluid
positions RMS < 0.05 dx), its ENERGY rows within 1 % and its bodies within 1 %. The original's
``MovingBodyHistory.out`` is empty, so the bodies are compared at EPART: the centre, velocity and
spin of its ``Floating_Bodies.RESTART`` (written at EPART, docs/spec/formats.md §misc-outputs) against the
last rows of our
``MovingBodyHistory.out``; the angle, which the original does not record, against the rotation of
its EPART body particles relative to IPART (a least-squares fit). Body 1 falls freely in air,
body 2 tips off the corner of the obstacle (contact with the wall particles). Under
``--sphysics-compat`` the clock runs as the original's (ahead of the integrated time by
dt_{n+1} - dt_1, docs/spec/clocks.md §loop), so the EPART times agree; measured: body 1's W
within 1e-4 relative.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.legacy import read_dt, read_energy, read_floating_bodies, read_indat, read_particle_file
from pysph_driver.legacy.bodies_out import read_body_history, write_floating_bodies_restart
from pysph_driver.run.runner import solve_directory

INPUTS = ("INDAT", "IPART", "wavemaker", "gate", "Floating_Bodies.txt", "Tsunami_Landslide.txt", "obstacle")
CASE = "case8_periodic_floating"
LEGACY = Path(__file__).parent / "data" / "legacy_sphysics"


def fitted_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The rotation (anticlockwise, rad) that best maps the point set a onto b (2-D Kabsch)."""
    a = a - a.mean(axis=0)
    b = b - b.mean(axis=0)
    return float(np.arctan2(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), np.sum(a * b)))


@pytest.fixture(scope="module")
def case8_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ref = LEGACY / CASE
    run = tmp_path_factory.mktemp("case8")
    for f in INPUTS:
        shutil.copy(ref / f, run / f)
    summary = solve_directory(run, progress=False, sphysics_compat=True)
    assert summary.completed and summary.particles_lost == 0
    return run


@pytest.mark.slow
def test_part_files_and_energy(case8_run: Path, legacy_dir: Path) -> None:
    ref = legacy_dir / CASE
    indat = read_indat(ref / "INDAT")
    for part in ("PART_0001", "PART_0002", "EPART"):
        ours, theirs = read_particle_file(case8_run / part), read_particle_file(ref / part)
        assert ours.shape == theirs.shape
        d = np.hypot(ours[:, 0] - theirs[:, 0], ours[:, 1] - theirs[:, 1])
        rms = np.sqrt(np.mean(d[indat.nb :] ** 2))
        body_max = d[1054 : indat.nb].max() / indat.dx
        print(f"{part}: fluid RMS {rms / indat.dx:.2e} dx, body particles max {body_max:.2e} dx")
        assert rms < 0.05 * indat.dx
        assert d[1054 : indat.nb].max() < 0.05 * indat.dx  # the floating-body particles too
    dt_ours, dt_ref = read_dt(case8_run / "DT"), read_dt(ref / "DT")
    assert len(dt_ours) == len(dt_ref)
    # dt1 is set by a floating-body particle (docs/spec/bodies.md §body-update): measured 5 % below
    # the original's at the three rows (the largest body-particle force of DBC bodies is a noisy
    # maximum); with the fluid alone it was 67-111 % above. dt_new (from dt2) is unaffected.
    np.testing.assert_allclose(dt_ours.dt1, dt_ref.dt1, rtol=0.08)
    np.testing.assert_allclose(dt_ours.dt_new, dt_ref.dt_new, rtol=1e-4)
    e_ours = read_energy(case8_run / "ENERGY").as_table()
    e_ref = read_energy(ref / "ENERGY").as_table()
    assert len(e_ours) == len(e_ref) == 3
    np.testing.assert_allclose(e_ours[:, 0], e_ref[:, 0], rtol=0.01)
    np.testing.assert_allclose(e_ours[1:, 1], e_ref[1:, 1], rtol=0.01)  # fluid kinetic
    np.testing.assert_allclose(e_ours[:, 2], e_ref[:, 2], rtol=0.01)  # fluid potential
    np.testing.assert_allclose(e_ours[1:, 4], e_ref[1:, 4], rtol=0.01)  # boundary kinetic (the bodies)
    np.testing.assert_allclose(e_ours[:, 5], e_ref[:, 5], rtol=0.01)  # boundary potential


@pytest.mark.slow
def test_bodies_positions_velocities_angles(case8_run: Path, legacy_dir: Path) -> None:
    ref = legacy_dir / CASE
    theirs = read_floating_bodies(ref / "Floating_Bodies.RESTART")
    ours_restart = read_floating_bodies(case8_run / "Floating_Bodies.RESTART")
    history = read_body_history(case8_run / "MovingBodyHistory.out")
    ipart, epart = read_particle_file(ref / "IPART"), read_particle_file(ref / "EPART")
    first = theirs.nbfm
    for k, body in enumerate(theirs.bodies, start=1):
        rows = history.of_body(k)
        assert len(rows) == 3  # PART_0001, PART_0002, EPART
        t, x, z, u, w, om, th = rows[-1]
        mine = ours_restart.bodies[k - 1]
        np.testing.assert_allclose(
            [mine.Box_XC, mine.Box_ZC, mine.bigU, mine.bigW, mine.bigOmega],
            [x, z, u, w, om],
            rtol=1e-6,
            atol=1e-7,
        )  # the two files agree
        sel = slice(first, body.nb_FB)
        first = body.nb_FB
        angle = fitted_angle(ipart[sel, :2], epart[sel, :2])
        print(
            f"body {k}: X {x:.6f}/{body.Box_XC:.6f} Z {z:.6f}/{body.Box_ZC:.6f} U {u:.5f}/{body.bigU:.5f} "
            f"W {w:.5f}/{body.bigW:.5f} Omega {om:.5f}/{body.bigOmega:.5f} angle {th:.6f}/{angle:.6f}"
        )
        # positions: within 1 % of the displacement (the coordinates themselves agree far better)
        x0, z0 = np.mean(ipart[sel, 0]), np.mean(ipart[sel, 1])
        assert abs(x - body.Box_XC) <= 0.01 * max(abs(body.Box_XC - x0), 0.01 * 0.03) + 1e-6
        assert abs(z - body.Box_ZC) <= 0.01 * abs(body.Box_ZC - z0) + 1e-6
        for ours_v, ref_v in ((u, body.bigU), (w, body.bigW), (om, body.bigOmega), (th, angle)):
            assert abs(ours_v - ref_v) <= 0.01 * abs(ref_v) + 1e-6


def test_restart_file_is_written_in_the_original_layout(tmp_path: Path, legacy_dir: Path) -> None:
    ref = legacy_dir / CASE / "Floating_Bodies.RESTART"
    write_floating_bodies_restart(tmp_path / "r", read_floating_bodies(ref))
    assert (tmp_path / "r").read_bytes() == ref.read_bytes()
    write_floating_bodies_restart(tmp_path / "none", None)  # no bodies: two lines 0
    # (docs/spec/formats.md §misc-outputs)
    assert (tmp_path / "none").read_text() == "           0\n           0\n"
