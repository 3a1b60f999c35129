"""The complete output of the generator: everything SPHysicsgen2D writes for the solver."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..legacy.indat import Indat
from ..legacy.normals import Normals
from ..legacy.objects import FloatingBodies, Gate, Matlabin, Obstacle, TsunamiLandslide, Wavemaker
from ..particles import ParticleSet


@dataclass
class Generated:
    """A generated case (docs/spec/formats.md §inputs).

    Attributes
    ----------
    indat
        The 47 INDAT values.
    particles
        IPART, in index order, with ``nbf``, ``nbfm`` and ``nb`` set.
    normals
        ``NORMALS.init`` (iBC = 1), else ``None``.
    wavemaker, gate, obstacle, floating_bodies, tsunami, matlabin
        The object files; the paddle and gate particle ranges (1-based) and motion
        parameters are in ``wavemaker`` and ``gate``.
    paddle_file
        The type-3 paddle motion file the case names (to be copied next to INDAT), else ``None``.
    warnings
        The warnings of :func:`~pysph_driver.casefile.validate_case`.
    wedge_file
        The wedge's motion table ``Benchmark_4_run30.txt`` found beside the case file (to be
        copied next to INDAT; the solver reads it), else ``None``.
    wedge_positions
        ``Benchmark_4_initialPositions.dat`` (x, z of the wedge particles), else ``""``.
    """

    indat: Indat
    particles: ParticleSet
    normals: Normals | None
    wavemaker: Wavemaker
    gate: Gate
    obstacle: Obstacle
    floating_bodies: FloatingBodies
    tsunami: TsunamiLandslide
    matlabin: Matlabin
    paddle_file: Path | None = None
    warnings: tuple[str, ...] = ()
    wedge_file: Path | None = None
    wedge_positions: str = ""
