"""Couette start-up with laminar viscosity (i_viscos = 2; validation_reference.md §6.1).

The solver has no body force in x (gravity acts in -z only), so the Poiseuille case
cannot be driven; the Couette start-up is: an X-periodic channel between two plates
of dynamic boundary particles (two staggered layers each, mass 0.5 rho0 dx dz, as
the generator makes them), the top plate moved at V0 by a gate motion with vz = 0.
The velocity profile is compared with the series solution (Morris, Fox & Zhu 1997)

    u(y, t) = V0 y / L + sum_n 2 V0 / (n pi) (-1)^n sin(n pi y / L) exp(-nu n^2 pi^2 t / L^2).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver
from pysph_driver.solver.motion import GateMotion

from .conftest import solver_config

RHO0 = 1000.0


def couette_series(
    y: np.ndarray, t: float, gap: float, v0: float, nu: float, nterms: int = 400
) -> np.ndarray:
    """The Couette start-up series of validation_reference.md §6.1."""
    n = np.arange(1, nterms + 1)[:, None]
    y = np.asarray(y, dtype=float)[None, :]
    series = (
        2
        * v0
        / (n * np.pi)
        * (-1.0) ** n
        * np.sin(n * np.pi * y / gap)
        * np.exp(-nu * n**2 * np.pi**2 * t / gap**2)
    )
    return v0 * y[0] / gap + series.sum(axis=0)


def test_series_matches_the_reference_centreline_values() -> None:
    # validation_reference.md §6.1: L = 1e-3 m, nu = 1e-6 m2/s, V0 = 2.5e-5 m/s; the
    # table gives u(L/2)/V0 to 4 digits.
    table = {0.0225: 0.0184, 0.045: 0.0956, 0.1125: 0.2903, 0.225: 0.4309, 1.0: 0.5000}
    for t, ratio in table.items():
        u = couette_series(np.array([0.5e-3]), t, 1e-3, 2.5e-5, 1e-6)[0]
        assert u / 2.5e-5 == pytest.approx(ratio, abs=6e-5), t


# Channel: 15 fluid rows between plates whose inner layers are 16 dx apart, dx = 1 mm,
# 10 columns (period 10 dx = 3.8 cells of 2h). c0 = 1 m/s, V0 = 0.01 m/s (Mach 0.01),
# nu = 0.05 h c0 = 6.5e-5 m2/s (Re = V0 L / nu = 2.5); dt = 0.2 min(h / c0, h^2 / (8 nu)).
# The no-slip walls of a two-layer dynamic boundary lie at the outer layers, half a
# spacing beyond the inner ones (fitted zero crossing of the steady profile: -0.56 dx),
# so the analytic gap is L = 17 dx and y = z + dx/2.
DX = 1e-3
ROWS = 15
NX = 10
V0 = 0.01
C0 = 1.0
H = 0.92 * np.sqrt(2.0) * DX
NU = 0.05 * H * C0
GAP = (ROWS + 2) * DX
TAU = GAP**2 / (np.pi**2 * NU)  # slowest decay time, 0.45 s


def couette_channel() -> Solver:
    i = np.arange(NX)
    top = (ROWS + 1) * DX
    bed_x = np.concatenate([i * DX, (i + 0.5) * DX])
    bed_z = np.concatenate([np.zeros(NX), np.full(NX, -0.5 * DX)])
    lid_z = np.concatenate([np.full(NX, top), np.full(NX, top + 0.5 * DX)])
    fx, fz = np.meshgrid(i * DX + 0.25 * DX, np.arange(1, ROWS + 1) * DX, indexing="ij")
    x = np.concatenate([bed_x, bed_x, fx.ravel()])
    z = np.concatenate([bed_z, lid_z, fz.ravel()])
    n, nb = x.size, 4 * NX
    u = np.zeros(n)
    u[2 * NX : nb] = V0  # the lid moves from t = 0 (the first evaluation uses these velocities)
    mass = np.full(n, RHO0 * DX * DX)
    mass[:nb] *= 0.5
    parts = ParticleSet(x, z, u, np.zeros(n), np.full(n, RHO0), np.zeros(n), mass, nb=nb, nbf=2 * NX, nbfm=nb)
    b = C0**2 * RHO0 / 7.0
    dt = 0.2 * min(H / C0, 0.125 * H * H / NU)
    # lattice = 2: the staggered plates make the period max bed x + dx/2 - min x = NX dx
    cfg = solver_config(
        dx=DX,
        g=0.0,
        i_viscos=2,
        viscos_val=NU,
        i_kernel=5,
        b_tait=b,
        coef=1.0,
        h_swl=0.1,
        eps=0.0,
        i_periodic_x=1,
        lattice=2,
        ivar_dt=0,
        dt=dt,
    )
    return Solver(cfg, parts, gate=GateMotion(2 * NX + 1, nb, V0, 0.0, 0.0, 1.0))


@pytest.fixture(scope="module")
def profiles() -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]:
    s = couette_channel()
    nb = 4 * NX
    out = []
    for frac in (0.25, 1.0, 4.0):
        s.advance(frac * TAU)
        z, u = s.field("z")[nb:], s.field("u")[nb:]
        rows = np.round(z / DX).astype(int)
        zr = np.array([z[rows == r].mean() for r in range(1, ROWS + 1)])
        ur = np.array([u[rows == r].mean() for r in range(1, ROWS + 1)])
        spread = np.array([np.ptp(u[rows == r]) for r in range(1, ROWS + 1)])
        out.append((s.time, zr, ur, spread))
    assert s.nlost == 0
    return out


@pytest.mark.slow
@pytest.mark.parametrize("k", [0, 1, 2], ids=["t=0.25tau", "t=tau", "t=4tau"])
def test_couette_start_up_follows_the_series(profiles: list, k: int) -> None:
    # Row-averaged u against the series at the rows' mean heights, within 5 % of V0
    # (the brief's tolerance; measured 2.7 %, 2.4 % and 1.1 %: the residual is the DBC
    # wall position, which is only known to ~0.1 dx, and the SPH lattice-sum error).
    t, zr, ur, _ = profiles[k]
    exact = couette_series(zr + 0.5 * DX, t, GAP, V0, NU)
    err = np.max(np.abs(ur - exact)) / V0
    assert err < 0.05, f"t = {t:.3f} s: max |u - u_exact| = {err:.3f} V0"


@pytest.mark.slow
def test_couette_flow_stays_one_dimensional(profiles: list) -> None:
    # By symmetry every particle of a row moves at the same speed: the spread within a
    # row stays at round-off (measured 8e-14 V0; bound 1e-9 V0), and the velocity grows
    # monotonically from the bed to the lid at every time.
    for t, _, ur, spread in profiles:
        assert spread.max() < 1e-9 * V0, t
        assert np.all(np.diff(ur) > 0), t


@pytest.mark.slow
def test_couette_steady_state_is_linear(profiles: list) -> None:
    # At t = 4 tau the transient is exp(-4) = 2 % of its initial size near the centre:
    # the profile is a straight line with slope V0 / L within 4 %, and u(L/2) = V0/2
    # within 2 % of V0 (measured: slope 2.5 % low, u(L/2) = 0.488 V0).
    t, zr, ur, _ = profiles[2]
    slope, icpt = np.polyfit(zr, ur, 1)
    assert slope == pytest.approx(V0 / GAP, rel=0.04)
    mid = 0.5 * GAP - 0.5 * DX  # the channel centre in z
    assert slope * mid + icpt == pytest.approx(0.5 * V0, abs=0.02 * V0)
