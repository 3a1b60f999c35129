"""Linear standing wave in a periodic channel (`pysph_driver.experiments.standing_wave`).

The wave (L = 2.48 m, h = 0.34 m, kh = 0.86, a = 0.03 m, dx = 0.02 m) is followed for one
and a half periods with the least dissipative SPHysics option set (Wendland kernel,
h = 1.3 sqrt(2) dx; validation/standing_wave). Measured: amplitude 0.993, 0.943, 0.914 at
T/2, T, 3T/2 (gamma = 0.04 1/s fitted over this window), where the quadratic kernel of SF2005.txt
gives 0.956, 0.831, 0.724. Tolerances: the period within 4 % of linear dispersion (the
kernel-smoothed surface and bed shift it by 1-2 %); the amplitude after 3T/2 above 0.85
(the quadratic kernel's 0.72 fails, and so would any regression that nearly doubles the
loss) and below 1 (energy cannot grow).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_text
from pysph_driver.experiments.standing_wave import StandingWaveCase, dispersion, run_standing_wave
from pysph_driver.generator import generate_all


@pytest.fixture(scope="module")
def wendland():
    return run_standing_wave(StandingWaveCase(kernel=5, h_coefficient=1.3), tmax=3.2)


def test_dispersion_relation() -> None:
    omega, cg = dispersion(2.48, 0.34)
    k = 2 * np.pi / 2.48
    assert omega**2 == pytest.approx(9.81 * k * np.tanh(k * 0.34), rel=1e-12)
    assert 0.5 * omega / k < cg < omega / k  # intermediate depth


def test_case_is_one_wavelength_periodic_channel() -> None:
    text = StandingWaveCase(dx=0.04).case_text()
    assert "1,0,0" in text and "2.44,0.64" in text


def test_sound_coefficient_sets_the_tait_b() -> None:
    # B = coef^2 rho0 g h_SWL / gamma (generator): doubling coef multiplies B by 4.
    cases = [StandingWaveCase(dx=0.04, sound_coefficient=c) for c in (10.0, 20.0)]
    b = [generate_all(parse_case_text(case.case_text(), "sw")).indat.B for case in cases]
    assert b[0] == pytest.approx(100 * 1000.0 * 9.81 * 0.34 / 7, rel=1e-12)
    assert b[1] == pytest.approx(4 * b[0], rel=1e-12)


@pytest.mark.slow
def test_standing_wave_starts_as_the_mode(wendland) -> None:
    assert wendland.amplitude[0] == 1.0
    assert wendland.n_fluid == 123 * 17


@pytest.mark.slow
def test_standing_wave_period_follows_linear_dispersion(wendland) -> None:
    assert wendland.period_sph == pytest.approx(wendland.period_theory, rel=0.04)


@pytest.mark.slow
def test_standing_wave_damping_is_bounded(wendland) -> None:
    # t = 0, T/2, T, 3T/2 (and 2T since the periodic floor no longer doubles x = 0 and x = N dx)
    assert wendland.peaks.size >= 4
    assert np.all(np.diff(wendland.peaks) < 0.0)
    assert 0.85 < wendland.peaks[3] < 1.0
    assert 0.0 < wendland.gamma < 0.1
    assert wendland.loss_per_period == pytest.approx(1 - np.exp(-wendland.gamma * wendland.period_theory))
