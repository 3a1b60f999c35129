"""SPH interpolation at Eulerian points: kernel sums, Shepard averages, vorticity.

All functions work on flat arrays of fluid particles and query points and use
:class:`~pysph_driver.gauges.neighbours.CellGrid` pair lists; kernel values come
from the Fortran kernels through :func:`pysph_driver.solver.core.kernel_values`.

Formulas (V_j = m_j / rho_j, W_ij = W(r_i - r_j, h), support 2h):

* kernel sum (the "normalised" or Shepard sum): ``S(r) = sum_j V_j W(r - r_j)``;
  ~1 inside the fluid, ~0.5 at the free surface, 0 in air;
* Shepard interpolation: ``f(r) = sum_j V_j f_j W(r - r_j) / S(r)``;
* vorticity at particles (seed paper, Makris, Memos & Krestenitis, Eq. 14,
  ``omega = dw/dx - du/dz``):
  ``omega_i = sum_j V_j [(w_j - w_i) dW_ij/dx_i - (u_j - u_i) dW_ij/dz_i]``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from .neighbours import CellGrid

__all__ = ["kernel_sum_and_averages", "surface_crossing", "vorticity_at"]

FloatArray = NDArray[np.float64]


def _kernel(
    i_kernel: int, h: float, rx: FloatArray, rz: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    from ..solver.core import kernel_values  # lazy: reading gauge files needs no compiled kernel

    if rx.size == 0:
        empty = np.zeros(0)
        return empty, empty, empty
    return kernel_values(i_kernel, h, rx, rz)


def kernel_sum_and_averages(
    grid: CellGrid,
    volume: FloatArray,
    fields: Mapping[str, FloatArray],
    px: FloatArray,
    pz: FloatArray,
    i_kernel: int,
    h: float,
) -> tuple[FloatArray, dict[str, FloatArray]]:
    """Kernel sum S and the unnormalised sums ``sum_j V_j f_j W`` at the points (px, pz).

    Parameters
    ----------
    grid
        Cell grid of the fluid particles (cell = 2h).
    volume
        V_j = m_j / rho_j of the grid's particles.
    fields
        Particle fields f_j to average (same order as the grid's particles).
    px, pz
        Query points [m].

    Returns
    -------
    S, sums
        ``S`` of shape ``px.shape``; ``sums[name]`` likewise. Divide by ``S``
        for the Shepard average.
    """
    shape = np.shape(px)
    m = int(np.size(px))
    pairs = grid.pairs(px, pz)
    w, _, _ = _kernel(i_kernel, h, pairs.rx, pairs.rz)
    vw = volume[pairs.particle] * w
    s = np.bincount(pairs.point, weights=vw, minlength=m).astype(np.float64, copy=False).reshape(shape)
    sums = {
        name: np.bincount(pairs.point, weights=vw * f[pairs.particle], minlength=m)
        .astype(np.float64, copy=False)
        .reshape(shape)
        for name, f in fields.items()
    }
    return s, sums


def vorticity_at(
    grid: CellGrid,
    volume: FloatArray,
    u: FloatArray,
    w: FloatArray,
    index: NDArray[np.intp],
    i_kernel: int,
    h: float,
) -> FloatArray:
    """SPH vorticity ``omega = dw/dx - du/dz`` [1/s] at the grid particles ``index``.

    ``omega_i = sum_j V_j [(w_j - w_i) dW/dx_i - (u_j - u_i) dW/dz_i]`` over the
    grid's particles (Eq. 14 of the seed paper); the gradient is taken with
    respect to ``r_i`` (``r = r_i - r_j``), so a shear ``u = S z`` gives
    ``omega = -S`` in the interior (counter-clockwise positive with x to the right and
    z up, i.e. minus the y-component of curl u). Near the free surface the kernel is
    truncated and the estimate is biased low, as in SPHysics' own vorticity output.
    """
    pairs = grid.pairs(grid.x[index], grid.z[index])
    _, gx, gz = _kernel(i_kernel, h, pairs.rx, pairs.rz)
    i = index[pairs.point]
    j = pairs.particle
    terms = volume[j] * ((w[j] - w[i]) * gx - (u[j] - u[i]) * gz)
    return np.bincount(pairs.point, weights=terms, minlength=index.size).astype(np.float64, copy=False)


def surface_crossing(s: FloatArray, z: FloatArray, valid: NDArray[np.bool_], threshold: float) -> FloatArray:
    """Height where the kernel sum first drops below ``threshold`` going up each scan line.

    Parameters
    ----------
    s
        Kernel sums, shape ``(n_lines, n_z)``, on the increasing levels ``z``.
    z
        Scan levels [m], shape ``(n_z,)``.
    valid
        ``(n_lines, n_z)``: levels to consider (those at or above the bed).
    threshold
        Wet/dry threshold of the kernel sum (0.5).

    Returns
    -------
    z_cross
        Linear interpolation between the last wet and the first dry level above
        the first wet level; NaN where the line is never wet (dry gauge) or never
        dry again (surface above the scan top).
    """
    n_lines, n_z = s.shape
    wet = (s >= threshold) & valid
    any_wet = wet.any(axis=1)
    k0 = np.argmax(wet, axis=1)
    above = np.arange(n_z)[None, :] > k0[:, None]
    dry_after = ~wet & above & valid
    has_dry = dry_after.any(axis=1)
    k1 = np.maximum(np.argmax(dry_after, axis=1), 1)
    rows = np.arange(n_lines)
    s_wet, s_dry = s[rows, k1 - 1], s[rows, k1]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.clip((s_wet - threshold) / (s_wet - s_dry), 0.0, 1.0)
    z_cross = z[k1 - 1] + frac * (z[k1] - z[k1 - 1])
    return np.where(any_wet & has_dry, z_cross, np.nan)
