"""The standing wave with ``--numerics modern``: a CI-sized version of validation/modern_scheme.

The channel of `pysph_driver.experiments.standing_wave` (L = 2.48 m, h = 0.34 m, T = 1.51 s, a = 0.03 m)
at dx = 0.04 m (61 x 8 fluid particles) for 1.5 periods, Wendland kernel at h = 1.3 sqrt(2) dx,
dynamic-boundary bed, with the modern preset (density diffusion, corrected pressure
gradient, laminar nu = 1e-6, no filter; XSPH as the case, eps = 0.5). Measured (2026-12-18):
amplitude 1.006 at T/2 and 0.984 at T (the last half-period maximum before 2.3 s; 1.6 % per
period from the fit), period 1.000 of linear dispersion. The same channel loses 5.0 % per
period (0.951 at T) with XSPH off, 2.5 % (period 0.967) on the same bed without the modern
pieces, 25.5 % (0.737 at T) with the preset over the repulsive bed, and the SPHysics set with
Wendland and Shepard over the repulsive bed 21 % (validation/standing_wave/README.md).

Tolerances: amplitude at T between 0.95 (a regression that adds 2 % per period fails, and so
do the XSPH-off and repulsive-bed variants) and 1.0 + 0.02 (energy cannot grow; 0.02 for the
projection's noise at this resolution); the period within 1.5 % of linear (the same bed
without the modern pieces, 0.967, fails: the corrected gradient removes the dispersion error).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.experiments.standing_wave import StandingWaveCase, run_standing_wave
from pysph_driver.solver.numerics import MODERN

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
    assert 0.95 < last < 1.02, modern.peaks


@pytest.mark.slow
def test_modern_standing_wave_period(modern) -> None:
    assert modern.period_sph == pytest.approx(modern.period_theory, rel=0.015)
    assert np.all(np.isfinite(modern.amplitude))
