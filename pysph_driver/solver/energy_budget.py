"""The energy budget of a run: the work of every SPH term against the change of energy.

Switch it on with ``SolverConfig(i_budget=1)`` (off by default; when off the kernel does
nothing for it). The kernel (``fortran/sph_budget.f90``) then adds, once per step, the
work of each term of the momentum and continuity equations over that step, evaluated at
the half-step state the rates were computed from (predictor-corrector or symplectic),
plus the jumps of the density filter and of the dynamic boundary's clamp. Read it with
`read_budget` and restart it with `restart_budget`; between two reads, the change of

    E = Ek + Ep + Eel (fluid) + Eel (dynamic boundary particles)

equals the sum of the works of the terms up to the residual (O(dt^2) of the elastic
energy per step, lost particles, floating bodies): `BudgetInterval.residual`. The
repulsive walls' force at rest has a potential, ``Ewall``, reported beside E (not in
it): ``wall_force`` + dEwall is what that force removes beyond the energy it stores.

Signs: a work is the energy the term *adds* to E (negative: it removes energy).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .core import Solver
from .native import _call, _data, _names

#: The terms, in the kernel's order (``sph_budget::budget_term_names``).
TERMS: tuple[str, ...] = tuple(_names(5))

#: The energy components: fluid kinetic, potential, elastic; elastic energy of the
#: dynamic-boundary particles; potential of the fixed repulsive walls.
ENERGIES: tuple[str, ...] = ("Ek", "Ep", "Eel", "Eel_bound", "Ewall")

#: What each term is (for tables and figures).
TERM_DESCRIPTIONS: dict[str, str] = {
    "pressure": "pressure, fluid-fluid pairs (seed Eq. 5)",
    "pressure_wall": "pressure of fixed dynamic-boundary particles",
    "pressure_moving": "pressure of moving dynamic-boundary particles",
    "compression": "elastic energy from continuity, fluid-fluid pairs (Eq. 4)",
    "compression_wall": "elastic energy from continuity over fluid-boundary pairs",
    "compression_bound": "elastic energy of the dynamic-boundary particles",
    "tensile": "tensile correction (Monaghan 2000)",
    "artificial": "artificial viscosity, fluid-fluid (Eq. 6)",
    "laminar": "laminar viscosity, fluid-fluid (Lo & Shao)",
    "sps": "SPS stress, fluid-fluid (Eq. 10)",
    "wall_friction": "viscosity of fluid-fixed-boundary pairs (DBC)",
    "moving_friction": "viscosity of fluid-moving-boundary pairs (DBC)",
    "wall_force": "repulsive force of fixed walls at v_ij = 0 and c = c0 (iBC = 1; potential Ewall)",
    "wall_stiffness": "change of that force with the fluid's sound speed c(rho)",
    "wall_damping": "velocity-dependent part of the fixed walls' repulsive force",
    "moving_force": "repulsive force of moving boundaries (paddle)",
    "wall_viscosity": "wall viscosity of fixed walls (iBC = 1)",
    "moving_viscosity": "wall viscosity of moving boundaries",
    "xsph": "XSPH position correction against gravity (Eq. 7)",
    "integrator": "predictor-corrector position update",
    "filter": "density filter jumps (Shepard Eq. 13 / MLS)",
    "clamp": "dynamic-boundary density clamp at rho0",
    "shift": "particle shifting's jump of E (positions, ALE corrections of rho and u)",
    "diffusion": "elastic energy from the density diffusion (delta-SPH, Fourtakas correction)",
}

#: Term groups whose sum is conservative for the SPHysics scheme (pressure work against
#: the elastic energy); their net is reported as one "pressure (net)" entry.
PRESSURE_GROUP: tuple[str, ...] = (
    "pressure",
    "pressure_wall",
    "pressure_moving",
    "compression",
    "compression_wall",
    "compression_bound",
)


@dataclass(frozen=True)
class BudgetReading:
    """One reading of the budget: the works since the budget's start and the energy now.

    Attributes
    ----------
    t0, time
        Start of the budget and time of the reading [s].
    steps
        Steps accumulated since ``t0``.
    mismatch, mismatch_rho
        Largest relative difference, over the steps, between the sum of the terms and the
        kernel's momentum (gravity included) and continuity rates: round-off (~1e-13) when
        every term is accounted for.
    energy
        ``Ek``, ``Ep``, ``Eel`` of the active fluid, ``Eel_bound`` of the dynamic
        boundary particles and ``Ewall``, the potential of the fixed repulsive walls [J/m].
    work
        Work of each term of `TERMS` since ``t0`` [J/m].
    """

    t0: float
    time: float
    steps: int
    mismatch: float
    mismatch_rho: float
    energy: dict[str, float]
    work: dict[str, float]

    @property
    def total_energy(self) -> float:
        """E = Ek + Ep + Eel + Eel_bound [J/m] (Ewall is reported beside it)."""
        return float(sum(v for k, v in self.energy.items() if k != "Ewall"))


@dataclass(frozen=True)
class BudgetInterval:
    """The budget between two readings: the change of E and each term's work."""

    t_start: float
    t_end: float
    delta_energy: float
    delta_parts: dict[str, float]
    work: dict[str, float] = field(default_factory=dict)

    @property
    def total_work(self) -> float:
        """Sum of the works of all terms [J/m]."""
        return float(sum(self.work.values()))

    @property
    def residual(self) -> float:
        """dE - sum of the works [J/m]: what no term accounts for."""
        return self.delta_energy - self.total_work

    @property
    def closure(self) -> float:
        """|residual| / |dE|: the budget closes within this fraction of the energy change."""
        return abs(self.residual) / abs(self.delta_energy) if self.delta_energy else float("inf")

    def wall_net(self) -> float:
        """Work of the fixed walls' force at rest beyond the change of its potential Ewall [J/m]."""
        return float(self.work["wall_force"] + self.delta_parts["Ewall"])

    def pressure_net(self) -> float:
        """Net work of the pressure against the elastic energy (zero for an exactly
        antisymmetric pressure gradient and fixed boundaries) [J/m]."""
        return float(sum(self.work[k] for k in PRESSURE_GROUP))


def read_budget(solver: Solver) -> BudgetReading:
    """The budget of ``solver`` now (its configuration must have ``i_budget = 1``)."""
    if int(getattr(solver.config, "i_budget", 0)) != 1:
        raise ValueError("the energy budget is off: build the solver with SolverConfig(i_budget=1)")
    values = np.zeros(5 + len(ENERGIES) + len(TERMS))
    _call(_data.budget_get, solver._handle, values.size, values)
    energy = dict(zip(ENERGIES, (float(v) for v in values[5 : 5 + len(ENERGIES)]), strict=True))
    work = dict(zip(TERMS, (float(v) for v in values[5 + len(ENERGIES) :]), strict=True))
    return BudgetReading(
        t0=float(values[0]),
        time=float(values[1]),
        steps=int(values[2]),
        mismatch=float(values[3]),
        mismatch_rho=float(values[4]),
        energy=energy,
        work=work,
    )


def restart_budget(solver: Solver) -> None:
    """Zero the works of ``solver``'s budget and start it at the current time."""
    _call(_data.budget_restart, solver._handle)


def interval(a: BudgetReading, b: BudgetReading) -> BudgetInterval:
    """The budget between readings ``a`` and ``b`` (b later, same budget start)."""
    if a.t0 != b.t0:
        raise ValueError("the two readings belong to different budget starts")
    parts = {k: b.energy[k] - a.energy[k] for k in a.energy}
    return BudgetInterval(
        t_start=a.time,
        t_end=b.time,
        delta_energy=b.total_energy - a.total_energy,
        delta_parts=parts,
        work={k: b.work[k] - a.work[k] for k in TERMS},
    )


def powers(readings: list[BudgetReading]) -> tuple[NDArray[np.float64], dict[str, NDArray[np.float64]]]:
    """Mid times and mean power [W/m] of each term between consecutive readings."""
    t = np.array([r.time for r in readings])
    mid = 0.5 * (t[1:] + t[:-1])
    dt = np.diff(t)
    out = {k: np.diff([r.work[k] for r in readings]) / dt for k in TERMS}
    out["dE/dt"] = np.diff([r.total_energy for r in readings]) / dt
    return mid, out
