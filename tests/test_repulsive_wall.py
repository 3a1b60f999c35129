"""The repulsive wall force (iBC = 1, docs/spec/numerics.md §repulsive) on a single particle next to a bed.

The wall force's strength is A = 0.01 c_i^2 / (beta^2 h), less c_i u_n / (beta h) while the particle
moves away from the wall (u_n > 0). SPHysics lets A turn negative once u_n > 0.01 c_i / beta
(0.18 m/s at c0 = 18.3 m/s): the wall then *attracts*, with the profile (1 - q)/sqrt(q), which diverges
at the wall line. A particle crossing the line from behind (psi < 0 to a small psi > 0) at 0.5 m/s
gets a kick of thousands of m/s^2 towards the wall within one step, is sent back through the line
and, with no force behind it, out of the domain: the SF2005 flume's blow-up at t = 37.5 s
(validation/long_run). sphdrive keeps A >= 0 (the separation term only removes the repulsion);
``i_compat = 1`` keeps the original's attraction.
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.errors import NumericalInstability
from pysph_driver.legacy.normals import Normals
from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver

from .conftest import solver_config

DX = 0.02


def one_particle(z0: float, w0: float, compat: int, u0: float = 0.0) -> Solver:
    """A bed of 21 wall particles on z = 0 (normals (0, 1)) and one fluid particle at (0.2, z0)
    moving with (u0, w0), SF2005's numbers: quadratic kernel, c0 = 10 sqrt(g 0.34) = 18.3 m/s,
    h = 0.92 sqrt(2) dx, no wall viscosity."""
    n = 21
    bx, bz = DX * np.arange(n), np.zeros(n)
    idx = np.arange(1, n + 1)
    normals = Normals(
        np.zeros(n),
        np.zeros(n),
        idx,
        np.zeros(n, dtype=int),
        np.maximum(idx - 1, 1),
        np.minimum(idx + 1, n),
        bx,
        bz,
    )
    zeros = np.zeros(n + 1)
    parts = ParticleSet(
        np.r_[bx, 0.2],
        np.r_[bz, z0],
        np.r_[np.zeros(n), u0],
        np.r_[np.zeros(n), w0],
        np.full(n + 1, 1000.0),
        zeros,
        np.full(n + 1, 1000.0 * DX * DX),
        nb=n,
        nbf=n,
    )
    cfg = solver_config(dx=DX, h_swl=0.34, coef=10.0, ibc=1, i_kernel=2, visc_wall=0.0, i_compat=compat)
    return Solver(cfg, parts, normals=normals)


def heights(s: Solver, nsteps: int) -> np.ndarray:
    z = []
    for _ in range(nsteps):
        s.step(1)
        z.append(s.field("z")[-1])
    return np.array(z)


@pytest.mark.parametrize("w0", [0.5, 1.0, 2.0])
def test_a_particle_leaving_from_behind_the_wall_line_is_not_kicked_through_it(w0: float) -> None:
    # 0.02 dx behind the bed line, moving away from it at 0.5-2 m/s (the backwash particle of
    # SF2005 was 0-0.04 dx behind the line). 300 steps (~0.08 s). The wall may only push: the
    # particle must end on the fluid side, never more than its start behind the line (tolerance:
    # none, the crossing it guards against goes to the domain edge within 5 steps).
    z0 = -0.02 * DX
    z = heights(one_particle(z0, w0, compat=0), 300)
    assert z.min() >= z0, f"pulled {(z0 - z.min()) / DX:.3f} dx further behind the wall line"
    assert z[-1] > 0.5 * DX


def test_compat_keeps_the_original_attraction_that_kicks_the_particle_through() -> None:
    # The same particle at 0.5 m/s with i_compat = 1: the original's negative A pulls it back
    # across the line as it emerges, and it leaves the domain through the bed within a few steps
    # (the run stops: more than half the fluid, here the one particle, has left).
    with pytest.raises(NumericalInstability, match="left the domain"):
        heights(one_particle(-0.02 * DX, 0.5, compat=1), 300)


@pytest.mark.parametrize("w0", [-1.0, -2.0, -3.0])
def test_a_particle_shot_at_the_wall_bounces_without_crossing_the_line(w0: float) -> None:
    # Shot down at 1-3 m/s from 1 dx above the bed (an SF2005 backwash reaches 2.6 m/s). The
    # force grows as psi^(-1/2) and its velocity factor saturates at 40 |u_n| / c0 = 1: the
    # particle must turn round on the fluid side (measured: closest 0.90, 0.66, 0.39 dx) and leave
    # upwards, slower than it came (measured 0.15-0.16 m/s: the separation term weakens the push).
    s = one_particle(DX, w0, compat=0)
    z = heights(s, 400)
    assert z.min() > 0.0, f"crossed the wall line by {-z.min() / DX:.3f} dx"
    w_end = s.field("w")[-1]
    assert 0.0 < w_end < abs(w0)
