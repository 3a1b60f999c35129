"""Particle generator (the SPHYSICSgen2D stage).

``generate_all(case) -> Generated`` (INDAT, IPART, NORMALS.init and the object
files); ``generate(case) -> (Indat, ParticleSet)``.
"""

from __future__ import annotations

from .core import check_generator_supported, check_overlap, generate, generate_all, generator_refusals
from .result import Generated

__all__ = [
    "Generated",
    "check_generator_supported",
    "check_overlap",
    "generate",
    "generate_all",
    "generator_refusals",
]
