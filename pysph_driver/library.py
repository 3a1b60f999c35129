"""The compiled Fortran kernel: import guard, configuration and error translation.

The Fortran module ``sph_api`` holds exactly one run per process. `Solver`
is the only Python object that talks to it: it copies a `SolverConfig` and a
`ParticleSet` in, drives ``advance`` and exposes the state arrays as
zero-copy float64 views.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .errors import NumericalInstability, SolverError
from .particles import COLUMNS, ParticleSet

if TYPE_CHECKING:
    from .legacy.indat import Indat
    from .legacy.normals import Normals
    from .motion import GateMotion, PaddleMotion

# OpenMP threads that spin while waiting steal the cores from any other busy process (a second
# run, a test suite): with two 2-thread runs on 2 cores, each ran ~10x slower. Sleeping waiters
# cost 1-3 % on an idle machine and keep the speed under contention (docs/benchmarks.md).
# libgomp reads this when the extension is loaded; an explicit OMP_WAIT_POLICY wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

try:
    from . import _sphwrap as _wrap
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError(
        "the compiled sphdrive kernel (pysph_driver._sph) could not be imported; "
        "install the package with `pip install .` (needs gfortran): " + str(exc)
    ) from exc

_api = _wrap.sph_api

STATE_ARRAYS: tuple[str, ...] = (
    "x", "z", "u", "w", "rho", "p", "mass", "cs", "te", "iflag",
    "dudt", "dwdt", "drhodt", "dtedt", "xcor", "zcor",
    "dudx", "dudz", "dwdx", "dwdz", "vort", "sps_xx", "sps_xz", "sps_zz",
    "l11", "l12", "l21", "l22",
)
"""Per-particle arrays of the Fortran state, readable as zero-copy views."""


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
    g: float = 9.81
    rho_min_ratio: float = 0.5
    rho_max_ratio: float = 2.0
    dt_min: float = 1.0e-10
    max_lost_fraction: float = 0.5

    @classmethod
    def from_indat(cls, indat: Indat, **overrides: float) -> SolverConfig:
        """Map the INDAT record (``sphysics_reference.md`` §4.1) to the solver's names."""
        values = dict(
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
        )
        values.update(overrides)
        return cls(**values)


def _call(func, *args):  # noqa: ANN001, ANN202 - thin wrapper over generated code
    """Call a wrapped Fortran routine and translate its error into an exception."""
    try:
        result = func(*args)
    except RuntimeError as exc:
        message = str(exc).strip()
        st = _api.state
        if message.startswith("numerical instability"):
            particle = int(st.err_particle)
            raise NumericalInstability(
                f"{message} (t = {st.err_time:.6g} s, step {st.err_step}"
                + (f", particle {particle})" if particle else ")"),
                time=float(st.err_time),
                step=int(st.err_step),
                particle=particle,
            ) from None
        raise SolverError(message) from None
    # The generated extension also returns the (ierr, errmsg) outputs.
    if isinstance(result, tuple) and len(result) >= 2 and isinstance(result[-1], bytes | str):
        result = result[:-2]
        return result[0] if len(result) == 1 else (result or None)
    return result


def set_num_threads(n: int) -> None:
    """Set the OpenMP thread count of the kernel."""
    _api.set_num_threads(int(n))


def get_num_threads() -> int:
    """The OpenMP thread count a parallel region of the kernel will use."""
    return int(_api.get_num_threads())


def kernel_values(
    i_kernel: int, h: float, rx: NDArray[np.float64], rz: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Evaluate kernel ``i_kernel`` at pair vectors (rx, rz): returns W, dW/dx, dW/dz."""
    rx = np.ascontiguousarray(rx, dtype=np.float64).ravel()
    rz = np.ascontiguousarray(rz, dtype=np.float64).ravel()
    w = np.zeros_like(rx)
    gx = np.zeros_like(rx)
    gz = np.zeros_like(rx)
    _call(_api.kernel_values, int(i_kernel), float(h), rx.size, rx, rz, w, gx, gz)
    return w, gx, gz


class Solver:
    """The Fortran solver holding one run (one per process).

    Parameters
    ----------
    config
        Solver parameters.
    particles
        Initial particles in SPHysics order. Their pressure column is
        recomputed from the density, as SPHysics does on reading IPART.
    normals
        NORMALS.init neighbour pointers, required for the repulsive boundary (iBC = 1).
    paddle, gate
        Prescribed motion of the forced-moving boundary particles.
    """

    def __init__(
        self,
        config: SolverConfig,
        particles: ParticleSet,
        *,
        normals: Normals | None = None,
        paddle: PaddleMotion | None = None,
        gate: GateMotion | None = None,
    ) -> None:
        _api.api_reset()
        cfg = _api.config
        for name, value in asdict(config).items():
            setattr(cfg, name, value)
        self.config = config
        _call(_api.api_allocate, particles.np, particles.nb, particles.nbf, particles.nbfm)
        st = _api.state
        for name in COLUMNS:
            getattr(st, name)[:] = getattr(particles, name)
        if normals is not None and particles.nb > 0:
            if len(normals.i_minus1) != particles.nb:
                raise SolverError(
                    f"NORMALS.init has {len(normals.i_minus1)} rows for {particles.nb} boundary particles"
                )
            st.bp_minus[:] = normals.i_minus1
            st.bp_plus[:] = normals.i_plus1
        _call(_api.api_initialise)
        if paddle is not None:
            self._set_paddle(paddle)
        if gate is not None:
            _call(_api.set_gate, gate.first, gate.last, gate.vx, gate.vz, gate.t0, gate.zmax)
        self.nb = particles.nb
        self.nbf = particles.nbf
        self.nbfm = particles.nbfm

    @staticmethod
    def _set_paddle(paddle: PaddleMotion) -> None:
        n = max(len(paddle.period), 1)

        def arr(values: tuple[float, ...]) -> NDArray[np.float64]:
            out = np.zeros(n)
            out[: len(values)] = values
            return out

        _call(_api.set_paddle, paddle.paddle_type, paddle.first, paddle.last, paddle.paddle_swl,
              paddle.flap_length, paddle.stroke, len(paddle.period) if paddle.paddle_type != 3 else n,
              arr(paddle.amplitude), arr(paddle.period) if paddle.paddle_type != 3 else np.ones(n),
              arr(paddle.twinitial))
        if paddle.paddle_type == 3 and paddle.table is not None:
            t = np.ascontiguousarray(paddle.table, dtype=np.float64)
            _call(_api.set_paddle_table, len(t), t[:, 0].copy(), t[:, 1].copy(), t[:, 2].copy())

    # -- state -------------------------------------------------------------
    def view(self, name: str) -> NDArray:
        """Zero-copy view of a per-particle Fortran array (see `STATE_ARRAYS`).

        The view is valid until the next `Solver` is created; do not keep it longer.
        """
        if name not in STATE_ARRAYS:
            raise KeyError(f"unknown state array {name!r}; known: {', '.join(STATE_ARRAYS)}")
        return getattr(_api.state, name)

    def particles(self) -> ParticleSet:
        """A copy of the current particles in SPHysics order."""
        st = _api.state
        return ParticleSet(
            *(np.array(getattr(st, c), dtype=np.float64) for c in COLUMNS),
            nb=self.nb, nbf=self.nbf, nbfm=self.nbfm,
        )

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(_api.state.time)

    @property
    def itime(self) -> int:
        """Steps taken."""
        return int(_api.state.itime)

    @property
    def dt(self) -> float:
        """The next time step [s]."""
        return float(_api.state.dt)

    @property
    def dt_record(self) -> tuple[float, float, float]:
        """(dt1, dt2, dt_new) of the last evaluation, the DT file's columns."""
        st = _api.state
        return float(st.dt1), float(st.dt2), float(st.dt_new)

    @property
    def nlost(self) -> int:
        """Fluid particles that have left the domain."""
        return int(_api.state.nlost)

    @property
    def np(self) -> int:
        """Number of particles."""
        return int(_api.state.np)

    # -- actions -----------------------------------------------------------
    def advance(self, t_end: float, max_steps: int = 2**31 - 1) -> int:
        """Take steps while ``time < t_end`` (at most ``max_steps``); return the steps taken."""
        return int(_call(_api.advance, float(t_end), int(max_steps)))

    def step(self, n: int = 1) -> int:
        """Take exactly ``n`` steps."""
        return self.advance(np.inf, n)

    def evaluate_rates(self) -> None:
        """Evaluate the rates at the current state (no step); see `view`."""
        _call(_api.evaluate_rates)

    def compute_vorticity(self) -> NDArray[np.float64]:
        """Velocity gradients and vorticity dw/dx - du/dz (seed Eq. 14) at the current state.

        Returns a copy of the vorticity (zero for boundary particles); the
        gradients are in the views ``dudx``, ``dudz``, ``dwdx``, ``dwdz``.
        """
        _call(_api.compute_vorticity)
        return np.array(_api.state.vort, dtype=np.float64)

    def place_boundaries_at(self, t: float) -> None:
        """Move the paddle and gate particles to where they are at time ``t``."""
        _call(_api.place_boundaries_at, float(t))

    def density_filter(self) -> None:
        """Apply the configured density filter once, now."""
        _call(_api.density_filter)

    def energy(self) -> NDArray[np.float64]:
        """``[time, Ek, Ep, TE]`` of the fluid then ``[Ek, Ep, TE]`` of the boundaries (ENERGY row)."""
        e = np.zeros(7)
        _api.energy(e)
        return e

    def eos(self, rho: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Pressure and sound speed of the configured EoS at densities ``rho``."""
        rho = np.ascontiguousarray(rho, dtype=np.float64).ravel()
        p = np.zeros_like(rho)
        cs = np.zeros_like(rho)
        _call(_api.eos_values, rho.size, rho, p, cs)
        return p, cs

    def eos_density(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """Density of the configured EoS at pressures ``p``."""
        p = np.ascontiguousarray(p, dtype=np.float64).ravel()
        rho = np.zeros_like(p)
        _api.eos_density(p.size, p, rho)
        return rho

    def neighbour_pairs(self, max_pairs: int | None = None) -> NDArray[np.int64]:
        """All pairs (i < j, 0-based) of active particles closer than 2h, from the cell list."""
        cap = max_pairs or 64 * self.np
        pi = np.zeros(cap, dtype=np.int32)
        pj = np.zeros(cap, dtype=np.int32)
        npairs = int(_call(_api.neighbour_pairs, cap, pi, pj)[0])
        return np.column_stack([pi[:npairs], pj[:npairs]]).astype(np.int64) - 1
