"""The PySPH side of ``bench_peer.py``: its cached venv, its dam_break_2d run and their timing.

PySPH runs in a venv of its own under ``~/.cache/sphdrive-bench`` (``$SPHDRIVE_BENCH_CACHE``),
built once from PyPI; the geometry constants are those of ``pysph.examples.dam_break_2d``.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import bench_dambreak as bd

PYSPH_SPEC = "pysph==1.0b2"
"""The PySPH release measured."""
PYSPH_PINS: tuple[str, ...] = (
    "numpy==2.4.6",
    "Cython==3.3.2",
    "cyarray==1.2",
    "compyle==0.9.1",
    "mako==1.4.3",
    "pytools==2026.1.1",
    "Beaker==1.14.1",
    "setuptools",
    "wheel",
)
"""PySPH's build and run-time requirements, installed first; PySPH is then built against them
(``--no-build-isolation``), so that its compiled modules match the venv (versions that built
and ran PySPH 1.0b2 on Python 3.11)."""

G = 9.81
COLUMN_W, COLUMN_H = 1.0, 2.0  # dam_break_2d.fluid_column_width / _height [m]
TANK_W, TANK_H = 4.0, 4.0  # dam_break_2d.container_width / _height [m]
C0 = 10.0 * math.sqrt(2.0 * G * COLUMN_H)  # dam_break_2d.co
HDX = 1.3  # dam_break_2d.hdx: h = 1.3 dx
WAIT_POLICIES = bd.WAIT_POLICIES

_DRIVER = '''\
"""Run pysph.examples.dam_break_2d (written by sphdrive's benchmarks/bench_peer.py)."""
from pysph.examples import dam_break_2d as example

PATCH = {patch}


class DamBreak2DMatched(example.DamBreak2D):
    """The example with h = hdx * dx and m = rho0 * dx**2 at the dx given on the command line."""

    def create_particles(self):
        arrays = super().create_particles()
        for pa in arrays:
            pa.h[:] = self.h
            pa.m[:] = self.dx**2 * example.ro
        return arrays


app = (DamBreak2DMatched if PATCH else example.DamBreak2D)(fname="dam_break_2d")
app.run()
'''


# ----------------------------------------------------------------------------------------------
# the PySPH venv
# ----------------------------------------------------------------------------------------------


def cache_dir() -> Path:
    """``$SPHDRIVE_BENCH_CACHE`` or ``~/.cache/sphdrive-bench``."""
    return Path(os.environ.get("SPHDRIVE_BENCH_CACHE") or "~/.cache/sphdrive-bench").expanduser()


def _venv_python(venv: Path) -> Path:
    """The interpreter of a venv."""
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_pysph_venv(cache: Path, reinstall: bool = False) -> dict[str, Any]:
    """Create (once) the venv with PySPH under ``cache/pysph-venv`` and describe it.

    Parameters
    ----------
    cache
        Cache directory.
    reinstall
        Remove the venv and build it again.

    Returns
    -------
    dict
        ``python`` (interpreter path), ``versions`` (pysph, numpy, Cython, compyle,
        cyarray), ``install_s`` (seconds the install took), ``reused`` (bool).

    Raises
    ------
    RuntimeError
        When a pip step fails (its output tail is in the message).
    """
    venv = cache / "pysph-venv"
    marker = venv / "sphdrive-bench.json"
    wanted = {"spec": PYSPH_SPEC, "pins": list(PYSPH_PINS)}
    if reinstall and venv.exists():
        shutil.rmtree(venv)
    if marker.exists():
        info = json.loads(marker.read_text())
        if {k: info.get(k) for k in wanted} == wanted and _venv_python(venv).exists():
            return {**info, "python": str(_venv_python(venv)), "reused": True}
        shutil.rmtree(venv)  # another spec, or half-installed
    elif venv.exists():
        shutil.rmtree(venv)
    cache.mkdir(parents=True, exist_ok=True)
    print(f"# creating the PySPH venv {venv} (pip: {PYSPH_SPEC}; a few minutes, once)", flush=True)
    t0 = time.perf_counter()
    py = str(_venv_python(venv))
    steps = [
        [sys.executable, "-m", "venv", str(venv)],
        [py, "-m", "pip", "install", "--quiet", *PYSPH_PINS],
        [py, "-m", "pip", "install", "--quiet", "--no-build-isolation", PYSPH_SPEC],
    ]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    for cmd in steps:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
        if proc.returncode != 0:
            raise RuntimeError(f"PySPH venv: {' '.join(cmd)} failed:\n{(proc.stdout + proc.stderr)[-4000:]}")
    install_s = time.perf_counter() - t0
    probe = (
        "import json, numpy, Cython, compyle, cyarray, pysph; print(json.dumps({"
        "'pysph': pysph.__version__, 'numpy': numpy.__version__, 'Cython': Cython.__version__, "
        "'compyle': compyle.__version__, 'cyarray': cyarray.__version__}))"
    )
    proc = subprocess.run([py, "-c", probe], capture_output=True, text=True, env=env, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"PySPH venv: import check failed:\n{proc.stderr[-4000:]}")
    info = {
        **wanted,
        "versions": json.loads(proc.stdout.strip().splitlines()[-1]),
        "install_s": install_s,
        "created": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
    }
    marker.write_text(json.dumps(info, indent=2) + "\n")
    return {**info, "python": py, "reused": False}


# ----------------------------------------------------------------------------------------------
# PySPH runs
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PysphRun:
    """What one PySPH run reports."""

    particles: dict[str, int]
    """Particles per array (``fluid``, ``boundary``)."""
    count: int
    """Steps taken (iteration of the last output)."""
    t: float
    """Simulated time at the end [s]."""
    cpu_time: float
    """Wall seconds of ``solver.solve()`` (the ``.info`` file's ``cpu_time``)."""
    setup_s: float
    """Wall seconds of the application setup (includes a Cython compile when the cache is cold)."""
    compiled: bool
    """Whether this run compiled generated code."""

    @property
    def total(self) -> int:
        """All particles."""
        return sum(self.particles.values())


def pysph_env(threads: int, wait_policy: str | None) -> dict[str, str]:
    """Environment of a PySPH subprocess: OpenMP threads and wait policy, no project paths."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["OMP_NUM_THREADS"] = str(threads)
    env["OPENBLAS_NUM_THREADS"] = "1"
    if wait_policy is not None:
        env["OMP_WAIT_POLICY"] = wait_policy
    return env


def run_pysph(
    python: str,
    driver: Path,
    out: Path,
    dx: float,
    threads: int,
    max_steps: int,
    wait_policy: str | None,
    timeout: float = 3600,
) -> PysphRun:
    """Run the dam_break_2d example once and parse its log and info files.

    Parameters
    ----------
    python
        The PySPH venv's interpreter.
    driver
        Driver script (`_DRIVER`).
    out
        Output directory (created by PySPH).
    dx
        Particle spacing [m].
    threads
        ``OMP_NUM_THREADS``.
    max_steps
        ``--max-steps``.
    wait_policy
        ``OMP_WAIT_POLICY``, None to leave the environment.
    timeout
        Seconds before the run is killed.

    Returns
    -------
    PysphRun

    Raises
    ------
    RuntimeError
        When the run fails or its files cannot be parsed.
    """
    if out.exists():
        shutil.rmtree(out)  # a repeat: PySPH would append to the old log
    cmd = [
        python,
        str(driver),
        "--openmp",
        "--dx",
        repr(dx),
        "--max-steps",
        str(max_steps),
        "--tf",
        "1000",
        "-q",
        "--pfreq",
        str(10**9),
        "-d",
        str(out),
    ]
    proc = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        env=pysph_env(threads, wait_policy),
        cwd=out.parent,
        timeout=timeout,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(
            f"PySPH run failed (exit {proc.returncode}): {' '.join(cmd)}\n"
            f"{(proc.stdout + proc.stderr)[-4000:]}"
        )
    log = (out / "dam_break_2d.log").read_text()
    info = json.loads((out / "dam_break_2d.info").read_text())
    block = re.search(r"No of particles:\n(.*?)\n-{10}", log, flags=re.DOTALL)
    writes = re.findall(r"Writing output at time (\S+), iteration (\d+),", log)
    setup = re.search(r"Setup took: (\S+) secs", log)
    if block is None or not writes or setup is None or not info.get("completed"):
        raise RuntimeError(f"cannot parse PySPH's output in {out}")
    particles = {
        name: int(n)
        for name, n in re.findall(r"^\s*(\w+): (\d+)$", block.group(1), flags=re.M)
        if name != "Total"
    }
    return PysphRun(
        particles=particles,
        count=int(writes[-1][1]),
        t=float(writes[-1][0]),
        cpu_time=float(info["cpu_time"]),
        setup_s=float(setup.group(1)),
        compiled="Compiling code at" in log,
    )


def measure_pysph(
    python: str,
    driver: Path,
    work: Path,
    dx: float,
    threads: int,
    steps: int,
    warmup: int,
    wait_policy: str | None,
) -> dict[str, Any]:
    """Particle-steps/s of PySPH from a short and a long run (their difference).

    Parameters
    ----------
    python, driver
        PySPH interpreter and driver script.
    work
        Scratch directory.
    dx
        Particle spacing [m].
    threads
        OpenMP threads.
    steps
        Steps timed (long run minus short run).
    warmup
        Steps of the short run.
    wait_policy
        ``OMP_WAIT_POLICY`` or None.

    Returns
    -------
    dict
        particles, fluid, boundary, steps, wall_s, particle_steps_per_s, wall_s_per_sim_s,
        dt_mean_s, short/long run details.
    """
    tag = f"{dx:g}-{threads}"
    short = run_pysph(python, driver, work / f"short-{tag}", dx, threads, warmup, wait_policy)
    long = run_pysph(python, driver, work / f"long-{tag}", dx, threads, warmup + steps, wait_policy)
    n_steps = long.count - short.count
    wall = long.cpu_time - short.cpu_time
    sim = long.t - short.t
    if n_steps <= 0 or wall <= 0 or long.total != short.total:
        raise RuntimeError(f"PySPH runs inconsistent: {short} / {long}")
    return {
        "particles": long.total,
        "fluid": long.particles.get("fluid"),
        "boundary": long.particles.get("boundary"),
        "threads": threads,
        "steps": n_steps,
        "wall_s": wall,
        "particle_steps_per_s": long.total * n_steps / wall,
        "wall_s_per_sim_s": wall / sim,
        "dt_mean_s": sim / n_steps,
        "short_run": {"steps": short.count, "solve_s": short.cpu_time, "t": short.t},
        "long_run": {"steps": long.count, "solve_s": long.cpu_time, "t": long.t},
        "omp_wait_policy": wait_policy or os.environ.get("OMP_WAIT_POLICY") or "unset (libgomp default)",
    }
