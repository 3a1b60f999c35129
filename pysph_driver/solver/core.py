"""The solver facade: `SolverConfig` and `Solver` on the compiled kernel (`pysph_driver.solver.native`).

The Fortran module ``sph_api`` holds a table of solver instances addressed by
integer handles. `Solver` owns one instance: it copies a `SolverConfig` and a
`ParticleSet` in, drives ``advance`` and copies fields out, always in the
original (SPHysics) particle order. Inside, the kernel keeps the particles in
cell order, so there are no zero-copy views; several solvers can live in one
process.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import G
from ..errors import SolverError
from ..options import PaddleType, Riemann
from ..particles import COLUMNS, ParticleSet
from .native import (  # noqa: F401 - re-exported: library is the public face of the kernel
    _CONFIG_INT,
    _CONFIG_REAL,
    _INT_FIELDS,
    _REAL_FIELDS,
    INT_ARRAYS,
    RIEMANN_ARRAYS,
    STATE_ARRAYS,
    _api,
    _call,
    _data,
    _status,
    _wrap,
    get_num_threads,
    kernel_defaults,
    kernel_values,
    set_num_threads,
)

# Spelt once here: inside Solver, ``np`` is the particle count.
_F64 = NDArray[np.float64]
_I32 = NDArray[np.int32]
_I64 = NDArray[np.int64]

if TYPE_CHECKING:
    from ..legacy.indat import Indat
    from ..legacy.normals import Normals
    from ..legacy.objects import FloatingBodies
    from .motion import GateMotion, PaddleMotion, WedgeMotion


@dataclass(frozen=True)
class SolverConfig:
    """Solver parameters, named as the Fortran ``sph_config`` components.

    Build it from an INDAT record with `SolverConfig.from_indat`. The safety
    limits at the end are sphdrive's own (not SPHysics').
    """

    i_kernel: int
    i_algorithm: int
    i_density_filter: int
    ndt_filter: int
    i_kernel_correction: int
    i_viscos: int
    viscos_val: float
    i_eos: int
    h_swl: float
    coef: float
    b_tait: float
    gamma: float
    rho0: float
    eps: float
    ibc: int
    visc_wall: float
    ndt_dbc: int
    lattice: int
    dx: float
    dz: float
    h: float
    dt: float
    ivar_dt: int
    cfl: float
    i_periodic_x: int = 0
    ndt_verlet: int = 40
    te0: float = 0.0
    i_compat: int = 0  # 1: reproduce the original SPHysics' recorded defects (--sphysics-compat)
    g: float = G
    rho_min_ratio: float = 0.5
    rho_max_ratio: float = 2.0
    dt_min: float = 1.0e-10
    max_lost_fraction: float = 0.5
    skin: float = 0.1
    i_riemann: int = 0  # 0 none, 1 conservative (Vila), 2 non-conservative (Parshikov)
    i_tvd: int = 0  # 1: MUSCL reconstruction with the beta-minmod limiter
    beta_lim: float = 1.0
    i_budget: int = 0  # 1: the energy budget diagnostic (pysph_driver.solver.energy_budget; issue 16)
    i_shifting: int = 0  # particle shifting (options.Shifting; fortran/sph_shift.f90): 0 off
    shift_a: float = 2.0  # Fickian coefficient A of D = A h |u| dt (Skillen et al. 2013)
    shift_r: float = 0.2  # anti-clustering coefficient R (Lind et al. 2012)
    shift_n: int = 4  # anti-clustering exponent n (Lind et al. 2012)
    shift_max: float = 0.1  # cap of the shift per step [dx]
    shift_fs: float = 1.5  # free surface where div r < shift_fs (2 in the 2-D bulk)
    i_sps: int = 0  # SPS model of i_viscos = 3: 0 static, 1 dynamic (options.SpsModel; issue 16)
    # the low-dissipation scheme (fortran/sph_ac_modern.f90; pysph_driver.solver.numerics, --numerics modern)
    i_density_diffusion: int = 0  # DensityDiffusion: 1 delta-SPH (Molteni-Colagrossi + Fourtakas)
    delta_sph: float = 0.1  # delta of the density diffusion
    i_pressure_gradient: int = 0  # PressureGradient: 1 symmetric corrected gradient
    grad_det_lo: float = 0.5  # corrected gradient: det M at or below which L = I (free surface)
    grad_det_hi: float = 0.8  # ... at or above which L = M^-1

    @classmethod
    def from_indat(cls, indat: Indat, **overrides: float) -> SolverConfig:
        """Map the INDAT record (docs/spec/formats.md §INDAT) to the solver's names."""
        return cls(**{**cls.indat_values(indat), **overrides})

    @staticmethod
    def indat_values(indat: Indat) -> dict[str, Any]:
        """The fields that the INDAT record sets (`from_indat` without overrides); see `option_fields`."""
        values: dict[str, Any] = dict(  # int and float fields
            i_kernel=indat.i_kernel,
            i_algorithm=indat.i_algorithm,
            i_density_filter=indat.i_densityFilter,
            ndt_filter=indat.ndt_FilterPerform,
            i_kernel_correction=indat.i_kernelcorrection,
            i_viscos=indat.i_viscos,
            viscos_val=indat.viscos_val,
            i_eos=indat.i_EoS,
            h_swl=indat.h_SWL,
            coef=indat.coef,
            b_tait=indat.B,
            gamma=indat.gamma,
            rho0=indat.rho0,
            eps=indat.eps,
            ibc=indat.iBC,
            visc_wall=indat.visc_wall,
            ndt_dbc=max(indat.ndt_DBCPerform, 1),
            lattice=indat.lattice,
            dx=indat.dx,
            dz=indat.dz,
            h=indat.h,
            dt=indat.dt,
            ivar_dt=indat.ivar_dt,
            cfl=indat.CFL_number,
            i_periodic_x=indat.i_periodicOBs_x,
            ndt_verlet=max(indat.ndt_VerletPerform, 1),
            te0=indat.TE0,
            i_riemann=indat.iRiemannSolver,
            i_tvd=indat.iTVD if indat.iRiemannSolver > Riemann.NONE else 0,
            beta_lim=indat.beta_lim if indat.iRiemannSolver > Riemann.NONE else 1.0,
        )
        if indat.iRiemannSolver > Riemann.NONE:
            # SPHysics runs a Riemann solver without a density filter (docs/spec/riemann.md §riemann)
            values["i_density_filter"] = 0
        return values


def option_fields(indat: Indat) -> tuple[str, ...]:
    """The `SolverConfig` fields that INDAT does not set: the run's options (compat, shifting, ...).

    Derived from `SolverConfig.indat_values`, so a new field is an option until the INDAT
    mapping sets it; ``--resume`` restores exactly these from the checkpoint.
    """
    from_file = SolverConfig.indat_values(indat)
    return tuple(f.name for f in fields(SolverConfig) if f.name not in from_file)


class Solver:
    """One Fortran solver instance holding one run.

    Parameters
    ----------
    config
        Solver parameters.
    particles
        Initial particles in SPHysics order. Their pressure column is
        recomputed from the density, as SPHysics does on reading IPART.
    normals
        NORMALS.init neighbour pointers, required for the repulsive boundary (iBC = 1).
    paddle, gate, wedge
        Prescribed motion of the forced-moving boundary particles.
    bodies
        Floating bodies (``Floating_Bodies.txt``) owning the particles nbfm+1..nb; their
        spin is read in the sign of the file (see ``sph_api::set_floating_bodies``).
    """

    def __init__(
        self,
        config: SolverConfig,
        particles: ParticleSet,
        *,
        normals: Normals | None = None,
        paddle: PaddleMotion | None = None,
        gate: GateMotion | None = None,
        bodies: FloatingBodies | None = None,
        wedge: WedgeMotion | None = None,
    ) -> None:
        self._handle = 0
        self._handle = int(_api.api_create())
        h = self._handle
        for name, value in asdict(config).items():
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise SolverError(f"configuration {name} = {value!r} is not a number")
            if isinstance(value, int):
                if name not in _CONFIG_INT:
                    raise SolverError(f"the kernel has no integer configuration component {name!r}")
                _call(_data.set_config_int, h, _CONFIG_INT[name], value)
            else:
                if name not in _CONFIG_REAL:
                    raise SolverError(f"the kernel has no real configuration component {name!r}")
                _call(_data.set_config_real, h, _CONFIG_REAL[name], float(value))
        self.config = config
        _call(_api.api_allocate, h, particles.np, particles.nb, particles.nbf, particles.nbfm)
        self.nb = particles.nb
        self.nbf = particles.nbf
        self.nbfm = particles.nbfm
        self._np = particles.np
        for name in COLUMNS:
            self.set_field(name, getattr(particles, name))
        if normals is not None and particles.nb > 0:
            if len(normals.i_minus1) != particles.nb:
                raise SolverError(
                    f"NORMALS.init has {len(normals.i_minus1)} rows for {particles.nb} boundary particles"
                )
            _call(
                _data.set_boundary_pointers,
                h,
                particles.nb,
                np.ascontiguousarray(normals.i_minus1, dtype=np.int32),
                np.ascontiguousarray(normals.i_plus1, dtype=np.int32),
            )
        _call(_api.api_initialise, h)
        if paddle is not None:
            self._set_paddle(paddle)
        if gate is not None:
            _call(_api.set_gate, h, gate.first, gate.last, gate.vx, gate.vz, gate.t0, gate.zmax)
        if wedge is not None:
            t = np.ascontiguousarray(wedge.table, dtype=np.float64)
            _call(
                _api.set_wedge,
                h,
                wedge.first,
                wedge.last,
                float(wedge.slope),
                len(t),
                t[:, 0].copy(),
                t[:, 1].copy(),
            )
        self.n_bodies = 0
        if bodies is not None and bodies.iopt_FloatingBodies == 1 and bodies.bodies:
            self._set_bodies(bodies)

    def _set_bodies(self, fb: FloatingBodies) -> None:
        b = fb.bodies

        def col(name: str) -> NDArray[np.float64]:
            return np.array([float(getattr(x, name)) for x in b])

        last = np.array([x.nb_FB for x in b], dtype=np.int32)
        _call(
            _api.set_floating_bodies,
            self._handle,
            len(b),
            last,
            col("bigMass"),
            col("bigInertiaYY"),
            col("friction_coeff"),
            col("Box_XC"),
            col("Box_ZC"),
            col("bigU"),
            col("bigW"),
            col("bigOmega"),
        )
        self.n_bodies = len(b)

    def body_state(self) -> NDArray[np.float64]:
        """``(n_bodies, 9)``: X, Z, U, W, Omega (sign of the file), angle, Fx, Fz, torque of each body.

        The angle is the rotation since the start (anticlockwise, rad); the force and
        torque are the pair sums of the last evaluation, gravity excluded.
        """
        out = np.zeros((self.n_bodies, 9), order="F")
        if self.n_bodies:
            _call(_api.get_floating_bodies, self._handle, self.n_bodies, out)
        return np.ascontiguousarray(out)

    def set_body_angles(self, angles: ArrayLike) -> None:
        """Set the angles [rad, anticlockwise] the bodies have turned through since t = 0.

        For a restart whose particles and body centres are those of a later time (an SPHysics
        restart, `pysph_driver.run.legacy_restart`): the particles' rigid offsets become the
        current arms rotated back by these angles.
        """
        th = np.ascontiguousarray(np.asarray(angles, dtype=np.float64).ravel())
        _call(_api.set_floating_angles, self._handle, len(th), th)

    def __del__(self) -> None:
        handle = getattr(self, "_handle", 0)
        if handle and _api is not None:
            _api.api_destroy(handle)
            self._handle = 0

    def _set_paddle(self, paddle: PaddleMotion) -> None:
        n = max(len(paddle.period), 1)

        def arr(values: tuple[float, ...]) -> NDArray[np.float64]:
            out = np.zeros(n)
            out[: len(values)] = values
            return out

        _call(
            _api.set_paddle,
            self._handle,
            paddle.paddle_type,
            paddle.first,
            paddle.last,
            paddle.paddle_swl,
            paddle.flap_length,
            paddle.stroke,
            len(paddle.period) if paddle.paddle_type != PaddleType.TABLE else n,
            arr(paddle.amplitude),
            arr(paddle.period) if paddle.paddle_type != PaddleType.TABLE else np.ones(n),
            arr(paddle.twinitial),
        )
        if paddle.paddle_type == PaddleType.TABLE and paddle.table is not None:
            t = np.ascontiguousarray(paddle.table, dtype=np.float64)
            _call(_api.set_paddle_table, self._handle, len(t), t[:, 0].copy(), t[:, 1].copy(), t[:, 2].copy())

    # -- state -------------------------------------------------------------
    def field(self, name: str) -> NDArray:
        """A copy of a per-particle array (see `STATE_ARRAYS`) in the original particle order."""
        if name not in STATE_ARRAYS and name not in RIEMANN_ARRAYS:
            raise KeyError(f"unknown state array {name!r}; known: {', '.join(STATE_ARRAYS)}")
        out: NDArray[np.int32] | NDArray[np.float64]
        if name in INT_ARRAYS:
            out = np.zeros(self._np, dtype=np.int32)
            _call(_data.get_int_field, self._handle, _INT_FIELDS[name], self._np, out)
        else:
            out = np.zeros(self._np)
            _call(_data.get_field, self._handle, _REAL_FIELDS[name], self._np, out)
        return out

    def set_field(self, name: str, values: ArrayLike) -> None:
        """Set a per-particle array (see `STATE_ARRAYS`) from values in the original order.

        A scalar is broadcast. Setting ``x``, ``z`` or ``iflag`` rebuilds the neighbour list
        at the next evaluation.
        """
        if name not in STATE_ARRAYS:
            raise KeyError(f"unknown state array {name!r}; known: {', '.join(STATE_ARRAYS)}")
        dtype = np.int32 if name in INT_ARRAYS else np.float64
        arr = np.ascontiguousarray(np.broadcast_to(np.asarray(values, dtype=dtype), (self._np,)))
        if name in INT_ARRAYS:
            _call(_data.set_int_field, self._handle, _INT_FIELDS[name], self._np, arr)
        else:
            _call(_data.set_field, self._handle, _REAL_FIELDS[name], self._np, arr)

    def particles(self) -> ParticleSet:
        """A copy of the current particles in SPHysics order."""
        x, z, u, w, rho, p, mass = (self.field(c) for c in COLUMNS)
        return ParticleSet(x, z, u, w, rho, p, mass, nb=self.nb, nbf=self.nbf, nbfm=self.nbfm)

    def _status(self) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
        return _status(self._handle)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self._status()[0][0])

    @property
    def itime(self) -> int:
        """Steps taken."""
        return int(self._status()[1][0])

    @property
    def dt(self) -> float:
        """The next time step [s]."""
        return float(self._status()[0][1])

    @property
    def dt_record(self) -> tuple[float, float, float]:
        """(dt1, dt2, dt_new) of the last evaluation, the DT file's columns."""
        r = self._status()[0]
        return float(r[2]), float(r[3]), float(r[4])

    @property
    def nlost(self) -> int:
        """Fluid particles that have left the domain."""
        return int(self._status()[1][1])

    @property
    def np(self) -> int:
        """Number of particles."""
        return self._np

    @property
    def list_builds(self) -> int:
        """Neighbour-list builds so far (diagnostics)."""
        return int(self._status()[1][6])

    @property
    def reorders(self) -> int:
        """In-place reorders of the particles into cell order so far (diagnostics)."""
        return int(self._status()[1][7])

    # -- actions -----------------------------------------------------------
    def advance(self, t_end: float, max_steps: int = 2**31 - 1) -> int:
        """Take steps while ``time < t_end`` (at most ``max_steps``); return the steps taken."""
        return int(_call(_api.advance, self._handle, float(t_end), int(max_steps)))

    def step(self, n: int = 1) -> int:
        """Take exactly ``n`` steps."""
        return self.advance(np.inf, n)

    def checkpoint(self) -> tuple[_F64, _I32]:
        """The complete run state (between steps) as two buffers, for `restore`.

        Everything that carries information from one step to the next is in
        them, in the kernel's internal (cell) order, the neighbour list
        included, so that a run restored from them continues bit-identically.
        The configuration and the prescribed motion are not: rebuild the
        solver from the same inputs first.
        """
        n = np.zeros(2, dtype=np.int32)
        _call(_data.checkpoint_size, self._handle, n)
        nr, ni = int(n[0]), int(n[1])
        r = np.zeros(nr, dtype=np.float64)
        iv = np.zeros(ni, dtype=np.int32)
        _call(_data.checkpoint_get, self._handle, nr, ni, r, iv)
        return r, iv

    def restore(self, r: ArrayLike, iv: ArrayLike) -> None:
        """Replace the run state by a `checkpoint` of a solver with the same configuration and particles."""
        r = np.ascontiguousarray(r, dtype=np.float64)
        iv = np.ascontiguousarray(iv, dtype=np.int32)
        _call(_data.checkpoint_put, self._handle, r.size, iv.size, r, iv)

    def set_restart_clock(self, time: float, itime: int, dt: float) -> None:
        """Continue as SPHysics' restart does (RESTART's time, steps and next dt;
        docs/spec/clocks.md §legacy-restart)."""
        _call(_data.set_restart_clock, self._handle, float(time), int(itime), float(dt))

    def request_stop(self, stop: bool = True) -> None:
        """Ask an `advance` running in another thread to return before its next step.

        The request stays set (later calls of `advance` take no step) until it is
        cleared with ``request_stop(False)``. Safe to call while `advance` runs:
        the kernel releases the GIL there and reads the flag atomically.
        """
        _call(_api.request_stop, self._handle, 1 if stop else 0)

    def evaluate_rates(self) -> None:
        """Evaluate the rates at the current state (no step); see `field`."""
        _call(_api.evaluate_rates, self._handle)

    def compute_vorticity(self) -> _F64:
        """Velocity gradients and vorticity dw/dx - du/dz (seed Eq. 14) at the current state.

        Returns the vorticity (zero for boundary particles); the gradients are
        the fields ``dudx``, ``dudz``, ``dwdx``, ``dwdz``.
        """
        _call(_api.compute_vorticity, self._handle)
        return self.field("vort")

    def place_boundaries_at(self, t: float) -> None:
        """Move the paddle and gate particles to where they are at time ``t``."""
        _call(_api.place_boundaries_at, self._handle, float(t))

    def density_filter(self) -> None:
        """Apply the configured density filter once, now."""
        _call(_api.density_filter, self._handle)

    def apply_pending_filter(self) -> bool:
        """Apply now a density filter due after the last step (else applied before the next one).

        SPHysics filters after the PART output of a step and before its DETPART output
        (docs/spec/clocks.md §loop); returns whether a filter was due.
        """
        return bool(_call(_api.apply_pending_filter, self._handle))

    def energy(self) -> _F64:
        """``[time, Ek, Ep, TE]`` of the fluid then ``[Ek, Ep, TE]`` of the boundaries (ENERGY row)."""
        e = np.zeros(7)
        _call(_data.energy, self._handle, e)
        return e

    def eos(self, rho: ArrayLike) -> tuple[_F64, _F64]:
        """Pressure and sound speed of the configured EoS at densities ``rho``."""
        rho = np.ascontiguousarray(rho, dtype=np.float64).ravel()
        p = np.zeros_like(rho)
        cs = np.zeros_like(rho)
        _call(_data.eos_values, self._handle, rho.size, rho, p, cs)
        return p, cs

    def eos_density(self, p: ArrayLike) -> _F64:
        """Density of the configured EoS at pressures ``p``."""
        p = np.ascontiguousarray(p, dtype=np.float64).ravel()
        rho = np.zeros_like(p)
        _call(_data.eos_density, self._handle, p.size, p, rho)
        return rho

    def neighbour_pairs(self, max_pairs: int | None = None) -> _I64:
        """All pairs (i < j, 0-based) of active particles closer than 2h, from the cell grid."""
        cap = max_pairs or 64 * self.np
        pi = np.zeros(cap, dtype=np.int32)
        pj = np.zeros(cap, dtype=np.int32)
        npairs = int(_call(_data.neighbour_pairs, self._handle, cap, pi, pj)[0])
        return np.column_stack([pi[:npairs], pj[:npairs]]).astype(np.int64) - 1
