"""Incident and reflected waves from an array of gauges (Goda & Suzuki 1976; Mansard & Funke 1980).

A regular wave train of angular frequency omega and wavenumber k in a flume, measured at two
or more gauges at positions x_p along it, is the sum of a wave travelling towards +x (away
from the paddle: the incident wave) and one travelling towards -x (the reflected wave). With
the complex first-harmonic amplitude C_p of each gauge record, written so that
eta_p(t) = Re[C_p exp(-i omega t)] + (mean, higher harmonics),

    C_p = A_I exp(i k (x_p - x_ref)) + A_R exp(-i k (x_p - x_ref)),

where A_I and A_R are the complex amplitudes of the two waves at x_ref. Two gauges determine
them exactly (Goda & Suzuki 1976); three or more in the least-squares sense (Mansard & Funke
1980, who solve the same system per Fourier component). The reflection coefficient is
|A_R| / |A_I|. The system is singular where the gauge spacing is a multiple of half a
wavelength; Goda & Suzuki recommend 0.05 < dx/L < 0.45 for two gauges, Mansard & Funke
x12 = L/10 and L/6 < x13 < L/3 (x13 not L/5 or 3L/10) for three.

A complex k = k_r + i k_i describes a wave that decays as it travels (k_i > 0: the incident
wave decays towards +x and the reflected one towards -x), for a flume with damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["ReflectionSplit", "harmonic_amplitude", "separate_reflection"]


@dataclass(frozen=True)
class ReflectionSplit:
    """Incident and reflected first-harmonic waves at the reference position.

    Attributes
    ----------
    incident, reflected
        Complex amplitudes A_I, A_R at ``x_ref`` [m] (eta = Re[A exp(+-i k x - i omega t)]).
    x_ref
        Reference position [m].
    misfit
        RMS of the residual C_p - fit over the gauges, relative to the RMS of |C_p| (0 for two
        gauges; a few per cent where the record is a clean two-wave field).
    """

    incident: complex
    reflected: complex
    x_ref: float
    misfit: float

    @property
    def height_incident(self) -> float:
        """Incident wave height 2 |A_I| [m]."""
        return 2.0 * abs(self.incident)

    @property
    def height_reflected(self) -> float:
        """Reflected wave height 2 |A_R| [m]."""
        return 2.0 * abs(self.reflected)

    @property
    def coefficient(self) -> float:
        """Reflection coefficient |A_R| / |A_I|."""
        return abs(self.reflected) / abs(self.incident) if abs(self.incident) > 0 else float("nan")


def harmonic_amplitude(t: ArrayLike, eta: ArrayLike, omega: float, harmonics: int = 3) -> complex:
    """Complex first-harmonic amplitude C of a record, eta ~ Re[C exp(-i omega t)].

    Least squares with a mean and the harmonics 1..``harmonics`` of ``omega`` [rad/s] in the
    basis, so that over a window of whole periods the first harmonic is not biased by the
    others. NaN samples (a dry gauge) are left out.
    """
    t = np.asarray(t, dtype=float)
    eta = np.asarray(eta, dtype=float)
    ok = np.isfinite(t) & np.isfinite(eta)
    if ok.sum() < 2 * harmonics + 1:
        raise ValueError(f"harmonic_amplitude: {ok.sum()} valid samples, need {2 * harmonics + 1}")
    phase = omega * t[ok]
    basis = np.column_stack(
        [np.ones(phase.size)] + [f(m * phase) for m in range(1, harmonics + 1) for f in (np.cos, np.sin)]
    )
    coef = np.linalg.lstsq(basis, eta[ok], rcond=None)[0]
    return complex(coef[1], coef[2])


def separate_reflection(
    t: ArrayLike,
    eta: ArrayLike,
    x: ArrayLike,
    omega: float,
    k: complex,
    x_ref: float | None = None,
    harmonics: int = 3,
    min_singular: float = 0.2,
) -> ReflectionSplit:
    """Separate incident and reflected waves from gauges at ``x`` (two-gauge or least squares).

    Parameters
    ----------
    t
        Sample times [s], shape (n_t,); use a window of whole periods.
    eta
        Surface elevations [m], shape (n_t, n_gauges).
    x
        Gauge positions [m] along the flume (the incident wave travels towards +x).
    omega, k
        Angular frequency [rad/s] and wavenumber [1/m] (complex for a decaying wave).
    x_ref
        Where the amplitudes are given [m]; default the first gauge.
    harmonics
        Harmonics of ``omega`` fitted in time besides the first (`harmonic_amplitude`).
    min_singular
        Refuse an array whose system matrix, scaled by 1/sqrt(n_gauges), has a smallest singular
        value below this: 1 for an ideal spacing, 0 where the spacing is a multiple of L/2;
        two gauges give sqrt(1 - |cos k dx|), 0.22 at Goda & Suzuki's limits dx = 0.05 L and 0.45 L.

    Raises
    ------
    ValueError
        Fewer than two gauges, mismatched shapes, or a gauge spacing that makes the
        separation ill-conditioned.
    """
    x = np.asarray(x, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if eta.ndim != 2 or eta.shape[1] != x.size:
        raise ValueError(f"separate_reflection: eta has shape {eta.shape}, expected (n_t, {x.size})")
    if x.size < 2:
        raise ValueError(f"separate_reflection: expected at least two gauges, found {x.size}")
    ref = float(x[0] if x_ref is None else x_ref)
    c = np.array([harmonic_amplitude(t, eta[:, p], omega, harmonics) for p in range(x.size)])
    phase = 1j * complex(k) * (x - ref)
    matrix = np.column_stack([np.exp(phase), np.exp(-phase)])
    smallest = np.linalg.svd(matrix, compute_uv=False)[-1] / np.sqrt(x.size)
    if smallest < min_singular:
        raise ValueError(
            f"separate_reflection: gauge spacing ill-conditioned for k = {complex(k).real:.4g} 1/m "
            f"(smallest scaled singular value {smallest:.3f} < {min_singular}; spacings of "
            f"0.05-0.45 L, not near L/2)"
        )
    (a_i, a_r), *_ = np.linalg.lstsq(matrix, c, rcond=None)
    residual = c - matrix @ np.array([a_i, a_r])
    scale = np.sqrt(np.mean(np.abs(c) ** 2))
    misfit = float(np.sqrt(np.mean(np.abs(residual) ** 2)) / scale) if scale > 0 else 0.0
    return ReflectionSplit(incident=complex(a_i), reflected=complex(a_r), x_ref=ref, misfit=misfit)
