"""The Martin & Moyce (1952) dam-break comparison: column width and the best time shift.

Shared by the dam-break and Riemann-SPH tests (formerly defined in ``tests/test_dambreak.py``).
"""

from __future__ import annotations

import numpy as np

A = 0.1  # column width of inputs/dambreak.txt (m), the length unit of Martin & Moyce's Z and T


def best_shift(t: np.ndarray, z: np.ndarray, exp: np.ndarray) -> tuple[float, float]:
    window = (exp[:, 0] >= 1.4) & (exp[:, 0] <= 3.0)
    best = (0.0, np.inf)
    for shift in np.arange(0.0, 0.5001, 0.01):
        z_sim = np.interp(exp[window, 0] - shift, t, z)
        err = np.max(np.abs(z_sim - exp[window, 1]) / exp[window, 1])
        if err < best[1]:
            best = (float(shift), float(err))
    return best
