"""A synthetic flume of particles (bed row + fluid columns) and gauge sampler settings.

Shared by the gauge, NetCDF and analysis tests (formerly defined in ``tests/test_gauges.py``).
"""

from __future__ import annotations

import numpy as np

from pysph_driver.gauges import Gauge, SamplerParams
from pysph_driver.particles import ParticleSet

DX = DZ = 0.01
H = 0.92 * np.sqrt(2.0) * DX
RHO0 = 1000.0


def flume(
    depth_of_x,
    *,
    length: float = 1.0,
    n_rows: int = 20,
    bed_of_x=lambda x: 0.0 * x,
    u_of=lambda x, z: 0.0 * z,
    w_of=lambda x, z: 0.0 * z,
    p_of=lambda x, z: 0.0 * z,
    bed_points: tuple[np.ndarray, np.ndarray] | None = None,
) -> ParticleSet:
    """Boundary row on the bed + fluid columns of ``n_rows`` particles filling bed .. bed + depth.

    Column i at x_i = (i + 1/2) dx holds particles at z = bed + k D_i / n (k = 1..n): the top
    particle sits on the surface (SPHysics convention), particle area dx * D_i / n.
    """
    if bed_points is None:
        xb = np.arange(-3, round(length / DX) + 4) * DX
        bed_points = (xb, bed_of_x(xb))
    xb, zb = bed_points
    xc = (np.arange(round(length / DX)) + 0.5) * DX
    d = depth_of_x(xc)
    k = np.arange(1, n_rows + 1)
    x = np.repeat(xc, n_rows)
    z = (bed_of_x(xc)[:, None] + d[:, None] * k[None, :] / n_rows).ravel()
    area = np.repeat(DX * d / n_rows, n_rows)
    nb = xb.size
    cat = np.concatenate
    zeros_b = np.zeros(nb)
    return ParticleSet(
        x=cat([xb, x]),
        z=cat([zb, z]),
        u=cat([zeros_b, u_of(x, z)]),
        w=cat([zeros_b, w_of(x, z)]),
        rho=np.full(nb + x.size, RHO0),
        p=cat([zeros_b, p_of(x, z)]),
        mass=cat([np.full(nb, RHO0 * DX * DZ), RHO0 * area]),
        nb=nb,
        nbf=nb,
    )


def params(swl: float, i_kernel: int = 3) -> SamplerParams:
    return SamplerParams(dx=DX, dz=DZ, h=H, i_kernel=i_kernel, h_SWL=swl, vlx=1.0, vlz=0.4)


GAUGES = [Gauge("G1", 0.25), Gauge("G2", 0.333), Gauge("G3", 0.5), Gauge("G4", 0.617), Gauge("G5", 0.75)]
