"""The floating bodies of an SPHysics restart (``i_restartRun`` 1 and 3, docs/spec/bodies.md §body-restart).

The original restores the bodies' centre, velocity and spin from ``Floating_Bodies.RESTART``.
That file is rewritten at every output, EPART and DETPART included, while ``RESTART`` names
the last PART file, so after a normal end it holds the state of a later time than the
particles the run restarts from (docs/spec/clocks.md §legacy-restart). sphdrive restores the
bodies at the restart time instead, from the body particles of ``PART_<ngrab>`` themselves:
the rigid motion that maps each body's particles of IPART onto those of the PART file
(the 2-D Kabsch rotation about the centroids) carries the body's centre of
``Floating_Bodies.txt`` to its centre at the restart time and gives the angle turned, and the
least-squares rigid velocity field ``u = U - Omega (z - Z)``, ``w = W + Omega (x - X)`` of the
particles' velocities gives U, W and Omega. PART files hold 8 significant digits, so the
state is that precise, like the fluid's. Under ``i_compat = 1`` (``--sphysics-compat``) the
original's ``Floating_Bodies.RESTART`` is read, whatever its time.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import InputPathError
from ..legacy.indat import Indat
from ..legacy.objects import FloatingBodies, read_floating_bodies
from ..particles import ParticleSet

__all__ = ["HISTORY_FILE", "BodyRestart", "history_until", "restart_bodies"]

RESTART_FILE = "Floating_Bodies.RESTART"
HISTORY_FILE = "MovingBodyHistory.out"


@dataclasses.dataclass(frozen=True)
class BodyRestart:
    """The bodies a restart starts from."""

    bodies: FloatingBodies  #: centre, velocity and spin at the restart (the rest from Floating_Bodies.txt)
    angles: tuple[float, ...] | None  #: angle turned since t = 0 [rad, anticlockwise]; None: 0 (compat)


def restart_bodies(
    case_dir: Path, indat: Indat, start: FloatingBodies, ipart: ParticleSet, part: ParticleSet, compat: bool
) -> BodyRestart:
    """The bodies of a restart from ``part`` (``PART_<ngrab>``), see the module docstring.

    Parameters
    ----------
    start
        ``Floating_Bodies.txt`` (the bodies at t = 0).
    ipart, part
        The particles at t = 0 and at the restart time.
    compat
        Read ``Floating_Bodies.RESTART`` as the original does.

    Raises
    ------
    InputPathError
        ``compat`` and no ``Floating_Bodies.RESTART``.
    """
    if compat:
        path = case_dir / RESTART_FILE
        if not path.is_file():
            raise InputPathError(f"{case_dir}: an SPHysics restart with floating bodies needs {RESTART_FILE}")
        saved = read_floating_bodies(path)
        return BodyRestart(dataclasses.replace(start, bodies=saved.bodies), None)
    period = _x_period(indat, ipart)
    bodies, angles = [], []
    first = start.nbfm
    for body in start.bodies:
        sel = slice(first, body.nb_FB)
        first = body.nb_FB
        x0 = np.column_stack([ipart.x[sel], ipart.z[sel]])
        x1 = np.column_stack([part.x[sel], part.z[sel]])
        if period > 0.0:  # particles wrapped on their own: bring them next to the body
            d = x1[:, 0] - x0[:, 0]
            x1[:, 0] -= period * np.round((d - d[0]) / period)
        theta, centre = _rigid_fit(x0, x1, np.array([body.Box_XC, body.Box_ZC]))
        u, w, om = _rigid_velocity(x1, np.column_stack([part.u[sel], part.w[sel]]), centre)
        if period > 0.0:
            centre[0] = ipart.x.min() + np.mod(centre[0] - ipart.x.min(), period)
        bodies.append(
            dataclasses.replace(
                body, Box_XC=float(centre[0]), Box_ZC=float(centre[1]), bigU=u, bigW=w, bigOmega=om
            )
        )
        angles.append(theta)
    return BodyRestart(dataclasses.replace(start, bodies=tuple(bodies)), tuple(angles))


def _x_period(indat: Indat, ipart: ParticleSet) -> float:
    """The X period (docs/spec/numerics.md §periodic): 0 unless X-periodic."""
    if indat.i_periodicOBs_x != 1:
        return 0.0
    vnorm = 0.5 if indat.lattice == 2 else 1.0
    return float(ipart.x[: ipart.nb].max() + vnorm * indat.dx - ipart.x.min())


def _rigid_fit(
    a: NDArray[np.float64], b: NDArray[np.float64], c0: NDArray[np.float64]
) -> tuple[float, NDArray[np.float64]]:
    """The rotation (anticlockwise) that best maps points a onto b about their centroids, and c0 mapped."""
    ma, mb = a.mean(axis=0), b.mean(axis=0)
    p, q = a - ma, b - mb
    theta = float(np.arctan2(np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]), np.sum(p * q)))
    c, s = np.cos(theta), np.sin(theta)
    r = c0 - ma
    return theta, mb + np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])


def _rigid_velocity(
    x: NDArray[np.float64], v: NDArray[np.float64], centre: NDArray[np.float64]
) -> tuple[float, float, float]:
    """Least-squares U, W, Omega of ``v = (U - Omega (z - Z), W + Omega (x - X))`` about ``centre``."""
    arm = x - x.mean(axis=0)
    dv = v - v.mean(axis=0)
    norm = float(np.sum(arm * arm))
    om = float(np.sum(arm[:, 0] * dv[:, 1] - arm[:, 1] * dv[:, 0]) / norm) if norm > 0.0 else 0.0
    mean_arm = x.mean(axis=0) - centre
    return float(v[:, 0].mean() + om * mean_arm[1]), float(v[:, 1].mean() - om * mean_arm[0]), om


def history_until(path: Path, time: float) -> str:
    """The lines of sphdrive's ``MovingBodyHistory.out`` up to the restart ``time`` (8 digits), if any.

    A restart goes on appending to it from there, as to DT (the original writes the file empty).
    """
    if not path.is_file():
        return ""
    keep = []
    for line in path.read_text().splitlines(keepends=True):
        try:
            t = float(line[:16].replace("D", "E"))
        except ValueError:
            break
        if t > time * (1.0 + 1e-7) + 1e-12:
            break
        keep.append(line)
    return "".join(keep)
