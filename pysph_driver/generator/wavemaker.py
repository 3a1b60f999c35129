"""Wavemaker paddles at their initial positions (docs/spec/motion.md §paddles, docs/spec/formats.md §objects).

* piston (type 1): ``x = X_PaddleCentre``;
* piston-flap (type 2): full extension,
  ``x(z) = X_PaddleCentre + 0.5 stroke (1 + (z - paddle_SWL) / (paddle_SWL + flap_length))``;
* prescribed piston (type 3): ``x`` of the first row of the motion table.

iBC = 1: one column ``(x(z), k dz)`` for ``k = nint(ZZmin/dz)..nint(ZZmax/dz)``, a chain
whose pointers run downwards (``i_minus1 = i + 1``) so its normal points into
the fluid (+x), as in the Case3 NORMALS.init. iBC = 2: two staggered columns,
``(x(z), k dz)`` for ``k dz > ZZmin`` and ``(x(z) + dx/2, (k + 1/2) dz)`` for
``(k + 1/2) dz <= ZZmax``. Fluid is kept only where ``x > x(z) + dx/2``.

The per-frequency value of the case file is the amplitude ``A_wavemaker(n)`` for
a piston and the full ``stroke`` otherwise (then ``A_wavemaker`` stays 0, as in
the Case3 ``wavemaker`` file); ``X_PaddleStart = stroke / 2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Case, Wavemaker
from ..errors import CaseFileError
from ..legacy import objects as legacy
from ..options import BoundaryCondition, PaddleType
from .lattice import nint, single
from .segments import Boundary


@dataclass(frozen=True)
class Paddle:
    """A paddle as placed by the generator: its case-file object and initial shape."""

    spec: Wavemaker
    x_start: float
    """Type 3: x of the first table row; else ``X_PaddleCentre``."""
    stroke: float

    def x_at(self, z: NDArray[np.floating[Any]] | float) -> NDArray[np.float64]:
        """Initial x of the paddle at height ``z``."""
        zz = np.asarray(z, dtype=np.float64)
        s = self.spec
        if s.paddle_type == PaddleType.FLAP:
            zf = 1.0 + (zz - s.paddle_swl) / (s.paddle_swl + s.flap_length)
            return s.x_centre + 0.5 * self.stroke * zf
        return np.full(zz.shape, self.x_start, dtype=np.float64)

    def keep_fluid(self, x: NDArray[np.float64], z: NDArray[np.float64], dx: float) -> NDArray[np.bool_]:
        """Mask of fluid points on the right of the paddle (``x > x(z) + dx/2``)."""
        return x > self.x_at(z) + 0.5 * dx


def paddle_file(case: Case, spec: Wavemaker) -> Path:
    """Locate a type-3 paddle motion file: absolute, beside the case file, or in the cwd."""
    name = Path(spec.filename)
    candidates = [name] if name.is_absolute() else [Path(case.path).parent / name, Path.cwd() / name]
    for c in candidates:
        if c.is_file():
            return c
    raise CaseFileError(
        case.path, case.line_of(_key(case, spec, "paddle_fileName")) or spec.line,
        "paddle motion file (time x u per line) beside the case file", spec.filename,
    )  # fmt: skip


def _key(case: Case, spec: Wavemaker, name: str) -> str:
    wms = getattr(case.geometry, "wavemakers", ())
    k = next((i for i, w in enumerate(wms) if w is spec), 0)
    return f"geometry.wavemakers[{k}].{name}"


def first_table_x(case: Case, spec: Wavemaker) -> float:
    """x of the first row of the type-3 table (list-directed ``time x u``)."""
    path = paddle_file(case, spec)
    for line in path.read_text(errors="replace").splitlines():
        toks = line.replace(",", " ").split()
        if toks:
            try:
                return float(toks[1].replace("d", "e").replace("D", "E"))
            except (IndexError, ValueError):
                break
    raise CaseFileError(str(path), 1, "a first row 'time x u' in the paddle file", path.name)


def make_paddle(case: Case, spec: Wavemaker) -> Paddle:
    """The initial paddle shape of one wavemaker."""
    stroke = (
        0.0
        if spec.paddle_type == PaddleType.PISTON
        else spec.components[-1].amplitude
        if spec.components
        else 0.0
    )
    x0 = first_table_x(case, spec) if spec.paddle_type == PaddleType.TABLE else spec.x_centre
    return Paddle(spec, x0, stroke)


def paddle_particles(p: Paddle, ibc: int, dx: float, dz: float, b: Boundary) -> tuple[int, int]:
    """Append the paddle BPs to ``b``; return the 0-based index range."""
    s = p.spec
    k_lo, k_hi = nint(s.z_min / dz), nint(s.z_max / dz)
    if ibc == BoundaryCondition.REPULSIVE:
        z = np.arange(k_lo, k_hi + 1) * dz
        return b.add((p.x_at(z), z), chain=True, reverse=True)
    k = np.arange(k_lo, k_hi + 1)
    zi = k[k * dz > s.z_min + 1e-9 * dz] * dz
    zo = (k[(k + 0.5) * dz <= s.z_max + 1e-9 * dz] + 0.5) * dz
    start, _ = b.add((p.x_at(zi), zi))
    b.add((p.x_at(zo) + 0.5 * dx, zo))
    return start, b.count


def legacy_wavemaker(p: Paddle | None, first: int, last: int) -> legacy.Wavemaker:
    """The ``wavemaker`` file contents (1-based particle range ``first..last``)."""
    if p is None:
        return legacy.Wavemaker(0)
    s = p.spec
    f = lambda v: float(single(v))  # noqa: E731 - single-precision REALs in SPHysics
    comps = tuple(
        legacy.WaveComponent(f(c.amplitude if s.paddle_type == PaddleType.PISTON else 0.0), f(c.period),
                             f(c.phase), f(c.twinitial))
        for c in s.components
    )  # fmt: skip
    # A piston's file stroke is 2 A (the last frequency's), X_PaddleStart = A, as in the
    # original's BCC beach inputs; the solver reads neither for a piston.
    stroke = (
        2.0 * s.components[-1].amplitude if s.paddle_type == PaddleType.PISTON and s.components else p.stroke
    )
    return legacy.Wavemaker(
        1, s.paddle_type, first, last, f(s.x_centre), f(0.5 * stroke), f(s.paddle_swl),
        f(s.flap_length), f(stroke), f(s.twavemaker),
        s.filename if s.paddle_type == PaddleType.TABLE else legacy.NO_PADDLE_FILE, comps,
    )  # fmt: skip
