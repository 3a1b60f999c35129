"""Still tanks: particles of a closed tank (iBC = 1 or 2) and the floating-body tank case file.

``tank``/``tank_config`` are shared by the boundary and physics-option tests (formerly in
``tests/test_boundaries.py``); ``tank_case`` by the floating-body tests (formerly in
``tests/test_floating_tank.py``, whose docstring describes the case).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pysph_driver.legacy.normals import Normals
from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import SolverConfig
from tests.conftest import LEGACY, solver_config

RHO0, G = 1000.0, 9.81
CASE8 = LEGACY / "case8_periodic_floating" / "Case8.txt"


def tank(
    ibc: int, dx: float = 0.02, lx: float = 0.3, depth: float = 0.2, lz: float = 0.26, coef: float = 10.0
) -> tuple[ParticleSet, Normals | None, float]:
    """A rectangular tank 0 <= x <= lx filled to ``depth`` with hydrostatic density.

    iBC = 1: one chain of wall particles (left wall downwards, bed left to right,
    right wall upwards, mass rho0 dx dz) so that n = (-dz, dx)/|d|, d = r(plus) - r(minus),
    points into the water; its end points point to themselves.
    iBC = 2: the generator's two staggered layers (mass 0.5 rho0 dx dz).
    Returns the particles, the normals (iBC = 1) and the Tait B.
    """
    n, top = round(lx / dx), round(lz / dx)
    if ibc == 1:
        left = [(0.0, k * dx) for k in range(top, 0, -1)]
        bed = [(i * dx, 0.0) for i in range(0, n + 1)]
        right = [(n * dx, k * dx) for k in range(1, top + 1)]
        pts = np.array(left + bed + right)
        nb = len(pts)
        idx = np.arange(1, nb + 1)
        normals: Normals | None = Normals(
            np.zeros(nb),
            np.zeros(nb),
            idx,
            np.zeros(nb, dtype=int),
            np.maximum(idx - 1, 1),
            np.minimum(idx + 1, nb),
            pts[:, 0],
            pts[:, 1],
        )
        bfac = 1.0
    else:
        k = np.arange(0, top + 1)
        i_in, i_out = np.arange(1, n), np.arange(0, n)
        xs = [
            np.zeros(k.size),
            np.full(k.size, -0.5 * dx),
            np.full(k.size, n * dx),
            np.full(k.size, (n + 0.5) * dx),
            i_in * dx,
            (i_out + 0.5) * dx,
        ]
        zs = [
            k * dx,
            (k - 0.5) * dx,
            k * dx,
            (k - 0.5) * dx,
            np.zeros(i_in.size),
            np.full(i_out.size, -0.5 * dx),
        ]
        pts = np.column_stack([np.concatenate(xs), np.concatenate(zs)])
        nb = len(pts)
        normals = None
        bfac = 0.5
    fx, fz = np.meshgrid(dx * np.arange(1, n), dx * np.arange(1, round(depth / dx) + 1), indexing="ij")
    x = np.concatenate([pts[:, 0], fx.ravel()])
    z = np.concatenate([pts[:, 1], fz.ravel()])
    b = coef**2 * RHO0 * G * depth / 7.0
    surface = depth + 0.5 * dx
    rho = RHO0 * (1.0 + RHO0 * G * np.maximum(surface - z, 0.0) / b) ** (1.0 / 7.0)
    mass = np.full(x.size, RHO0 * dx * dx)
    mass[:nb] *= bfac
    zeros = np.zeros(x.size)
    return ParticleSet(x, z, zeros, zeros.copy(), rho, zeros.copy(), mass, nb=nb, nbf=nb), normals, b


def tank_config(ibc: int, b: float, **overrides: float) -> SolverConfig:
    values: dict[str, float] = dict(
        dx=0.02, h_swl=0.2, coef=10.0, ibc=ibc, b_tait=b, visc_wall=0.0, viscos_val=0.1
    )
    values.update(overrides)
    return solver_config(**values)


def tank_case(path: Path, ibc: int = 2, tmax: float = 1.0) -> Path:
    """Write the tank case file (see the module docstring) from Case8.txt."""
    lines = CASE8.read_text().split("\n")

    def setv(n: int, value: str) -> None:
        comment = lines[n - 1].split("\t", 1)[1] if "\t" in lines[n - 1] else ""
        lines[n - 1] = value + "\t\t\t" + comment

    # Line 14 follows iBC: ndt_DBCPerform for iBC = 2, the wall viscosity for iBC = 1
    # (docs/spec/casefile.md §grammar), which
    # must not keep Case8's "15" (a wall viscosity of 15 m^2/s blows the tank up in five steps)
    for n, v in (
        (11, "0.31"),
        (12, "10"),
        (13, str(ibc)),
        (14, "15" if ibc == 2 else "0"),
        (16, "1"),
        (17, "1.2,0.5"),
        (18, "0.02,0.02"),
        (20, "0,0,0"),
        (22, "0"),
        (34, "0.2,0.1"),
        (35, "0.5"),
        (36, "0.5,0.26"),
        (41, "0"),
        (53, "0.02,1.18"),
        (54, "0.02,0.30"),
        (56, f"{tmax},0.02"),
    ):
        setv(n, v)
    del lines[41:50]  # the second body
    del lines[22:29]  # the obstacle
    path.write_text("\n".join(lines))
    return path
