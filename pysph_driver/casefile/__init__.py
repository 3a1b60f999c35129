"""SPHysics 2-D case files: typed model, parser, renderer and validation.

Public API
----------
parse_case_file(path) -> Case
parse_case_text(text, filename="<string>") -> Case
render_case(case) -> str
validate_case(case) -> list[str]
"""

from __future__ import annotations

from .grammar import parse_case_file, parse_case_text
from .model import (
    BeachGeometry,
    BoxGeometry,
    Case,
    Drop,
    ExternalGeometry,
    Fill,
    FloatingBody,
    Gate,
    Numerics,
    Obstacle,
    ParticleList,
    RunControl,
    SolitaryWave,
    Trapezoid,
    Wall,
    WaveComponent,
    Wavemaker,
    Wedge,
)
from .render import render_case
from .validate import validate_case

__all__ = [
    "BeachGeometry",
    "BoxGeometry",
    "Case",
    "Drop",
    "ExternalGeometry",
    "Fill",
    "FloatingBody",
    "Gate",
    "Numerics",
    "Obstacle",
    "ParticleList",
    "RunControl",
    "SolitaryWave",
    "Trapezoid",
    "Wall",
    "WaveComponent",
    "Wavemaker",
    "Wedge",
    "parse_case_file",
    "parse_case_text",
    "render_case",
    "validate_case",
]
