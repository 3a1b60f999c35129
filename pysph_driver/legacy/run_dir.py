"""A SPHysics run directory: INDAT + PART_#### files, with times from DT (docs/spec/formats.md §PART,
docs/spec/formats.md §DT)."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import LegacyFormatError
from ..particles import ParticleSet
from .indat import Indat, read_indat
from .objects import read_floating_bodies
from .particles_io import read_particle_file
from .text_outputs import DtLog, read_dt

__all__ = ["RunDirectory", "find_part_files", "read_run_directory"]

_PART_RE = re.compile(r"^PART_(\d{4,})$")
_DETPART_RE = re.compile(r"^DETPART_(\d{4,})$")


def _numbered(directory: str | os.PathLike[str], pattern: re.Pattern[str]) -> list[Path]:
    found = [
        (int(m.group(1)), p)
        for p in Path(directory).iterdir()
        if (m := pattern.match(p.name)) and p.is_file()
    ]
    return [p for _, p in sorted(found)]


def find_part_files(directory: str | os.PathLike[str]) -> list[Path]:
    """Return the ``PART_####`` files of ``directory`` in numeric order (``PART_0001`` first).

    ``DETPART_####``, ``EPART`` and names with a suffix (``PART_0001.vtu``) are not included.
    """
    return _numbered(directory, _PART_RE)


@dataclass
class RunDirectory:
    """The contents of a SPHysics run directory.

    Attributes
    ----------
    indat : the run's parameters
    frames : ``(time, particles)`` for PART_0001, PART_0002, ... in order; the
        time is that of DT data line k for PART_k
    dt : the whole DT log
    epart : the final state (EPART) if present
    epart_time : its time: the last DT line, when DT has exactly one line more
        than the highest PART number (else ``None``)
    part_files : the PART files, in the order of ``frames``
    """

    indat: Indat
    frames: list[tuple[float, ParticleSet]]
    dt: DtLog
    epart: ParticleSet | None
    epart_time: float | None
    part_files: list[Path]

    @property
    def times(self) -> list[float]:
        """Times of the PART frames [s]."""
        return [t for t, _ in self.frames]


def read_run_directory(directory: str | os.PathLike[str]) -> RunDirectory:
    """Read INDAT, DT and every PART_#### (and EPART) of a SPHysics run directory.

    Particle counts come from INDAT (``np``, ``nb``, ``nbf``) and ``nbfm``
    from ``Floating_Bodies.txt`` when present. DT data line k gives the time
    of PART_k (docs/spec/formats.md §DT).

    Raises
    ------
    LegacyFormatError
        For any malformed file; when DT has fewer data lines than there are
        PART files; or when DETPART files exist (DT then interleaves PART and
        DETPART lines and times cannot be assigned reliably).
    FileNotFoundError
        If INDAT or DT is missing.
    """
    d = Path(directory)
    indat = read_indat(d / "INDAT")
    dt = read_dt(d / "DT")
    if _numbered(d, _DETPART_RE):
        raise LegacyFormatError(
            d / "DT", 0, "DETPART files present: DT lines cannot be matched to PART files"
        )
    nbfm = None
    fb_path = d / "Floating_Bodies.txt"
    if fb_path.is_file():
        nbfm = read_floating_bodies(fb_path).nbfm
    parts = find_part_files(d)
    numbers = [int(_PART_RE.match(p.name).group(1)) for p in parts]  # type: ignore[union-attr]
    last = numbers[-1] if numbers else 0
    if len(dt) < last:
        raise LegacyFormatError(
            d / "DT", len(dt) + 2, f"DT has {len(dt)} data lines, too few for PART_{last:04d}"
        )

    def read(path: Path) -> ParticleSet:
        return read_particle_file(path, indat.nb, indat.nbf, n_particles=indat.np, nbfm=nbfm)

    frames = [(float(dt.time[k - 1]), read(p)) for k, p in zip(numbers, parts, strict=True)]
    epart = read(d / "EPART") if (d / "EPART").is_file() else None
    epart_time = float(dt.time[last]) if epart is not None and len(dt) == last + 1 else None
    return RunDirectory(indat, frames, dt, epart, epart_time, parts)
