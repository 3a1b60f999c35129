"""A generated solitary wave travels at the speed of first-order theory."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pysph_driver.casefile import SolitaryWave, parse_case_file, parse_case_text, render_case
from pysph_driver.casefile.model import Case, Fill
from pysph_driver.generator import generate_all
from pysph_driver.solver.core import Solver, SolverConfig

from .conftest import LEGACY

D, A, DX = 0.2, 0.04, 0.02


def _flume() -> Case:
    """Case3's numerics in a 6 m flume, 0.2 m deep, no paddle, a 10 deg beach from 5 m; the wave on
    1-5 m (crest at 2.5 m, sech^2 at the region's edges below 0.04 A), the fills on either side."""
    base = parse_case_file(LEGACY / "case3_flap_beach" / "Case3.txt")
    geo = dataclasses.replace(
        base.geometry, vlx=6.0, vlz=0.5, dx=DX, dz=DX, vlx1=5.0, beta_deg=10.0, wavemakers=(),
        fill_flat=Fill(0.0, 0.98, DX, D), fill_inclined=Fill(5.02, 6.0, DX, D),
        solitary_wave=SolitaryWave(1.0, 5.0, 0, 0, DX, D, A, 2.5),
    )  # fmt: skip
    numerics = dataclasses.replace(base.numerics, h_SWL=D)
    return parse_case_text(render_case(dataclasses.replace(base, geometry=geo, numerics=numerics)), "sw.txt")


def _crest(s: Solver, nb: int) -> float:
    """x of the crest: the centroid of the top particles' height above D where it exceeds 0.3 of its peak."""
    x, z = s.field("x")[nb:], s.field("z")[nb:]
    cols = np.floor(x / DX).astype(int)
    top = np.full(cols.max() + 1, -1.0)
    np.maximum.at(top, cols, z)
    xc = (np.arange(len(top)) + 0.5) * DX
    ex = np.where((xc > 0.5) & (xc < 4.8), top - D, 0.0)
    m = ex > 0.3 * ex.max()
    return float((xc[m] * ex[m]).sum() / ex[m].sum())


@pytest.mark.slow
def test_solitary_wave_speed() -> None:
    """Crest speed over 0.2-1.0 s against c = sqrt(g (D + A)) = 1.534 m/s (Dean & Dalrymple 1991,
    Eq. 4.88). Measured 0.989 c (dx = 0.02 m, legacy numerics of Case3). The tolerance, 4 %, is
    below the 8.7 % gap to the linear long-wave speed sqrt(g D): a wave started with the wrong
    profile or velocity (or moving at the linear speed) fails."""
    gen = generate_all(_flume())
    p = gen.particles
    s = Solver(SolverConfig.from_indat(gen.indat), p, normals=gen.normals)
    ts, xs = [], []
    for t in (0.2, 0.4, 0.6, 0.8, 1.0):
        s.advance(t)
        ts.append(s.time)
        xs.append(_crest(s, p.nb))
    speed = float(np.polyfit(ts, xs, 1)[0])
    c = math.sqrt(9.81 * (D + A))
    assert abs(speed / c - 1.0) < 0.04, (speed, c)
    assert s.nlost == 0
