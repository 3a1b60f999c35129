"""The four SPHysics kernels (docs/spec/numerics.md §kernels; seed Eq. 3)."""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.solver.core import kernel_values

KERNELS = {1: "gaussian", 2: "quadratic", 3: "cubic", 5: "wendland"}
# The Gaussian is truncated at q = 2: its integral over the support is 1 - exp(-4), and its
# first gradient moment loses the boundary term 4 exp(-4) (W(2h) != 0); the others vanish at 2h.
CONTINUUM_MASS = {1: 1.0 - np.exp(-4.0), 2: 1.0, 3: 1.0, 5: 1.0}
GRADIENT_MOMENT = {1: 1.0 - 5.0 * np.exp(-4.0), 2: 1.0, 3: 1.0, 5: 1.0}


def lattice_sum(i_kernel: int, h: float, dx: float, offset: tuple[float, float]) -> tuple[float, np.ndarray]:
    """Zeroth moment sum_j V_j W_ij and first-moment matrix sum_j V_j (r_j - r_i) grad_i W_ij^T."""
    n = int(np.ceil(2 * h / dx)) + 2
    ii, kk = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    rx = (offset[0] - ii * dx).ravel()
    rz = (offset[1] - kk * dx).ravel()
    w, gx, gz = kernel_values(i_kernel, h, rx, rz)
    vol = dx * dx
    m1 = np.array([[np.sum(-rx * gx), np.sum(-rx * gz)], [np.sum(-rz * gx), np.sum(-rz * gz)]]) * vol
    return float(np.sum(w) * vol), m1


@pytest.mark.parametrize("i_kernel", KERNELS)
@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.31, 0.77)])
def test_zeroth_moment_on_a_lattice(i_kernel: int, offset: tuple[float, float]) -> None:
    # At h/dx = 3 the lattice sum is a resolved quadrature of the kernel's integral: within
    # 0.5 % of the continuum value for every kernel. (The quadratic kernel has a cusp at q = 0
    # and the Gaussian a jump at q = 2, so their lattice sums converge only slowly in h/dx.)
    dx = 1.0
    s, _ = lattice_sum(i_kernel, 3.0 * dx, dx, (offset[0] * dx, offset[1] * dx))
    assert s == pytest.approx(CONTINUUM_MASS[i_kernel], rel=5e-3)


@pytest.mark.parametrize("i_kernel", KERNELS)
def test_zeroth_moment_at_sphysics_resolution(i_kernel: int) -> None:
    # h = 0.92*sqrt(2)*dx (the SPHysics 2-D coefficient) is coarse: the sum is within 1.2 %
    # for the Gaussian, cubic and Wendland kernels and 5 % for the quadratic (its cusp at q = 0).
    dx = 0.01
    s, _ = lattice_sum(i_kernel, 0.92 * np.sqrt(2.0) * dx, dx, (0.0, 0.0))
    assert s == pytest.approx(CONTINUUM_MASS[i_kernel], rel=5e-2 if i_kernel == 2 else 1.2e-2)


@pytest.mark.parametrize("i_kernel", KERNELS)
def test_first_moment_of_the_gradient_is_identity(i_kernel: int) -> None:
    # sum_j V_j (r_j - r_i) grad_i W^T -> +I (integration by parts): the gradient is consistent
    # with W. At h/dx = 3 the quadrature error is below 1 %.
    dx = 1.0
    _, m1 = lattice_sum(i_kernel, 3.0 * dx, dx, (0.13, 0.41))
    np.testing.assert_allclose(m1, GRADIENT_MOMENT[i_kernel] * np.eye(2), atol=1e-2)


@pytest.mark.parametrize("i_kernel", KERNELS)
def test_gradient_equals_central_difference(i_kernel: int) -> None:
    h = 0.013
    rng = np.random.default_rng(i_kernel)
    q = rng.uniform(0.05, 1.95, 400)
    q = q[np.abs(q - 1.0) > 1e-3]  # the cubic spline's second derivative jumps at q = 1
    theta = rng.uniform(0, 2 * np.pi, q.size)
    rx, rz = q * h * np.cos(theta), q * h * np.sin(theta)
    _, gx, gz = kernel_values(i_kernel, h, rx, rz)
    e = 1e-6 * h
    wxp, _, _ = kernel_values(i_kernel, h, rx + e, rz)
    wxm, _, _ = kernel_values(i_kernel, h, rx - e, rz)
    wzp, _, _ = kernel_values(i_kernel, h, rx, rz + e)
    wzm, _, _ = kernel_values(i_kernel, h, rx, rz - e)
    fdx = (wxp - wxm) / (2 * e)
    fdz = (wzp - wzm) / (2 * e)
    scale = np.max(np.hypot(gx, gz))
    # central difference error O(e^2 W''') plus round-off W/e * 1e-16: far below 1e-6 of the scale
    np.testing.assert_allclose(gx, fdx, atol=1e-6 * scale)
    np.testing.assert_allclose(gz, fdz, atol=1e-6 * scale)


@pytest.mark.parametrize("i_kernel", KERNELS)
def test_compact_support_at_2h(i_kernel: int) -> None:
    h = 0.02
    q = np.array([2.0, 2.0 + 1e-12, 2.5, 10.0])
    w, gx, gz = kernel_values(i_kernel, h, q * h, np.zeros_like(q))
    assert np.all(w == 0) and np.all(gx == 0) and np.all(gz == 0)
    qin = np.linspace(0.0, 1.999, 50)
    win, gxin, _ = kernel_values(i_kernel, h, qin * h, np.zeros_like(qin))
    assert np.all(win > 0)
    assert np.all(np.diff(win) < 0)  # monotonically decreasing
    assert np.all(gxin[1:] < 0)  # pointing towards the centre for r along +x


def test_quadratic_kernel_is_seed_equation_3() -> None:
    h = 0.05
    q = np.array([0.0, 0.5, 1.0, 1.5])
    w, _, _ = kernel_values(2, h, q * h, np.zeros_like(q))
    np.testing.assert_allclose(w, 3 / (2 * np.pi * h * h) * (1 - q + q * q / 4), rtol=1e-14)


def test_invalid_kernel_is_an_error() -> None:
    from pysph_driver.errors import SolverError

    with pytest.raises(SolverError, match="invalid kernel 4"):
        kernel_values(4, 0.1, np.zeros(1), np.zeros(1))
