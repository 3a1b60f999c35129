"""Incident/reflected separation (`pysph_driver.analysis.reflection`) on synthetic gauge records.

The records are the sum of an incident and a reflected linear wave of known amplitudes and
phases (T = 1.5 s, h = 0.34 m: the wavemaker flume's), sampled like the PART files (every
0.05 s) over whole periods. Without noise the two-gauge (Goda & Suzuki) and three-gauge
least-squares (Mansard & Funke) answers are exact to round-off (1e-9 tolerance); with second
and third harmonics, a mean level and 2 % white noise they are within 2 % of the amplitudes
(the noise's projection on one harmonic over 8 periods of 30 samples is ~0.5 % of A_I).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.analysis import ReflectionSplit, harmonic_amplitude, separate_reflection

PERIOD = 1.5
OMEGA = 2 * np.pi / PERIOD
K = 2.5534752512581385  # omega^2 = g k tanh(k h), h = 0.34 m
LENGTH = 2 * np.pi / K
A_I = 0.04 * np.exp(0.7j)
A_R = 0.012 * np.exp(-2.1j)


def _records(x: np.ndarray, k: complex = K, noise: float = 0.0, extras: bool = False) -> tuple:
    t = np.arange(0.0, 8 * PERIOD, 0.05)
    phase_x = 1j * k * (x - x[0])
    c = A_I * np.exp(phase_x) + A_R * np.exp(-phase_x)
    eta = np.real(c[None, :] * np.exp(-1j * OMEGA * t)[:, None])
    if extras:
        eta += 0.003 + 0.006 * np.cos(2 * OMEGA * t[:, None] - 2 * K * x[None, :] + 0.3)
        eta += 0.002 * np.sin(3 * OMEGA * t[:, None] - 3 * K * x[None, :])
    rng = np.random.default_rng(16)
    eta += noise * abs(A_I) * rng.standard_normal(eta.shape)
    return t, eta


def test_harmonic_amplitude_convention() -> None:
    t = np.arange(0.0, 3 * PERIOD, 0.05)
    eta = 0.02 * np.cos(OMEGA * t) + 0.01 * np.sin(OMEGA * t) + 0.005 * np.cos(2 * OMEGA * t)
    assert harmonic_amplitude(t, eta, OMEGA) == pytest.approx(0.02 + 0.01j, abs=1e-12)


@pytest.mark.parametrize("spacing", [[0.0, 0.25], [0.0, 0.1, 0.25], [0.0, 0.1, 0.25, 0.4]])
def test_exact_on_clean_records(spacing: list[float]) -> None:
    x = 2.0 + LENGTH * np.array(spacing)
    t, eta = _records(x)
    split = separate_reflection(t, eta, x, OMEGA, K)
    assert isinstance(split, ReflectionSplit)
    assert split.incident == pytest.approx(A_I, abs=1e-9)
    assert split.reflected == pytest.approx(A_R, abs=1e-9)
    assert split.coefficient == pytest.approx(0.3, abs=1e-9)
    assert split.height_incident == pytest.approx(0.08, abs=1e-9)
    assert split.misfit < 1e-9


def test_reference_position_shifts_the_phases() -> None:
    x = LENGTH * np.array([1.0, 1.1, 1.25])
    t, eta = _records(x)
    split = separate_reflection(t, eta, x, OMEGA, K, x_ref=x[1])
    shift = np.exp(1j * K * (x[1] - x[0]))
    assert split.incident == pytest.approx(A_I * shift, abs=1e-9)
    assert split.reflected == pytest.approx(A_R / shift, abs=1e-9)


def test_noise_harmonics_and_mean() -> None:
    x = 2.0 + LENGTH * np.array([0.0, 0.1, 0.25])
    t, eta = _records(x, noise=0.02, extras=True)
    split = separate_reflection(t, eta, x, OMEGA, K)
    assert abs(split.incident - A_I) < 0.02 * abs(A_I)
    assert abs(split.reflected - A_R) < 0.02 * abs(A_I)
    assert split.coefficient == pytest.approx(0.3, abs=0.02)


def test_decaying_wave_with_complex_wavenumber() -> None:
    k = K + 0.05j  # about 27 % amplitude loss per wavelength
    x = 2.0 + LENGTH * np.array([0.0, 0.1, 0.25])
    t, eta = _records(x, k=k)
    split = separate_reflection(t, eta, x, OMEGA, k)
    assert split.coefficient == pytest.approx(0.3, abs=1e-9)
    assert split.misfit < 1e-9
    # with a real k the decay is not in the model: three gauges see the misfit
    assert separate_reflection(t, eta, x, OMEGA, K).misfit > 1e-3


def test_pure_incident_wave_gives_no_reflection() -> None:
    x = LENGTH * np.array([1.0, 1.1, 1.25])
    t = np.arange(0.0, 6 * PERIOD, 0.05)
    eta = 0.04 * np.cos(K * x[None, :] - OMEGA * t[:, None])
    assert separate_reflection(t, eta, x, OMEGA, K).coefficient < 1e-10


@pytest.mark.parametrize("spacing", [0.5, 1.0, 0.01])
def test_ill_conditioned_spacing_refused(spacing: float) -> None:
    x = 2.0 + LENGTH * np.array([0.0, spacing])
    t, eta = _records(x)
    with pytest.raises(ValueError, match="ill-conditioned"):
        separate_reflection(t, eta, x, OMEGA, K)


def test_bad_shapes_refused() -> None:
    t, eta = _records(np.array([0.0, 0.3]))
    with pytest.raises(ValueError, match="expected \\(n_t, 3\\)"):
        separate_reflection(t, eta, np.array([0.0, 0.3, 0.6]), OMEGA, K)
    with pytest.raises(ValueError, match="at least two gauges"):
        separate_reflection(t, eta[:, :1], np.array([0.0]), OMEGA, K)
