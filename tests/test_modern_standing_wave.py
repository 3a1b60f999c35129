"""The standing wave with ``--numerics modern``: a CI-sized version of validation/modern_scheme.

The channel of `pysph_driver.standing_wave` (L = 2.48 m, h = 0.34 m, T = 1.51 s, a = 0.03 m)
at dx = 0.04 m (61 x 8 fluid particles) for 1.5 periods, Wendland kernel at h = 1.3 sqrt(2) dx,
dynamic-boundary bed, with the modern preset (density diffusion, corrected pressure
gradient, laminar nu = 1e-6, no filter, no XSPH). Measured (2026-12-18): amplitude 1.001 at
T/2 and 0.951 at T (the last half-period maximum before 2.3 s; 4.96 % per period from the fit),
period 0.994 of linear dispersion; the same channel with the repulsive bed loses 25.5 % per
period (0.737 at T), the SPHysics set with Wendland and Shepard on the repulsive bed 21 %
(validation/standing_wave/README.md), and the same dynamic bed without the modern pieces
(XSPH on) 2.5 %: at this resolution the preset's gain over that is the period, not the
amplitude (validation/modern_scheme/README.md).

Tolerances: amplitude at T between 0.92 (a regression that adds 2 % per period fails;
the repulsive bed's 0.74 fails by far) and 1.0 + 0.02 (energy cannot grow; 0.02 for the
projection's noise at this resolution); the period within 2 % of linear (the same bed
without the modern pieces, XSPH on, gives 0.967 at this dx and fails: the corrected
gradient removes most of the dispersion error).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.numerics import MODERN
from pysph_driver.standing_wave import StandingWaveCase, run_standing_wave

CASE = StandingWaveCase(
    dx=0.04, kernel=5, h_coefficient=1.3, density_filter=0, viscosity=2, boundary=2, overrides=MODERN
)


@pytest.fixture(scope="module")
def modern():
    return run_standing_wave(CASE, tmax=2.3)


@pytest.mark.slow
def test_modern_standing_wave_keeps_its_amplitude(modern) -> None:
    last = modern.peaks[-1]
    assert modern.peak_times[-1] == pytest.approx(modern.period_theory, rel=0.1)
    assert 0.92 < last < 1.02, modern.peaks


@pytest.mark.slow
def test_modern_standing_wave_period(modern) -> None:
    assert modern.period_sph == pytest.approx(modern.period_theory, rel=0.02)
    assert np.all(np.isfinite(modern.amplitude))
