"""A NumPy re-implementation of the dynamic SPS coefficient (fortran/sph_sps_dynamic.f90),
for tests: the same test filter, Leonard stress, M tensor, neighbourhood averages and
clipping, written from the formulas of the module's header, on the pairs of
`Solver.neighbour_pairs` (fluid particles only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pysph_driver.solver.core import Solver, kernel_values

SPS_CS = 0.12
CD_MAX = 4.0 * SPS_CS**2
LAMINAR_TOL = 1.0e-6


@dataclass
class Germano:
    """Per-particle pieces of the dynamic procedure (original order)."""

    lm: np.ndarray  #: L_d : M_d
    mm: np.ndarray  #: M_d : M_d
    alpha2: np.ndarray  #: (test-filter width / particle spacing)^2
    raw: np.ndarray  #: <L_d:M_d> / <M_d:M_d> before clipping (0 where <M_d:M_d> is round-off)
    c: np.ndarray  #: the clipped coefficient


def germano(s: Solver) -> Germano:
    """The dynamic coefficient of the solver's current state and gradients (all particles fluid)."""
    cfg = s.config
    x, z, u, w = (s.field(n) for n in ("x", "z", "u", "w"))
    vol = s.field("mass") / s.field("rho")
    dudx, dudz, dwdx, dwdz = (s.field(n) for n in ("dudx", "dudz", "dwdx", "dwdz"))
    sxx, szz, sxz = dudx, dwdz, 0.5 * (dudz + dwdx)
    smag = np.sqrt(2.0 * (sxx**2 + szz**2 + 2.0 * sxz**2))
    g2 = dudx**2 + dudz**2 + dwdx**2 + dwdz**2
    pairs = s.neighbour_pairs()
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    rx, rz = x[i] - x[j], z[i] - z[j]
    wij, _, _ = kernel_values(cfg.i_kernel, cfg.h, rx, rz)
    w0, _, _ = kernel_values(cfg.i_kernel, cfg.h, np.zeros(1), np.zeros(1))
    n = x.size

    def average(f: np.ndarray) -> np.ndarray:
        """Shepard-normalised kernel average (the particle itself with W(0))."""
        num = w0[0] * vol * f + np.bincount(i, weights=vol[j] * wij * f[j], minlength=n)
        den = w0[0] * vol + np.bincount(i, weights=vol[j] * wij, minlength=n)
        return num / den

    def total(f: np.ndarray) -> np.ndarray:
        return w0[0] * vol * f + np.bincount(i, weights=vol[j] * wij * f[j], minlength=n)

    def relative(f: np.ndarray, g: np.ndarray) -> np.ndarray:
        """(f - f_i)(g - g_i) averaged (Galilean invariance: L relative to particle i)."""
        prod = (f[j] - f[i]) * (g[j] - g[i])
        return np.bincount(i, weights=vol[j] * wij * prod, minlength=n) / total(np.ones(n))

    one = np.ones(n)
    uh = np.bincount(i, weights=vol[j] * wij * (u[j] - u[i]), minlength=n) / total(one)
    wh = np.bincount(i, weights=vol[j] * wij * (w[j] - w[i]), minlength=n) / total(one)
    lxx, lxz, lzz = relative(u, u) - uh * uh, relative(u, w) - uh * wh, relative(w, w) - wh * wh
    r2 = np.bincount(i, weights=vol[j] * wij * (rx**2 + rz**2), minlength=n)
    sigma2 = 0.5 * r2 / total(np.ones(n))  # per-direction second moment of the filter
    alpha2 = 1.0 + 12.0 * sigma2 / (cfg.dx * cfg.dz)
    hxx, hzz, hxz = average(sxx), average(szz), average(sxz)
    shat = np.sqrt(2.0 * (hxx**2 + hzz**2 + 2.0 * hxz**2))
    dl2 = 0.25 * (cfg.dx**2 + cfg.dz**2)
    mxx = 2 * dl2 * (average(smag * sxx) - alpha2 * shat * hxx)
    mzz = 2 * dl2 * (average(smag * szz) - alpha2 * shat * hzz)
    mxz = 2 * dl2 * (average(smag * sxz) - alpha2 * shat * hxz)
    ld, md = lxx - lzz, mxx - mzz
    lm = 0.5 * ld * md + 2.0 * lxz * mxz
    mm = 0.5 * md * md + 2.0 * mxz * mxz
    sc = (LAMINAR_TOL * 2.0 * dl2 * alpha2 * average(g2)) ** 2
    num, den, scl = total(lm), total(mm), total(sc)
    c = np.where(den > scl, num / np.where(den > 0, den, 1.0), 0.0)
    return Germano(lm=lm, mm=mm, alpha2=alpha2, raw=c, c=np.clip(c, 0.0, CD_MAX))
