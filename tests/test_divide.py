"""Neighbour search: the cell list finds exactly the brute-force pair set."""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.solver.core import Solver

from .conftest import fluid_particles, solver_config


def brute_force_pairs(x: np.ndarray, z: np.ndarray, radius: float) -> set[tuple[int, int]]:
    d2 = (x[:, None] - x[None, :]) ** 2 + (z[:, None] - z[None, :]) ** 2
    i, j = np.nonzero(np.triu(d2 < radius * radius, k=1))
    return set(zip(i.tolist(), j.tolist(), strict=True))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_particles(seed: int) -> None:
    rng = np.random.default_rng(seed)
    dx = 0.01
    cfg = solver_config(dx=dx)
    n = 1500
    x = rng.uniform(-0.13, 0.41, n)
    z = rng.uniform(0.02, 0.37, n)
    s = Solver(cfg, fluid_particles(x, z, dx))
    pairs = s.neighbour_pairs()
    found = set(map(tuple, pairs.tolist()))
    assert len(found) == len(pairs)  # no duplicates
    assert found == brute_force_pairs(x, z, 2 * cfg.h)


def test_particles_on_cell_edges() -> None:
    # Particles exactly on multiples of the cell side 2h (relative to the padded grid origin),
    # on a lattice with spacing h so that many pair distances are exactly 2h (excluded: r < 2h).
    dx = 0.01
    cfg = solver_config(dx=dx)
    h = cfg.h
    k = np.arange(0, 12)
    xx, zz = np.meshgrid(k * h, k * h, indexing="ij")
    x, z = xx.ravel(), zz.ravel()
    # plus particles a hair either side of cell edges
    extra = np.array([2 * h, 2 * h * (1 - 1e-15), 4 * h * (1 + 1e-15), 6 * h])
    x = np.r_[x, extra]
    z = np.r_[z, extra[::-1]]
    s = Solver(cfg, fluid_particles(x, z, dx))
    found = set(map(tuple, s.neighbour_pairs().tolist()))
    expected = brute_force_pairs(x, z, 2 * h)
    assert found == expected
    assert len(expected) > 500


def test_inactive_particles_are_not_neighbours() -> None:
    dx = 0.01
    cfg = solver_config(dx=dx)
    x = np.array([0.0, 0.005, 0.5])
    z = np.zeros(3)
    s = Solver(cfg, fluid_particles(x, z, dx))
    iflag = s.field("iflag")
    iflag[1] = 0
    s.set_field("iflag", iflag)
    assert s.neighbour_pairs().tolist() == []
