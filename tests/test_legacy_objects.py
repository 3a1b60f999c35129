"""DT, ENERGY, RESTART, VORT, NORMALS.init and the object files: readers and writers."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.errors import LegacyFormatError
from pysph_driver.legacy import (
    DtLog,
    EnergyLog,
    FloatingBodies,
    FloatingBody,
    Gate,
    Matlabin,
    Normals,
    Obstacle,
    RectObstacle,
    Restart,
    TsunamiLandslide,
    WaveComponent,
    Wavemaker,
    read_dt,
    read_energy,
    read_floating_bodies,
    read_gate,
    read_indat,
    read_matlabin,
    read_normals,
    read_obstacle,
    read_restart,
    read_tsunami_landslide,
    read_vort,
    read_wavemaker,
    write_dt,
    write_energy,
    write_floating_bodies,
    write_gate,
    write_matlabin,
    write_normals,
    write_obstacle,
    write_restart,
    write_tsunami_landslide,
    write_vort,
    write_wavemaker,
)
from tests.helpers.legacy import (  # noqa: F401
    CASES,
    FIXED_FILES,
    LEGACY,
    _assert_same,
    _copy_case,
    _write_lines,
)

# -------------------------------------------------------------------------------- DT, ENERGY, RESTART


def test_read_dt(case_dir: Path) -> None:
    dt = read_dt(case_dir / "DT")
    assert len(dt) == 3 and np.all(np.diff(dt.time) > 0) and np.all(dt.dt_new > 0)
    if case_dir.name == "case3_flap_beach":
        assert dt.time[0] == 5.02200574e-02 and dt.time[1] == 0.100208789 and dt.dt_new[0] == 1.14078517e-04


def test_dt_errors(tmp_path: Path) -> None:
    lines = (LEGACY / "case3_flap_beach" / "DT").read_text().splitlines()
    with pytest.raises(LegacyFormatError, match="header") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[1:]))
    assert exc.value.row == 1
    with pytest.raises(LegacyFormatError, match="4 values") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[:2] + [lines[2].rsplit(maxsplit=1)[0]]))
    assert exc.value.row == 3
    with pytest.raises(LegacyFormatError, match="dt2") as exc:
        read_dt(_write_lines(tmp_path / "DT", lines[:2] + ["  0.1  0.2  bad  0.3"]))
    assert exc.value.row == 3


def test_energy_and_restart(case_dir: Path) -> None:
    e = read_energy(case_dir / "ENERGY")
    assert len(e) == 3 and e.time[0] == 0.0 and np.all(e.Epo_p > 0)
    r = read_restart(case_dir / "RESTART")
    assert r.ngrab == 2
    if case_dir.name == "case3_flap_beach":
        assert r == Restart(882, 0.10020879, 2, 0.11420279e-03)


def test_restart_errors(tmp_path: Path) -> None:
    p = tmp_path / "RESTART"
    p.write_text("     882  0.10020879E+00       2\n")
    with pytest.raises(LegacyFormatError, match="48"):
        read_restart(p)
    p.write_text("     8x2  0.10020879E+00       2  0.11420279E-03\n")
    with pytest.raises(LegacyFormatError, match="itime"):
        read_restart(p)
    p.write_text("")
    with pytest.raises(LegacyFormatError, match="empty"):
        read_restart(p)


def test_text_output_round_trips(tmp_path: Path) -> None:
    dt = DtLog([0.05, 0.1, 1e-9], [1e-3, 2e-3, 3.5], [4e-4, 5e-4, 6e-4], [1 / 3, 1e-4, 0.0])
    write_dt(tmp_path / "DT", dt)
    _assert_same(read_dt(tmp_path / "DT"), dt)
    e = EnergyLog(*np.arange(21.0).reshape(7, 3) / 8.0)
    write_energy(tmp_path / "ENERGY", e)
    _assert_same(read_energy(tmp_path / "ENERGY"), e)
    r = Restart(123456, 1.5, 42, 2.5e-5)
    write_restart(tmp_path / "RESTART", r)
    assert read_restart(tmp_path / "RESTART") == r
    vort = np.array([0.0, -1.25, 3.5e-7, 12.0])
    write_vort(tmp_path / "VORT_0001", vort)
    np.testing.assert_array_equal(read_vort(tmp_path / "VORT_0001", 4), vort)
    with pytest.raises(LegacyFormatError) as exc:
        read_vort(tmp_path / "VORT_0001", 5)
    assert exc.value.row == 5


# ------------------------------------------------------------------------------------- object files


def test_reference_objects() -> None:
    wm = read_wavemaker(LEGACY / "case3_flap_beach" / "wavemaker")
    assert (wm.iopt_wavemaker, wm.i_paddleType, wm.nwavemaker_ini, wm.nwavemaker_end) == (1, 2, 388, 418)
    assert (wm.stroke, wm.paddle_fileName, wm.Nfreq, wm.components[0].Period) == (
        0.242200002,
        "noPaddleFileName",
        1,
        1.39999998,
    )
    assert read_wavemaker(LEGACY / "case1_dambreak" / "wavemaker") == Wavemaker(0)
    for case in CASES:
        d = LEGACY / case
        assert read_gate(d / "gate") == Gate(0)
        assert read_obstacle(d / "obstacle") == Obstacle(0)
        assert read_tsunami_landslide(d / "Tsunami_Landslide.txt") == TsunamiLandslide(0)
        indat = read_indat(d / "INDAT")
        fb = read_floating_bodies(d / "Floating_Bodies.txt")
        assert fb.iopt_FloatingBodies == 0 and fb.bodies == () and fb.nbfm == indat.nb
        m = read_matlabin(d / "matlabin")
        assert (m.np, m.vlx, m.vly, m.vlz, m.out, m.nb, m.nbf) == (
            indat.np,
            indat.vlx,
            indat.vly,
            indat.vlz,
            indat.out,
            indat.nb,
            indat.nbf,
        )


def test_read_normals_case3() -> None:
    n = read_normals(LEGACY / "case3_flap_beach" / "NORMALS.init", nb=418)
    assert len(n) == 418 and n.iabs.dtype == np.int64
    np.testing.assert_array_equal(n.iabs, np.arange(1, 419))
    assert (n.xnb[0], n.znb[0], n.i_minus1[0], n.i_plus1[0], n.x[0], n.z[0]) == (-1.0, 0.0, 1, 2, 3.75, 0.2)
    assert (n.xnb[387], n.i_minus1[387], n.i_plus1[387]) == (0.92006278, 389, 388)
    with pytest.raises(LegacyFormatError, match="nb = 419") as exc:
        read_normals(LEGACY / "case3_flap_beach" / "NORMALS.init", nb=419)
    assert exc.value.row == 419


def test_object_errors(tmp_path: Path) -> None:
    lines = (LEGACY / "case3_flap_beach" / "wavemaker").read_text().splitlines()
    with pytest.raises(LegacyFormatError, match="twinitial") as exc:
        read_wavemaker(_write_lines(tmp_path / "wavemaker", lines[:-1]))
    assert exc.value.row == 16
    lines[3] = "41x"
    with pytest.raises(LegacyFormatError, match="nwavemaker_end") as exc:
        read_wavemaker(_write_lines(tmp_path / "wavemaker", lines))
    assert exc.value.row == 4
    with pytest.raises(LegacyFormatError, match="extra"):
        read_gate(_write_lines(tmp_path / "gate", ["0", "5"]))
    with pytest.raises(LegacyFormatError, match="8 values") as exc:
        read_normals(_write_lines(tmp_path / "NORMALS.init", [" 1.0 0.0 1 0 1 2 3.0"]))
    assert exc.value.row == 1
    with pytest.raises(LegacyFormatError, match="i_plus1"):
        read_normals(_write_lines(tmp_path / "NORMALS.init", [" 1.0 0.0 1 0 1 2.5 3.0 4.0"]))
    with pytest.raises(LegacyFormatError, match="nbf"):
        read_matlabin(_write_lines(tmp_path / "matlabin", ["10", "1.", "0.", "1.", "0.1", "5"]))


def test_object_writers_round_trip(tmp_path: Path) -> None:
    wm = Wavemaker(
        1,
        1,
        388,
        418,
        0.13,
        0.1211,
        0.15,
        0.1344,
        0.2422,
        0.5,
        "FocusWavePaddle.dat",
        (WaveComponent(0.01, 1.4, 0.0, 0.0), WaveComponent(0.02, 2.0 / 3.0, math.pi, 0.25)),
    )
    gate = Gate(1, 400, 430, 0.0, 1.5, 0.2, ("1", "431", "440", "   0.0 1.0", "0.3"))
    obst = Obstacle(
        1,
        (
            RectObstacle(1.0 / 3.0, 2.0, 0.0, 0.0, 0.0, 0.1 + 0.2, 0.5),
            RectObstacle(2.5, 3.0, 0.0, 0.0, -0.1, 0.4, 0.0),
        ),
    )
    body = FloatingBody(1, 12.5, 0.3, 0.2, 0.1, 800.0, 0.8, 0.1, 1.25, 0.35, 0.0, -0.01, 0.02, 450)
    fbs = FloatingBodies(1, 418, (body, replace(body, i_num_FB=2, Box_XC=2.0, nb_FB=480)))
    cases = [
        (wm, read_wavemaker, write_wavemaker),
        (Wavemaker(0), read_wavemaker, write_wavemaker),
        (gate, read_gate, write_gate),
        (Gate(0), read_gate, write_gate),
        (obst, read_obstacle, write_obstacle),
        (Obstacle(0), read_obstacle, write_obstacle),
        (fbs, read_floating_bodies, write_floating_bodies),
        (FloatingBodies(0, 9), read_floating_bodies, write_floating_bodies),
        (TsunamiLandslide(1, math.tan(0.5)), read_tsunami_landslide, write_tsunami_landslide),
        (TsunamiLandslide(0), read_tsunami_landslide, write_tsunami_landslide),
        (Matlabin(4063, 3.75, 0.0, 0.3, 0.05, 418, 387), read_matlabin, write_matlabin),
    ]
    for k, (obj, reader, writer) in enumerate(cases):
        path = tmp_path / f"obj{k}"
        writer(path, obj)
        assert reader(path) == obj, type(obj).__name__
    assert "   1.0000000000000000E-002" not in (tmp_path / "obj4").read_text()
    normals = Normals([-1.0, 0.6], [0.0, -0.8], [1, 2], [0, 0], [1, 1], [2, 2], [3.75, 1 / 3], [0.2, 0.0])
    write_normals(tmp_path / "NORMALS.init", normals)
    back = read_normals(tmp_path / "NORMALS.init", nb=2)
    _assert_same(
        back,
        Normals(
            normals.xnb,
            normals.znb,
            normals.iabs,
            normals.irank,
            normals.i_minus1,
            normals.i_plus1,
            [3.75, 0.33333333],
            [0.2, 0.0],
        ),
    )
    with pytest.raises(ValueError):
        write_wavemaker(tmp_path / "w", replace(wm, paddle_fileName="two words"))


def test_floating_bodies_pairs_split_over_lines(tmp_path: Path) -> None:
    text = "1\n418\n1\n12.5\n0.3\n0.2\n0.1\n800\n0.8\n0.1\n1.25 0.35\n0.0\n-0.01 0.02\n450\n"
    fb = read_floating_bodies(_write_lines(tmp_path / "Floating_Bodies.txt", text.splitlines()))
    assert fb.bodies[0].bigU == 0.0 and fb.bodies[0].bigW == -0.01 and fb.bodies[0].nb_FB == 450
