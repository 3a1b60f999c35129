"""Particle generator (the SPHYSICSgen2D stage): ``generate(case) -> (Indat, ParticleSet)``."""

from __future__ import annotations

from .core import check_overlap, generate

__all__ = ["check_overlap", "generate"]
