"""Eulerian gauges sampled from one particle frame: the single code path.

:class:`GaugeSampler` is used both in-situ during a run and by
:func:`pysph_driver.run.convert.convert_run`.

Free-surface elevation
----------------------
A vertical scan line above each gauge (spacing ``dz/4``) is sampled with the
kernel sum ``S(z) = sum_j V_j W(r - r_j)`` over fluid particles (V_j = m_j/rho_j).
Going up from the bed, the first level where S drops below ``threshold`` (0.5,
as DualSPHysics' GaugeSWL does) after having been wet is found and the crossing
interpolated linearly between the last wet and the first dry level.

Bias and its calibration: S is the discrete approximation of the integral of W
over the fluid, which is 0.5 where the support is half filled. With each
particle owning a dx x dz cell, that is about half a row spacing *above* the top
particle row. The SPHysics convention is that the still-water level is the top
fluid row (SPHysicsgen fills ``ZMin .. ZMax`` and calls ZMax the depth; the first
row sits one dz above the wall line, so the fluid volume per unit width equals
ZMax above the wall). The sampler therefore subtracts a calibration offset,
computed once per run by applying the same scan to a flat still lattice with
the run's dx, dz, h, kernel and lattice type (``surface_offset``, about
``-dz/2``), so that a still lattice reads its top row exactly.
``eta = z_surface - still_water_level``. Residual errors are O(dz/10) for
slopes of linear waves; NaN marks a dry gauge (never wet) or a surface above
the scan top.

Profiles
--------
u, w, p and vorticity on fixed levels ``z`` (from ``min(bed) + 1.5 h`` to
``max(vlz, SWL + max depth)`` in steps of ``dz/2`` by default) by Shepard
interpolation over the fluid particles; levels below ``bed + 1.5 h`` of a gauge
or with a kernel sum below the threshold (in air) are NaN, never 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import GaugeError
from ..options import Lattice
from ..particles import ParticleSet
from .bed import bed_elevation
from .definitions import Gauge
from .interpolation import kernel_sum_and_averages, surface_crossing, vorticity_at
from .neighbours import CellGrid

__all__ = ["PROFILE_FIELDS", "GaugeSampler", "SamplerParams", "surface_offset"]

FloatArray = NDArray[np.float64]

PROFILE_FIELDS: tuple[str, ...] = ("u", "w", "p", "vorticity")
"""Names of the ``(gauge, z)`` arrays of :meth:`GaugeSampler.sample`."""


@dataclass(frozen=True)
class SamplerParams:
    """The run parameters gauges need (names as in INDAT)."""

    dx: float
    dz: float
    h: float
    i_kernel: int
    h_SWL: float
    vlx: float
    vlz: float
    lattice: int = 1

    @classmethod
    def from_any(cls, params: Any) -> SamplerParams:
        """Build from a :class:`SamplerParams`, an ``Indat``, an object with those attributes or a mapping."""
        if isinstance(params, SamplerParams):
            return params
        get: Callable[..., Any] = (
            params.get if isinstance(params, Mapping) else lambda k, d=None: getattr(params, k, d)
        )
        try:
            return cls(
                dx=float(get("dx")),
                dz=float(get("dz")),
                h=float(get("h")),
                i_kernel=int(get("i_kernel")),
                h_SWL=float(get("h_SWL")),
                vlx=float(get("vlx")),
                vlz=float(get("vlz")),
                lattice=int(get("lattice", 1) or 1),
            )
        except TypeError as exc:
            raise TypeError(f"gauge parameters need dx, dz, h, i_kernel, h_SWL, vlx, vlz: {exc}") from None


def _lattice(params: SamplerParams, ncol: int, nrow: int) -> tuple[FloatArray, FloatArray, float, float]:
    """A flat still lattice: (x, z, particle area, top-row z), rows at dz, 2 dz, ... (SPHysics layout)."""
    dx, dz = params.dx, params.dz
    xg, zg = np.meshgrid((np.arange(-ncol, ncol) + 0.5) * dx, (np.arange(nrow) + 1.0) * dz, indexing="ij")
    x, z, area = xg.ravel(), zg.ravel(), dx * dz
    # body-centred: a second sub-lattice offset by (dx/2, dz/2), below the top row
    if params.lattice == Lattice.BCC:
        keep = zg.ravel() < zg.max()
        x = np.concatenate([x, x[keep] + 0.5 * dx])
        z = np.concatenate([z, z[keep] + 0.5 * dz])
        area *= 0.5
    return x, z, area, float(zg.max())


def surface_offset(params: SamplerParams, threshold: float = 0.5, dz_scan: float | None = None) -> float:
    """Calibration added to the kernel-sum crossing so a flat still lattice reads its top row.

    The same scan as :meth:`GaugeSampler.sample` is applied to a flat lattice
    (the run's dx, dz, h, kernel, lattice type; deep and wide compared with 2h)
    at four gauge positions across a column spacing; the result is the mean of
    ``z_top_row - z_crossing`` (about ``-dz/2``).
    """
    h, dz = params.h, params.dz
    dz_scan = dz / 4 if dz_scan is None else dz_scan
    nrow = math.ceil(3 * h / dz) + 3
    ncol = math.ceil(3 * h / params.dx) + 2
    x, z, area, top = _lattice(params, ncol, nrow)
    grid = CellGrid(x, z, 2 * h)
    zs = np.arange(top - 2 * h, top + 2 * h + dz_scan, dz_scan)
    gx = np.array([0.0, 0.25, 0.5, 0.75]) * params.dx
    px, pz = np.meshgrid(gx, zs, indexing="ij")
    s, _ = kernel_sum_and_averages(grid, np.full(x.size, area), {}, px, pz, params.i_kernel, h)
    crossing = surface_crossing(s, zs, np.ones_like(s, dtype=bool), threshold)
    return float(top - np.mean(crossing))


class GaugeSampler:
    """Samples eta, bed and velocity/pressure/vorticity profiles at gauges from particle frames.

    Parameters
    ----------
    gauges
        The gauges (positions x [m] along the flume).
    params
        Run parameters: an ``Indat``, a :class:`SamplerParams`, or anything
        with ``dx, dz, h, i_kernel, h_SWL, vlx, vlz`` (and optionally ``lattice``).
    reference
        A frame giving the fixed boundary particles for the bed (normally the first).
    still_water_level
        z of the still water [m]; default ``params.h_SWL``.
    z_levels
        Profile levels [m]; default from ``min(bed) + 1.5 h`` to ``z_top`` in steps of ``dz_profile``.
    z_top
        Top of the profiles and of the eta scan; default ``max(vlz, SWL + max still-water depth)``.
    dz_profile, dz_scan
        Profile spacing (default dz/2) and eta scan spacing (default dz/4).
    threshold
        Kernel-sum wet/dry threshold (0.5).

    Attributes
    ----------
    names, x, bed, still_water_depth, z, profile_valid, surface_offset
    """

    def __init__(
        self,
        gauges: Sequence[Gauge],
        params: Any,
        reference: ParticleSet,
        *,
        still_water_level: float | None = None,
        z_levels: Sequence[float] | FloatArray | None = None,
        z_top: float | None = None,
        dz_profile: float | None = None,
        dz_scan: float | None = None,
        threshold: float = 0.5,
    ) -> None:
        if not gauges:
            raise ValueError("at least one gauge is needed")
        p = SamplerParams.from_any(params)
        self.params = p
        self.gauges = list(gauges)
        self.names = [g.name for g in self.gauges]
        if len(set(self.names)) != len(self.names):
            dup = sorted({n for n in self.names if self.names.count(n) > 1})
            raise GaugeError(f"duplicate gauge names: {', '.join(dup)}")
        self.x = np.array([g.x for g in self.gauges], dtype=np.float64)
        self.threshold = float(threshold)
        self.still_water_level = float(p.h_SWL if still_water_level is None else still_water_level)
        self.bed = bed_elevation(reference, self.x, p.dx, p.h)
        missing = [n for n, b in zip(self.names, self.bed, strict=True) if not np.isfinite(b)]
        if missing:
            xb = reference.x[: reference.nb] if reference.nb else reference.x
            where = ", ".join(
                f"{n} (x = {g.x:g} m)" for n, g in zip(self.names, self.gauges, strict=True) if n in missing
            )
            raise GaugeError(
                f"gauge(s) outside the flume, with no bed below: {where}; the boundary "
                f"particles span x = {float(xb.min()):g} .. {float(xb.max()):g} m"
            )
        self.still_water_depth = self.still_water_level - self.bed
        top = max(p.vlz, self.still_water_level + max(float(self.still_water_depth.max()), 0.0))
        self.z_top = float(top if z_top is None else z_top)
        if z_levels is None:
            step = p.dz / 2 if dz_profile is None else float(dz_profile)
            z0 = float(self.bed.min()) + 1.5 * p.h
            self.z = z0 + step * np.arange(int(np.floor((self.z_top - z0) / step + 1e-9)) + 1)
        else:
            self.z = np.asarray(z_levels, dtype=np.float64)
        if self.z.ndim != 1 or self.z.size == 0 or np.any(np.diff(self.z) <= 0):
            raise ValueError("z_levels must be a non-empty increasing 1-D sequence")
        self.profile_valid = self.z[None, :] >= self.bed[:, None] + 1.5 * p.h - 1e-9
        self._dz_scan = p.dz / 4 if dz_scan is None else float(dz_scan)
        self._z_scan = np.arange(float(self.bed.min()), self.z_top + 2 * p.h, self._dz_scan)
        self._scan_valid = self._z_scan[None, :] >= self.bed[:, None] - 1e-9
        self.surface_offset = surface_offset(p, self.threshold, self._dz_scan)

    @property
    def n_gauges(self) -> int:
        """Number of gauges."""
        return self.x.size

    def sample(self, particles: ParticleSet) -> dict[str, FloatArray]:
        """Sample one frame.

        Returns
        -------
        dict
            ``eta`` (gauge,) [m] elevation above the still-water level;
            ``surface_z`` (gauge,) [m] free-surface height;
            ``u``, ``w`` [m/s], ``p`` [Pa], ``vorticity`` [1/s] and
            ``kernel_sum`` [1], each (gauge, z). NaN marks dry/invalid values.
        """
        p = self.params
        fluid = slice(particles.nb, None)
        x, z = particles.x[fluid], particles.z[fluid]
        vol = particles.mass[fluid] / particles.rho[fluid]
        ok = np.isfinite(x) & np.isfinite(z) & np.isfinite(vol) & (vol > 0)
        u, w, pr = particles.u[fluid][ok], particles.w[fluid][ok], particles.p[fluid][ok]
        x, z, vol = x[ok], z[ok], vol[ok]
        grid = CellGrid(x, z, 2 * p.h)
        n_g, n_z = self.n_gauges, self.z.size

        # free surface: kernel-sum scan
        sx, sz = np.meshgrid(self.x, self._z_scan, indexing="ij")
        s_scan, _ = kernel_sum_and_averages(grid, vol, {}, sx, sz, p.i_kernel, p.h)
        z_cross = surface_crossing(s_scan, self._z_scan, self._scan_valid, self.threshold)
        surface = z_cross + self.surface_offset

        # vorticity at the particles that can reach a profile point (|x - x_g| < 2h)
        xs = np.sort(self.x)
        k = np.searchsorted(xs, x)
        left, right = xs[np.clip(k - 1, 0, xs.size - 1)], xs[np.clip(k, 0, xs.size - 1)]
        near = np.minimum(np.abs(x - left), np.abs(x - right)) < 2 * p.h
        index = np.flatnonzero(near)
        omega = np.zeros(x.size)
        omega[index] = vorticity_at(grid, vol, u, w, index, p.i_kernel, p.h)

        # profiles: Shepard interpolation
        px, pz = np.meshgrid(self.x, self.z, indexing="ij")
        s, sums = kernel_sum_and_averages(
            grid, vol, {"u": u, "w": w, "p": pr, "vorticity": omega}, px, pz, p.i_kernel, p.h
        )
        wet = self.profile_valid & (s >= self.threshold)
        out: dict[str, FloatArray] = {"eta": surface - self.still_water_level, "surface_z": surface}
        with np.errstate(divide="ignore", invalid="ignore"):
            for name in PROFILE_FIELDS:
                out[name] = np.where(wet, sums[name] / s, np.nan).reshape(n_g, n_z)
        out["kernel_sum"] = np.where(self.profile_valid, s, np.nan)
        return out
