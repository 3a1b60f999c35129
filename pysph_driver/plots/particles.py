"""Particle figures from a PART file: speed-coloured snapshot (Fig. 1), velocity vectors (Fig. 4)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..legacy import find_part_files, read_dt, read_indat, read_particle_file
from ..particles import ParticleSet
from ._common import Formats, new_figure, save

__all__ = ["Snapshot", "find_snapshot", "plot_particle_speed", "plot_velocity_snapshot"]

PathLike = str | os.PathLike[str]
PAPER_TIME = 15.0
"""The paper's snapshot time (Figs. 1 and 4) [s]."""


@dataclass(frozen=True)
class Snapshot:
    """A PART file of a run directory with its time [s] (NaN when unknown) and boundary counts."""

    path: Path
    time: float
    nb: int
    nbf: int
    n_particles: int


def find_snapshot(run_dir: PathLike, time: float | None = None) -> Snapshot:
    """The PART_#### of ``run_dir`` closest to ``time`` (default: 15 s, the paper's; the last if earlier).

    PART_k's time is DT data line k (docs/spec/formats.md §DT); without DT, ``k * out``.
    Raises ``FileNotFoundError`` if there is no INDAT or no PART file.
    """
    run_dir = Path(run_dir)
    indat = read_indat(run_dir / "INDAT")
    parts = find_part_files(run_dir)
    if not parts:
        raise FileNotFoundError(f"no PART_#### files in {run_dir}")
    numbers = np.array([int(p.name.split("_")[1]) for p in parts])
    times = numbers * float(indat.out)
    dt_path = run_dir / "DT"
    if dt_path.is_file():
        dt = read_dt(dt_path)
        if len(dt) >= numbers.max():
            times = np.asarray(dt.time)[numbers - 1]
    target = PAPER_TIME if time is None else float(time)
    k = int(np.argmin(np.abs(times - target)))
    return Snapshot(parts[k], float(times[k]), indat.nb, indat.nbf, indat.np)


def _particles(part: PathLike | Snapshot, nb: int | None, nbf: int | None) -> tuple[ParticleSet, float]:
    if isinstance(part, Snapshot):
        return read_particle_file(part.path, part.nb, part.nbf, n_particles=part.n_particles), part.time
    if nb is None or nbf is None:
        raise ValueError("give nb and nbf (INDAT) with a PART file path, or pass a Snapshot")
    return read_particle_file(part, nb, nbf), float("nan")


def _title(what: str, t: float) -> str:
    return what + (f" at t = {t:.2f} s" if np.isfinite(t) else "")


def plot_particle_speed(
    part: PathLike | Snapshot,
    stem: PathLike,
    *,
    nb: int | None = None,
    nbf: int | None = None,
    xlim: tuple[float, float] | None = None,
    exaggeration: float = 4.0,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Fluid particles coloured by speed |u| over the boundary particles (the paper's Fig. 1 style).

    ``exaggeration`` is the vertical exaggeration of the axes (1: true aspect).
    """
    ps, t = _particles(part, nb, nbf)
    f = slice(ps.nb, None)
    speed = np.hypot(ps.u[f], ps.w[f])
    fig = new_figure(11.0, 3.6)
    ax = fig.subplots()
    ax.scatter(ps.x[: ps.nb], ps.z[: ps.nb], s=1.0, c="0.35", marker="s", lw=0, label="boundary")
    sc = ax.scatter(
        ps.x[f],
        ps.z[f],
        s=2.0,
        c=speed,
        cmap="viridis",
        lw=0,
        vmin=0.0,
        vmax=float(np.percentile(speed, 99.5)) if speed.size else 1.0,
    )
    fig.colorbar(sc, ax=ax, label="|u| [m/s]", pad=0.01)
    ax.set_aspect(exaggeration)
    if xlim is not None:
        ax.set_xlim(*xlim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    what = "SPH particles coloured by speed"
    if exaggeration != 1.0:
        what += f" (vertical exaggeration {exaggeration:g}:1)"
    ax.set_title(_title(what, t), fontsize=10)
    return save(fig, stem, formats)


def plot_velocity_snapshot(
    part: PathLike | Snapshot,
    stem: PathLike,
    *,
    nb: int | None = None,
    nbf: int | None = None,
    xlim: tuple[float, float] | None = None,
    max_arrows: int = 2500,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Instantaneous velocity vectors of the fluid particles (the paper's Fig. 4).

    ``xlim`` zooms on a stretch of the flume (default: the shoreward 45 % of the wet region,
    where the waves break); at most ``max_arrows`` particles are drawn (a regular subsample).
    The vertical scale is exaggerated; arrow directions are true (``angles="uv"``).
    """
    ps, t = _particles(part, nb, nbf)
    x, z, u, w = (a[ps.nb :] for a in (ps.x, ps.z, ps.u, ps.w))
    if xlim is None and x.size:
        lo, hi = float(x.min()), float(x.max())
        xlim = (lo + 0.55 * (hi - lo), hi + 0.05)
    sel = np.ones(x.size, dtype=bool) if xlim is None else (x >= xlim[0]) & (x <= xlim[1])
    ids = np.flatnonzero(sel)
    ids = ids[:: max(1, ids.size // max_arrows)]
    fig = new_figure(11.0, 3.8)
    ax = fig.subplots()
    b = slice(0, ps.nb)
    bsel = np.ones(ps.nb, dtype=bool) if xlim is None else (ps.x[b] >= xlim[0]) & (ps.x[b] <= xlim[1])
    ax.scatter(ps.x[b][bsel], ps.z[b][bsel], s=2.0, c="0.35", marker="s", lw=0)
    speed = np.hypot(u[ids], w[ids])
    top = float(np.percentile(speed, 99)) if speed.size else 1.0
    ref = float(f"{max(float(np.percentile(speed, 90)) if speed.size else 1.0, 1e-6):.1g}")
    q = ax.quiver(
        x[ids],
        z[ids],
        u[ids],
        w[ids],
        np.minimum(speed, top),
        cmap="plasma",
        angles="uv",
        scale_units="x",
        scale=ref / 0.06,
        width=0.0012,
    )
    fig.colorbar(q, ax=ax, label="|u| [m/s]", pad=0.01)
    ax.quiverkey(q, 0.85, 1.04, ref, f"{ref:g} m/s", labelpos="E", coordinates="axes", color="k")
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ids.size:
        ax.set_ylim(
            float(min(z[ids].min(), ps.z[b][bsel].min() if bsel.any() else z[ids].min())) - 0.01,
            float(z[ids].max()) + 0.04,
        )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(_title("Instantaneous particle velocities", t), fontsize=10, loc="left")
    return save(fig, stem, formats)
