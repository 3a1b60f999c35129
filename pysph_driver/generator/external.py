"""External geometry (``i_geometry = 3``): the particles come from ``INI_POS_VEL``.

As SPHYSICSgen2D does it (docs/spec/generator.md §other-inputs): the file, beside the
case file, holds ``np nb nbf`` / ``dx dz`` / ``lattice`` / then ``np`` lines
``x z u w`` (boundary particles first, fixed ones first among them). Every
particle gets rho0, p = 0 and the mass vnorm rho0 dx dz (vnorm 1 for SC, 1/2
for BCC); the boundary particles are then made hydrostatic below the highest of
them, with mass rho dx dz. With repulsive walls (iBC = 1) NORMALS.init uses the
default chains: neighbours i - 1 and i + 1, with chain ends at the first and last
fixed and the first and last other boundary particle.

Where sphdrive differs from the original, on purpose: INDAT's vlx and vlz are the
particles' extent (the original writes 0, which leaves the solver's domain
undefined), and the object files are written, empty (the original writes none,
but its solver opens them, so a missing one stops it and a stale one is used).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import legacy
from ..casefile.model import Case, ExternalGeometry
from ..errors import CaseFileError
from ..options import BoundaryCondition, Lattice
from ..particles import ParticleSet
from .fluid import masses
from .gate import legacy_gate
from .indat_values import build_indat
from .lattice import RHO0, hydrostatic, tait_b
from .normals import compute_normals
from .objects import legacy_obstacles
from .result import Generated
from .wavemaker import legacy_wavemaker
from .wedge import legacy_tsunami

__all__ = ["generate_external", "read_ini_pos_vel", "read_ini_pos_vel_header"]


def read_ini_pos_vel_header(path: Path) -> tuple[int, int, int]:
    """``np, nb, nbf`` from the first line of an INI_POS_VEL file, without reading its rows."""
    if not path.is_file():
        raise CaseFileError(
            path, 0, "the external geometry file INI_POS_VEL beside the case file", "no such file"
        )
    with open(path, "rb") as fh:
        first = fh.readline(4096).decode("ascii", errors="replace")
    toks = first.replace(",", " ").split()
    try:
        n, nb, nbf = (int(t) for t in toks[:3])
    except ValueError:
        raise CaseFileError(path, 1, "np nb nbf (three integers)", first.strip()) from None
    if len(toks) < 3 or not (n >= 1 and 0 <= nbf <= nb <= n):
        raise CaseFileError(path, 1, "np nb nbf with np >= 1 and 0 <= nbf <= nb <= np", first.strip())
    return n, nb, nbf


def read_ini_pos_vel(path: Path) -> tuple[int, int, int, float, float, int, np.ndarray]:
    """``np, nb, nbf, dx, dz, lattice`` and the ``(np, 4)`` rows ``x z u w`` of an INI_POS_VEL file.

    Raises
    ------
    CaseFileError
        Naming the file and line: a missing file, a short or malformed header or row,
        counts that cannot hold (``0 <= nbf <= nb <= np``, ``np >= 1``), a non-positive
        spacing, a lattice other than 1 or 2, or a wrong number of rows.
    """
    if not path.is_file():
        raise CaseFileError(
            path, 0, "the external geometry file INI_POS_VEL beside the case file", "no such file"
        )
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except UnicodeDecodeError:
        raise CaseFileError(
            path, 1, "ASCII text (np nb nbf / dx dz / lattice / x z u w rows)", "binary data"
        ) from None
    rows = [(k, ln.replace(",", " ").split()) for k, ln in enumerate(lines, start=1) if ln.strip()]

    def numbers(i: int, n: int, what: str, kind: type) -> list:
        if i >= len(rows):
            raise CaseFileError(path, len(lines) + 1, what, "end of file")
        line, toks = rows[i]
        try:
            values = [kind(float(t)) if kind is int else float(t) for t in toks[:n]]
        except ValueError:
            values = []
        if (
            len(values) != n
            or not all(math.isfinite(v) for v in values)
            or (kind is int and any(float(t) != int(float(t)) for t in toks[:n]))
        ):
            raise CaseFileError(path, line, what, " ".join(toks))
        return values

    n, nb, nbf = numbers(0, 3, "np nb nbf (three integers)", int)
    if not (n >= 1 and 0 <= nbf <= nb <= n):
        raise CaseFileError(
            path, rows[0][0], "np nb nbf with np >= 1 and 0 <= nbf <= nb <= np", f"{n} {nb} {nbf}"
        )
    dx, dz = numbers(1, 2, "dx dz (two positive reals)", float)
    if not (dx > 0 and dz > 0):
        raise CaseFileError(path, rows[1][0], "dx dz (two positive reals)", f"{dx:g} {dz:g}")
    (lattice,) = numbers(2, 1, "lattice (1 SC or 2 BCC)", int)
    if lattice not in (Lattice.SC, Lattice.BCC):
        raise CaseFileError(path, rows[2][0], "lattice (1 SC or 2 BCC)", str(lattice))
    if len(rows) - 3 != n:
        line = rows[3 + n][0] if len(rows) - 3 > n else len(lines) + 1
        raise CaseFileError(path, line, f"np = {n} rows of x z u w", f"{len(rows) - 3} rows")
    table = np.array([numbers(3 + k, 4, "x z u w (four reals)", float) for k in range(n)])
    return n, nb, nbf, dx, dz, lattice, table


def generate_external(case: Case, legacy_precision: bool = True) -> Generated:
    """Generate a case whose geometry is ``INI_POS_VEL`` (see the module docstring)."""
    g = case.geometry
    assert isinstance(g, ExternalGeometry)
    base = Path(case.path).parent if case.path else Path(".")
    n, nb, nbf, dx, dz, lattice, table = read_ini_pos_vel(base / g.filename)
    x, z, u, w = (table[:, k].copy() for k in range(4))
    num = case.numerics
    b = tait_b(num.coef, num.h_SWL)
    rho = np.full(n, RHO0)
    p = np.zeros(n)
    vnorm = 1.0 if lattice == Lattice.SC else 0.5
    mass = masses(rho, vnorm, dx, dz, legacy_precision)
    if nb:  # boundary particles hydrostatic below the highest of them, mass rho dx dz
        rho[:nb], p[:nb] = hydrostatic(z[:nb], float(z[:nb].max()), b, legacy_precision, boundary=True)
        mass[:nb] = masses(rho[:nb], 1.0, dx, dz, legacy_precision)
    particles = ParticleSet(x, z, u, w, rho, p, mass, nb=nb, nbf=nbf, nbfm=nbf)
    indat = build_indat(
        replace(case, numerics=replace(num, lattice=lattice)), _Extent(x, z, dx, dz), n, nb, nbf
    )
    indat = replace(indat, h=case.run.h_coefficient * math.hypot(dx, dz))
    normals = None
    if num.iBC == BoundaryCondition.REPULSIVE and nb:
        idx = np.arange(nb, dtype=np.int64)
        minus, plus = idx - 1, idx + 1
        for first, last in ((0, nbf - 1), (nbf, nb - 1)):  # chain ends point to themselves
            if first <= last:
                minus[first], plus[last] = first, last
        normals = compute_normals(x[:nb], z[:nb], minus, plus, legacy_precision=legacy_precision)
    f32 = lambda v: float(np.float32(v))  # noqa: E731
    return Generated(
        indat=indat,
        particles=particles,
        normals=normals,
        wavemaker=legacy_wavemaker(None, 1, 0),
        gate=legacy_gate(None, 1, 0),
        obstacle=legacy_obstacles(()),
        floating_bodies=legacy.FloatingBodies(0, nbf, ()),
        tsunami=legacy_tsunami(None),
        matlabin=legacy.Matlabin(n, f32(indat.vlx), 0.0, f32(indat.vlz), f32(case.run.out), nb, nbf),
        warnings=(),
    )


class _Extent:
    """What `build_indat` reads of a geometry, for the particles of an external geometry."""

    periodic = (0, 0, 0)

    def __init__(self, x: np.ndarray, z: np.ndarray, dx: float, dz: float) -> None:
        self.vlx = float(max(x.max(), 0.0))
        self.vlz = float(max(z.max(), 0.0))
        self.dx, self.dz = dx, dz
