"""SPHysics restarts (``i_restartRun`` 1) with a floating body (issue 12 item 4).

docs/spec/bodies.md §body-restart: sphdrive restores the body at the restart time from the
body particles of PART_<ngrab> (rigid fit against IPART), so the continuation matches an
uninterrupted run to about PART precision, as the fluid does (tests/test_legacy_restart.py:
1e-6 m, 5e-5 m/s). The case is the still tank of tests/test_floating_tank.py with the body
launched (U = 0.2, W = -0.1 m/s, Omega = 1 rad/s), so that its state changes by far more than
those bounds between outputs. Under ``--sphysics-compat`` the original's restore is
reproduced: the body's centre, velocity and spin come from ``Floating_Bodies.RESTART``, which
after a normal end holds the EPART state, a later time than PART_<ngrab>.

Measured (2026-12-18): the continuation's PART_0003/PART_0004 within 2e-7 m and 6e-6 m/s of
the uninterrupted run's; restored from the EPART state instead (the original's way), they
differ by 2.6e-4 m and 1.7e-2 m/s.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.errors import InputPathError
from pysph_driver.legacy import read_floating_bodies, read_indat, read_particle_file
from pysph_driver.legacy.bodies_out import read_body_history
from pysph_driver.particles import ParticleSet
from pysph_driver.run.restart_bodies import restart_bodies
from pysph_driver.run.runner import run_case, solve_directory
from pysph_driver.run.setup import read_ipart
from tests.helpers.restarts import max_diff, set_mode
from tests.helpers.tanks import tank_case


def launched_tank(path: Path, tmax: float) -> Path:
    """The floating-body tank with the body launched (module docstring)."""
    case = tank_case(path, tmax=tmax)
    lines = case.read_text().split("\n")
    for key, v in (("initial U,W velocity", "0.2, -0.1"), ("Rotation Rate", "0.0, 1.0")):
        n = next(i for i, line in enumerate(lines) if key in line)  # the (only) body's line
        lines[n] = v + "\t\t\t" + lines[n].split("\t", 1)[1]
    case.write_text("\n".join(lines))
    return case


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("restart_bodies")
    run_case(launched_tank(d / "Whole.txt", 0.085), d / "whole", progress=False)
    run_case(launched_tank(d / "First.txt", 0.045), d / "first", progress=False)
    shutil.copytree(d / "first", d / "compat")
    shutil.copytree(d / "first", d / "saved")
    for name, compat in (("first", False), ("compat", True)):
        set_mode(d / name, 1)
        solve_directory(d / name, tmax=0.085, progress=False, sphysics_compat=compat)
    return d


@pytest.mark.slow
def test_restart_with_a_body_continues_the_run(runs: Path) -> None:
    whole, cont = runs / "whole", runs / "first"
    for name in ("PART_0003", "PART_0004"):
        assert max_diff(whole / name, cont / name, slice(0, 2)) < 1e-6  # fluid and body particles
        assert max_diff(whole / name, cont / name, slice(2, 4)) < 5e-5
    a, b = (
        read_floating_bodies(whole / "Floating_Bodies.RESTART"),
        read_floating_bodies(cont / "Floating_Bodies.RESTART"),
    )
    (ba,), (bb,) = a.bodies, b.bodies
    np.testing.assert_allclose([bb.Box_XC, bb.Box_ZC], [ba.Box_XC, ba.Box_ZC], atol=1e-6)
    np.testing.assert_allclose([bb.bigU, bb.bigW, bb.bigOmega], [ba.bigU, ba.bigW, ba.bigOmega], atol=5e-5)
    # MovingBodyHistory.out: the earlier rows up to PART_0002, then the continuation's
    h_whole, h_cont = (
        read_body_history(whole / "MovingBodyHistory.out"),
        read_body_history(cont / "MovingBodyHistory.out"),
    )
    keep = h_whole.time < 0.045
    assert len(h_cont.time) == len(h_whole.time)
    np.testing.assert_allclose(h_cont.time, h_whole.time, rtol=1e-6)
    np.testing.assert_allclose(h_cont.theta[keep], h_whole.theta[keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(h_cont.theta, h_whole.theta, atol=1e-6)  # the angle carries on
    assert abs(h_whole.theta[-1]) > 0.01  # it turned: 0.016 rad
    np.testing.assert_allclose(h_cont.X, h_whole.X, atol=1e-6)


@pytest.mark.slow
def test_the_body_state_restored_with_and_without_compat(runs: Path) -> None:
    d = runs / "saved"
    first = read_body_history(d / "MovingBodyHistory.out")  # PART_0001, PART_0002, EPART
    assert len(first.time) == 3
    indat = read_indat(d / "INDAT")
    start = read_floating_bodies(d / "Floating_Bodies.txt")
    ipart = read_ipart(d, indat)
    part_set = read_particle_file(
        d / "PART_0002", nb=ipart.nb, nbf=ipart.nbf, nbfm=ipart.nbfm, n_particles=indat.np
    )
    fitted = restart_bodies(d, indat, start, ipart, part_set, compat=False)
    (body,) = fitted.bodies.bodies
    # the body at PART_0002's time (the history row, 8 digits), not at EPART's
    np.testing.assert_allclose([body.Box_XC, body.Box_ZC], [first.X[1], first.Z[1]], atol=2e-7)
    np.testing.assert_allclose(
        [body.bigU, body.bigW, body.bigOmega], [first.U[1], first.W[1], first.Omega[1]], atol=2e-6
    )
    assert fitted.angles is not None
    np.testing.assert_allclose(fitted.angles, [first.theta[1]], atol=1e-6)
    assert abs(first.X[2] - first.X[1]) > 1e-4  # EPART is far enough on to tell them apart
    # compat: the original's Floating_Bodies.RESTART, i.e. the EPART state
    saved = read_floating_bodies(d / "Floating_Bodies.RESTART")
    compat = restart_bodies(d, indat, start, ipart, part_set, compat=True)
    assert compat.bodies.bodies == saved.bodies and compat.angles is None
    assert saved.bodies[0].Box_XC == pytest.approx(first.X[2], abs=1e-7)
    (d / "Floating_Bodies.RESTART").unlink()
    with pytest.raises(InputPathError, match="needs Floating_Bodies.RESTART"):
        restart_bodies(d, indat, start, ipart, part_set, compat=True)
    # and a compat restart runs (tests/test_case6_side_by_side.py checks the compat physics)
    assert (runs / "compat" / "PART_0004").is_file()


def test_the_fit_recovers_a_rigid_motion_across_the_periodic_boundary(legacy_dir: Path) -> None:
    """A body of Case8 (X-periodic) moved rigidly so that it straddles the period's end."""
    d = legacy_dir / "case8_periodic_floating"
    indat = read_indat(d / "INDAT")
    start = read_floating_bodies(d / "Floating_Bodies.txt")
    ipart = read_ipart(d, indat)
    body = start.bodies[1]
    sel = slice(start.bodies[0].nb_FB, body.nb_FB)
    x0, z0 = ipart.x.min(), 0.0
    assert indat.lattice == 2  # BCC: the period ends half a dx beyond the last boundary particle
    period = ipart.x[: ipart.nb].max() + 0.5 * indat.dx - x0
    theta, shift, (u, w, om) = 0.3, (period - body.Box_XC + x0 + 0.01, 0.05), (0.4, -0.2, 1.5)
    c, s = np.cos(theta), np.sin(theta)
    ax, az = ipart.x[sel] - body.Box_XC, ipart.z[sel] - body.Box_ZC
    xc, zc = body.Box_XC + shift[0], body.Box_ZC + shift[1]  # the centre just beyond the end
    rx, rz = c * ax - s * az, s * ax + c * az
    cols = {k: np.array(getattr(ipart, k)) for k in ("x", "z", "u", "w", "rho", "p", "mass")}
    cols["x"][sel] = x0 + np.mod(xc + rx - x0, period)  # each particle wrapped on its own
    cols["z"][sel] = zc + rz
    cols["u"][sel], cols["w"][sel] = u - om * rz, w + om * rx
    part = ParticleSet(**cols, nb=ipart.nb, nbf=ipart.nbf, nbfm=ipart.nbfm)
    assert np.ptp(cols["x"][sel]) > 0.5 * period  # it does straddle the end
    got = restart_bodies(d, indat, start, ipart, part, compat=False)
    b = got.bodies.bodies[1]
    assert b.Box_XC == pytest.approx(x0 + np.mod(xc - x0, period), abs=1e-9)
    assert b.Box_ZC == pytest.approx(zc + z0, abs=1e-9)
    np.testing.assert_allclose([b.bigU, b.bigW, b.bigOmega], [u, w, om], atol=1e-9)
    assert got.angles is not None and got.angles[1] == pytest.approx(theta, abs=1e-12)
    b0, s0 = got.bodies.bodies[0], start.bodies[0]  # the body left in place: unchanged
    assert (b0.Box_XC, b0.Box_ZC) == pytest.approx((s0.Box_XC, s0.Box_ZC), abs=1e-12)
    assert got.angles[0] == pytest.approx(0.0, abs=1e-12)
