"""Comparisons of generator output with the original SPHYSICSgen2D files.

Shared by the generator tests (formerly defined in ``tests/test_generator_beach.py``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest


def same(a: object, b: object) -> bool:
    """Equal dataclasses / tuples, floats within 1e-6 relative (the files print 9 digits)."""
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        return type(a) is type(b) and all(
            same(getattr(a, f.name), getattr(b, f.name))
            for f in dataclasses.fields(a)  # type: ignore[arg-type]
        )
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        return a == pytest.approx(b, rel=1e-6, abs=1e-30)
    return a == b


def read_ipart(path: Path) -> np.ndarray:
    return np.genfromtxt(path, delimiter=[16] * 7, dtype=np.float64)
