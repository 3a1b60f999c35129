"""The kernel regression cases: registry and runner (a plain helper module, not a test module).

Imported by ``regenerate.py`` (which runs the cases with the pre-rewrite kernel and writes
``reference/<name>.npz``) and by ``test_regression.py`` (which runs them with the kernel of the
test environment and compares). Both must build and run a case in exactly the same way, so
that is done only here.

A case is an SPHysics case file ``cases/<name>.txt`` plus what a case file cannot say: solver
configuration overrides (e.g. the ideal-gas EoS, which the generator refuses), an initial
fluid velocity, the steps to take and the extra state arrays to compare. Only the API shared
by the old and the new kernel is used: ``Solver(config, particles, normals=, paddle=,
gate=)``, ``step``, ``advance``, ``density_filter``, ``evaluate_rates``, ``compute_vorticity``,
``time``, ``itime``, ``dt_record``, ``energy``, ``nlost``, ``np`` and the state arrays through
`field`.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

HERE = Path(__file__).resolve().parent
CASE_DIR = HERE / "cases"
REFERENCE_DIR = HERE / "reference"

BASE_FIELDS: tuple[str, ...] = ("x", "z", "u", "w", "rho", "p", "dudt", "dwdt", "drhodt")
"""Per-particle state arrays stored for every case (original particle order)."""

SPS_FIELDS: tuple[str, ...] = ("sps_xx", "sps_xz", "sps_zz")
KGC_FIELDS: tuple[str, ...] = ("l11", "l12", "l21", "l22")
THERMAL_FIELDS: tuple[str, ...] = ("te", "dtedt")

SCALARS: tuple[str, ...] = ("time", "itime", "nlost", "np", "dt_record", "energy")
"""Run-level results: ``dt_record`` is (dt1, dt2, dt_new), ``energy`` the 7-value ENERGY row."""

ROUNDOFF_FACTOR = 100.0
"""A result may deviate from the reference by this many times its measured round-off level."""

RELATIVE_FLOOR = 1.0e-12
"""... and always by this much relative to the largest value of the field."""

TIME_RTOL = 1.0e-9
"""Relative tolerance of the simulated time and of the time steps (variable dt follows maxima)."""

COMPONENTWISE = ("dt_record", "energy")
"""Run-level vectors whose tolerance is set per component."""

PERTURBATION = 1.0e-15
"""Relative perturbation of the initial fluid positions of the round-off probe."""

PERMUTATION_SEED = 20240611
"""Seed of the fluid-particle permutation of the summation-order probe."""


@dataclass(frozen=True)
class RegressionCase:
    """One regression case.

    Attributes
    ----------
    name
        The case file is ``cases/<name>.txt``; the reference ``reference/<name>.npz``.
    covers
        The options the case exercises, in words (README and failure messages).
    steps
        Successive ``solver.step(n)`` calls (more than one call also crosses the
        pending-filter hand-over between calls).
    advance_to
        After the steps, ``solver.advance(advance_to)`` [s] (``None``: no advance).
    overrides
        ``SolverConfig.from_indat`` overrides, as (name, value) pairs.
    velocity
        Initial fluid velocity ``u = u0 + s (z - zmean)``, ``w = w0`` as (u0, w0, s)
        [m/s, m/s, 1/s]; the generator makes the fluid start at rest.
    extra_fields
        State arrays compared besides `BASE_FIELDS`.
    vorticity
        Compare ``compute_vorticity()`` at the end.
    finish
        Solver methods called without arguments after the steps, before the state is
        read (``"density_filter"``, ``"evaluate_rates"``).
    """

    name: str
    covers: str
    steps: tuple[int, ...] = (80,)
    advance_to: float | None = None
    overrides: tuple[tuple[str, float], ...] = ()
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    extra_fields: tuple[str, ...] = ()
    vorticity: bool = False
    finish: tuple[str, ...] = ()

    @property
    def case_file(self) -> Path:
        """The SPHysics case file of the case."""
        return CASE_DIR / f"{self.name}.txt"

    @property
    def reference_file(self) -> Path:
        """The committed reference outputs of the case."""
        return REFERENCE_DIR / f"{self.name}.npz"

    @property
    def fields(self) -> tuple[str, ...]:
        """Every per-particle state array compared."""
        return BASE_FIELDS + self.extra_fields


def _case(name: str, covers: str, **kw: Any) -> tuple[str, RegressionCase]:
    return name, RegressionCase(name, covers, **kw)


CASES: dict[str, RegressionCase] = dict(
    [
        _case(
            "dambreak",
            "Wendland, PC, DBC, artificial viscosity, Tait, BOX, SC: a collapsing column",
            steps=(300,),
        ),
        _case(
            "sf2005_mini",
            "SF2005-like flume: BEACH, quadratic, PC, laminar+SPS, repulsive, Shepard every 20, "
            "piston (one frequency), vorticity",
            steps=(100, 100, 100),
            extra_fields=SPS_FIELDS,
            vorticity=True,
        ),
        _case(
            "periodic_channel",
            "X-periodic channel: Wendland h = 1.3 sqrt2 dx, symplectic, DBC, BCC, laminar, MLS every 25, "
            "a sheared current",
            steps=(250,),
            velocity=(0.3, 0.0, 3.0),
        ),
        _case(
            "gaussian_verlet",
            "Gaussian (tensile correction), Verlet with an Euler step every 10, DBC, artificial viscosity",
            steps=(250,),
        ),
        _case(
            "cubic_beeman_kc",
            "cubic spline (tensile correction), Beeman, MLS every 20, KC, DBC, BCC; "
            "then density_filter() and evaluate_rates()",
            steps=(250,),
            finish=("density_filter", "evaluate_rates"),
        ),
        _case(
            "kgc_symplectic_sps",
            "Wendland, symplectic, KGC, laminar+SPS, DBC, Shepard every 15, a sloshing start, vorticity",
            steps=(240,),
            velocity=(0.4, 0.0, 0.0),
            extra_fields=SPS_FIELDS + KGC_FIELDS,
            vorticity=True,
        ),
        _case(
            "morris_repulsive",
            "Morris EoS, cubic, PC, laminar, repulsive, BOX: a collapsing column",
            steps=(300,),
        ),
        _case(
            "ideal_gas",
            "ideal gas (overrides i_eos = 2, te0 = 2 J/kg) in a closed DBC obstacle box (rectangle with "
            "solid walls), sloshing start, Wendland, PC, artificial viscosity",
            steps=(80,),
            overrides=(("i_eos", 2), ("te0", 2.0)),
            velocity=(0.3, 0.0, 0.0),
            extra_fields=THERMAL_FIELDS,
        ),
        _case(
            "bcc_dbc_period",
            "BCC, Wendland, PC, DBC density every 4 steps (ndt_DBCPerform), Shepard every 25, "
            "hydrostatic walls; then density_filter() and evaluate_rates()",
            steps=(250,),
            finish=("density_filter", "evaluate_rates"),
        ),
        _case(
            "repulsive_obstacle",
            "quadratic, PC, KC, laminar, Shepard every 30, repulsive walls, a rectangular obstacle and "
            "an extra wall",
            steps=(300,),
        ),
        _case(
            "piston_multifreq",
            "BOX with a three-frequency piston (tanh blend), DBC, Wendland, PC, Shepard every 20, "
            "hydrostatic walls",
            steps=(300,),
        ),
        _case(
            "flap_beach",
            "BEACH with a piston-flap paddle, repulsive, cubic, symplectic, Shepard every 25, laminar",
            steps=(250,),
        ),
        _case(
            "paddle_table",
            "BEACH with a piston from a motion table (paddle type 3), DBC, Wendland, Beeman, MLS every 20",
            steps=(250,),
        ),
        _case(
            "gate",
            "dam break behind a rising gate, two fill regions, cubic, PC, DBC, artificial, BCC",
            steps=(300,),
        ),
        _case(
            "fixed_dt",
            "fixed time step (ivar_dt = 0), then advance(t_end); Gaussian, PC, KGC, DBC, MLS every 20",
            steps=(150,),
            advance_to=0.02005,
            extra_fields=KGC_FIELDS,
        ),
        _case(
            "beach_trapezoid",
            "BEACH with a left wall and a trapezoid, DBC, quadratic, Verlet (Euler every 15), MLS every 20,"
            " KGC, laminar+SPS, vorticity",
            steps=(250,),
            extra_fields=SPS_FIELDS + KGC_FIELDS,
            vorticity=True,
        ),
        _case(
            "sloshing_repulsive",
            "a sloshing tank (initial velocity), repulsive, Wendland, Verlet (Euler every 12), artificial, "
            "BCC, Shepard every 30",
            steps=(150, 100),
            velocity=(0.5, 0.0, 0.0),
        ),
        _case(
            "sps_beeman_gaussian",
            "Gaussian, Beeman, laminar+SPS, DBC, Shepard every 20, a sheared start, vorticity",
            steps=(250,),
            velocity=(0.0, 0.0, 4.0),
            extra_fields=SPS_FIELDS,
            vorticity=True,
        ),
        _case(
            "morris_dbc_kgc",
            "Morris EoS, DBC density every 2 steps, Wendland, symplectic, KGC, artificial, BCC",
            steps=(250,),
            extra_fields=KGC_FIELDS,
        ),
        _case(
            "periodic_repulsive",
            "X-periodic channel with a repulsive floor, quadratic, Beeman, artificial, Shepard every 20, "
            "a sheared current pushed onto the floor",
            steps=(250,),
            velocity=(0.4, -0.2, 2.0),
        ),
        _case(
            "sloped_box_kc_verlet",
            "BOX with a 5-degree floor, Gaussian, Verlet (Euler every 20), KC, laminar, DBC, MLS every 30",
            steps=(250,),
        ),
    ]
)
"""The regression cases by name."""


def tolerance(name: str, reference: NDArray[Any], roundoff: NDArray[Any]) -> NDArray[np.float64]:
    """The largest allowed |result - reference| of a stored result.

    ``max(ROUNDOFF_FACTOR * roundoff, RELATIVE_FLOOR * scale)`` with ``scale`` the largest
    |value| of a per-particle field (for positions: about the domain size), or per component
    |value| for `COMPONENTWISE` vectors. The time, the time steps (``dt_record``) and the time
    column of ``energy`` get at least ``TIME_RTOL`` relative.
    """
    ref = np.abs(np.asarray(reference, dtype=np.float64))
    ro = ROUNDOFF_FACTOR * np.asarray(roundoff, dtype=np.float64)
    if name == "time":
        return np.maximum(ro, TIME_RTOL * ref)
    if name in COMPONENTWISE:
        tol = np.maximum(ro, RELATIVE_FLOOR * ref)
        if name == "dt_record":
            tol = np.maximum(tol, TIME_RTOL * ref)
        else:
            tol[0] = max(tol[0], TIME_RTOL * ref[0])
        return tol
    return np.maximum(ro, RELATIVE_FLOOR * (np.max(ref) if ref.size else 0.0))


def field(solver: Any, name: str) -> NDArray[np.float64]:
    """A copy of a per-particle state array in original particle order.

    ``solver.field`` in the rewritten kernel; the old kernel only has the zero-copy
    ``solver.view`` (the same values).
    """
    f = getattr(solver, "field", None)
    return np.array(f(name)) if f else np.array(solver.view(name))


def case_digest(case: RegressionCase) -> str:
    """SHA-256 of the case file and the registry entry: which definition a reference was made from."""
    h = hashlib.sha256(case.case_file.read_bytes())
    entry = asdict(case)
    entry.pop("covers")
    h.update(json.dumps(entry, sort_keys=True).encode())
    return h.hexdigest()


def build(case: RegressionCase) -> tuple[Any, Any, dict[str, Any]]:
    """Parse and generate the case: (config, particles, solver keyword arguments).

    As ``pysph_driver.run.runner.run_case`` does it: the generator's normals (iBC = 1), the
    paddle of the ``wavemaker`` record (a type-3 table is read beside the case file) and
    the first gate, with the domain height as the gate's top.
    """
    from pysph_driver.casefile import parse_case_text
    from pysph_driver.generator import generate_all
    from pysph_driver.solver.core import SolverConfig
    from pysph_driver.solver.motion import gate_from_record, paddle_from_wavemaker

    parsed = parse_case_text(case.case_file.read_text(), case.case_file)
    gen = generate_all(parsed)
    indat = gen.indat
    config = SolverConfig.from_indat(indat, **dict(case.overrides))
    kwargs: dict[str, Any] = dict(
        normals=gen.normals if indat.iBC == 1 else None,
        paddle=paddle_from_wavemaker(gen.wavemaker, CASE_DIR),
        gate=gate_from_record(gen.gate, indat.vlz),
    )
    return config, gen.particles, kwargs


def _initial_state(case: RegressionCase, particles: Any, perturbation: float, order: NDArray[np.intp]) -> Any:
    """The particles with the case's initial velocity, perturbed fluid positions and fluid order."""
    from pysph_driver.particles import COLUMNS, ParticleSet

    nb = particles.nb
    cols = {c: np.array(getattr(particles, c), dtype=np.float64) for c in COLUMNS}
    u0, w0, shear = case.velocity
    if case.velocity != (0.0, 0.0, 0.0):
        zf = cols["z"][nb:]
        cols["u"][nb:] = u0 + shear * (zf - zf.mean())
        cols["w"][nb:] = w0
    if perturbation:
        cols["x"][nb:] *= 1.0 + perturbation
        cols["z"][nb:] *= 1.0 + perturbation
    cols = {c: v[order] for c, v in cols.items()}
    return ParticleSet(**cols, nb=nb, nbf=particles.nbf, nbfm=particles.nbfm)


def run(
    case: RegressionCase, *, perturbation: float = 0.0, permute: bool = False
) -> dict[str, NDArray[np.float64]]:
    """Run a case with the installed kernel and return what the reference stores.

    Parameters
    ----------
    case
        The case.
    perturbation
        Multiply the initial fluid x and z by ``1 + perturbation`` (round-off probe).
    permute
        Shuffle the fluid particles (fixed seed) before the run and undo it on the
        results: the same physics with another summation order (round-off probe).

    Returns
    -------
    dict
        The `RegressionCase.fields`, ``vort`` (if `RegressionCase.vorticity`) and the
        `SCALARS`, all in original particle order.
    """
    from pysph_driver.solver.core import Solver

    config, particles, kwargs = build(case)
    order = np.arange(particles.np)
    if permute:
        rng = np.random.default_rng(PERMUTATION_SEED)
        order[particles.nb :] = particles.nb + rng.permutation(particles.np - particles.nb)
    solver = Solver(config, _initial_state(case, particles, perturbation, order), **kwargs)
    for n in case.steps:
        solver.step(n)
    if case.advance_to is not None:
        solver.advance(case.advance_to)
    for action in case.finish:
        getattr(solver, action)()
    out: dict[str, NDArray[np.float64]] = {}
    for name in case.fields:
        out[name] = field(solver, name)
    if case.vorticity:
        out["vort"] = np.array(solver.compute_vorticity(), dtype=np.float64)
    out["time"] = np.array(solver.time)
    out["itime"] = np.array(solver.itime)
    out["nlost"] = np.array(solver.nlost)
    out["np"] = np.array(solver.np)
    out["dt_record"] = np.array(solver.dt_record, dtype=np.float64)
    out["energy"] = np.array(solver.energy(), dtype=np.float64)
    del solver
    if permute:
        for name in list(case.fields) + (["vort"] if case.vorticity else []):
            unpermuted = np.empty_like(out[name])
            unpermuted[order] = out[name]
            out[name] = unpermuted
    return out


def options(case: RegressionCase) -> set[str]:
    """Tags of the options a case exercises (``"i_kernel=5"``, ``"paddle=flap"``, ...): the coverage test."""
    from pysph_driver.casefile import parse_case_text

    config, _, _ = build(case)
    geo = parse_case_text(case.case_file.read_text(), case.case_file).geometry
    tags = {
        f"{k}={getattr(config, k)}"
        for k in (
            "i_kernel",
            "i_algorithm",
            "i_density_filter",
            "i_kernel_correction",
            "i_viscos",
            "i_eos",
            "ibc",
            "lattice",
            "i_periodic_x",
            "ivar_dt",
        )
    }
    tags.add("geometry=" + type(geo).__name__.removesuffix("Geometry").upper())
    if config.ibc == 2 and config.ndt_dbc > 1:
        tags.add("ndt_dbc>1")
    kinds = {1: "piston", 2: "flap", 3: "table"}
    for wm in getattr(geo, "wavemakers", ()):
        tags.add("paddle=" + kinds[wm.paddle_type] + ("-multi" if len(wm.components) > 1 else ""))
    for ob in getattr(geo, "obstacles", ()):
        tags.add(type(ob).__name__.lower())
    if getattr(geo, "walls", ()):
        tags.add("wall")
    if getattr(geo, "gates", ()):
        tags.add("gate")
    if case.velocity != (0.0, 0.0, 0.0):
        tags.add("initial-velocity")
    if case.vorticity:
        tags.add("vorticity")
    if case.advance_to is not None:
        tags.add("advance")
    if len(case.steps) > 1:
        tags.add("several-step-calls")
    tags.update(f"finish={a}" for a in case.finish)
    return tags


def config_json(case: RegressionCase) -> str:
    """The solver configuration of the case, as JSON (stored with the reference)."""
    config, particles, _ = build(case)
    values = asdict(config)
    values.update(np=particles.np, nb=particles.nb, nbf=particles.nbf, nbfm=particles.nbfm)
    return json.dumps(values, sort_keys=True)
