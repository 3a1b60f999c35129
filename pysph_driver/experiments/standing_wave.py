"""Linear standing wave in an X-periodic channel: the numerical damping of a scheme.

A periodic channel one wavelength long, still-water depth ``depth``, flat bed of
repulsive (or dynamic) boundary particles, is generated from an SPHysics BOX case. The
fluid starts at the phase of a linear standing wave where the surface is flat and the
velocity is largest,

    u = U cosh kz sin kx,  w = -U sinh kz cos kx,  U = a g k / (omega cosh kh),

so the initial pressure is hydrostatic (as the generator makes it) and no other mode is
excited to first order. The wave amplitude is followed by projecting the particle
velocities on the two horizontal phases of the mode,

    A(t) = |(sum m v.phi_s, sum m v.phi_c)| / (U sum m |phi_s|^2),

which is insensitive to the particle-scale noise of the lattice; the envelope at the
half-period maxima of A gives the temporal damping rate gamma (A ~ exp(-gamma t)), and
gamma / c_g the spatial decay that a progressive wave of the same period would see.
Physical (laminar, nu = 1e-6 m2/s) damping of this wave is gamma ~ 1e-3 1/s, so anything
larger is numerical.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..casefile import parse_case_text
from ..constants import G
from ..generator import generate_all
from ..options import BoundaryCondition
from ..solver.core import Solver, SolverConfig


@dataclass(frozen=True)
class StandingWaveCase:
    """Parameters of the periodic standing-wave channel.

    ``sound_coefficient`` is SPHysics' ``coef`` (c0 = coef sqrt(g h_SWL); the generator
    derives the Tait B from it). ``overrides`` are `SolverConfig` fields replaced after
    generation (for options the case file fixes at generation time they must be
    consistent, e.g. ``i_kernel``).
    """

    wavelength: float = 2.48
    depth: float = 0.34
    dx: float = 0.02
    amplitude: float = 0.03
    kernel: int = 2
    h_coefficient: float = 0.92
    density_filter: int = 1
    filter_period: int = 30
    viscosity: int = 3
    boundary: int = 1
    sound_coefficient: float = 10.0
    overrides: dict[str, float] = field(default_factory=dict)

    def case_text(self) -> str:
        """The SPHysics BOX case file of the channel (X-periodic, no walls)."""
        length = self.wavelength - self.dx  # period = last bed particle + dx
        wall_line = (
            "1.0e-5\t\t\tWall viscosity"
            if self.boundary == BoundaryCondition.REPULSIVE
            else "1\t\t\tndt_DBCPerform"
        )
        lines = [
            "0\t\t\tnew run",
            f"{self.kernel}\t\t\tKernel",
            "1\t\t\tPredictor-corrector",
            f"{self.density_filter}\t\t\tDensity filter",
            *([f"{self.filter_period}\t\t\tndt_FilterPerform"] if self.density_filter else []),
            "0\t\t\tKernel correction",
            f"{self.viscosity}\t\t\tViscosity treatment",
            "1.0e-6\t\t\tViscosity value",
            "0\t\t\tVorticity",
            "1\t\t\tTait",
            f"{self.depth}\t\t\th_SWL",
            f"{self.sound_coefficient:g}\t\t\tcoef",
            f"{self.boundary}\t\t\tBoundary conditions",
            wall_line,
            "1\t\t\tBOX",
            "1\t\t\tSC",
            f"{length},{self.depth + 0.3}\t\tLX, LZ",
            f"{self.dx},{self.dx}\t\tdx, dz",
            "0\t\t\tbeta",
            "1,0,0\t\t\tPeriodic X",
            "0\t\t\tno wall",
            "0\t\t\tno obstacle",
            "0\t\t\tno wavemaker",
            "0\t\t\tno gate",
            "0\t\t\tno floating body",
            "2\t\t\tfill rectangles",
            "0\t\t\tno pressure correction",
            f"0.0,{length}\t\tXMin, XMax",
            f"{self.dx},{self.depth}\t\tZMin, ZMax",
            "0\t\t\tno more regions",
            "1.0,0.1\t\t\ttmax, out",
            "0.0\t\t\tfirst output",
            "0.0005,1.0,-1.0\t\tdetailed recording off",
            "0.0001,1\t\t\tdt, variable",
            "0.2\t\t\tCFL",
            f"{self.h_coefficient}\t\t\th coefficient",
            "0\t\t\tno Riemann solver",
            "1\t\t\tgfortran",
            "2\t\t\tdouble",
        ]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class StandingWaveResult:
    """Amplitude history and damping of one standing-wave run."""

    case: StandingWaveCase
    period_theory: float
    period_sph: float
    times: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    peak_times: NDArray[np.float64]
    peaks: NDArray[np.float64]
    gamma: float
    group_velocity: float
    n_fluid: int
    steps: int

    @property
    def loss_per_period(self) -> float:
        """Fraction of the amplitude lost per wave period, 1 - exp(-gamma T)."""
        return float(1.0 - np.exp(-self.gamma * self.period_theory))

    @property
    def loss_per_wavelength(self) -> float:
        """Spatial loss of a progressive wave over one wavelength, 1 - exp(-gamma L / c_g)."""
        return float(1.0 - np.exp(-self.gamma * self.case.wavelength / self.group_velocity))


def dispersion(wavelength: float, depth: float) -> tuple[float, float]:
    """Linear angular frequency and group velocity of a wave of the given length."""
    k = 2 * np.pi / wavelength
    omega = float(np.sqrt(G * k * np.tanh(k * depth)))
    cg = 0.5 * omega / k * (1 + 2 * k * depth / np.sinh(2 * k * depth))
    return omega, float(cg)


def _mode(k: float, x: NDArray[np.float64], z: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Velocity shapes (u_s, w_s, u_c, w_c) of the sin kx and cos kx phases of the mode."""
    ch, sh, s_kx, c_kx = np.cosh(k * z), np.sinh(k * z), np.sin(k * x), np.cos(k * x)
    return ch * s_kx, -sh * c_kx, ch * c_kx, sh * s_kx


def run_standing_wave(
    case: StandingWaveCase,
    tmax: float,
    sample: float = 0.01,
    on_sample: Callable[[Solver], None] | None = None,
) -> StandingWaveResult:
    """Generate, start and follow the standing wave of ``case`` to ``tmax`` seconds.

    ``on_sample(solver)``, if given, is called at the start and after every ``sample``
    seconds (e.g. to read the energy budget, `pysph_driver.solver.energy_budget`).
    """
    gen = generate_all(parse_case_text(case.case_text(), "<standing wave>"))
    parts, nb = gen.particles, gen.indat.nb
    period = float(np.ptp(parts.x[:nb]) + case.dx)
    k = 2 * np.pi / period
    omega, cg = dispersion(period, case.depth)
    z_bed = float(parts.z[:nb].max())
    x, z = parts.x[nb:], parts.z[nb:] - z_bed
    speed = case.amplitude * G * k / (omega * np.cosh(k * case.depth))
    mode_u, mode_w, _, _ = _mode(k, x, z)
    parts.u[nb:] = speed * mode_u
    parts.w[nb:] = speed * mode_w
    config = SolverConfig.from_indat(gen.indat)
    config = dataclasses.replace(
        config, **{name: type(getattr(config, name))(value) for name, value in case.overrides.items()}
    )
    solver = Solver(config, parts, normals=gen.normals)
    mass = parts.mass[nb:]
    norm = float(np.sum(mass * (mode_u**2 + mode_w**2)))
    times, amp = [0.0], [1.0]
    if on_sample is not None:
        on_sample(solver)
    for i in range(1, int(round(tmax / sample)) + 1):
        solver.advance(i * sample)
        if on_sample is not None:
            on_sample(solver)
        xs, zs = solver.field("x")[nb:], solver.field("z")[nb:] - z_bed
        u, w = solver.field("u")[nb:], solver.field("w")[nb:]
        us, ws, uc, wc = _mode(k, xs, zs)
        a_s = float(np.sum(mass * (u * us + w * ws)))
        a_c = float(np.sum(mass * (u * uc + w * wc)))
        times.append(solver.time)
        amp.append(float(np.hypot(a_s, a_c)) / (speed * norm))
    t, a = np.array(times), np.array(amp)
    half = np.pi / omega
    peak_t, peak_a = [0.0], [1.0]
    for j in range(1, int(tmax / half) + 1):
        sel = np.abs(t - j * half) < half / 4
        if sel.sum() > 2 and t[sel].max() < tmax:
            i = int(np.argmax(a[sel]))
            peak_t.append(float(t[sel][i]))
            peak_a.append(float(a[sel][i]))
    pt, pa = np.array(peak_t), np.array(peak_a)
    gamma = float(-np.polyfit(pt, np.log(pa), 1)[0]) if pt.size > 1 else float("nan")
    period_sph = float(2 * np.mean(np.diff(pt))) if pt.size > 1 else float("nan")
    return StandingWaveResult(
        case=case,
        period_theory=2 * np.pi / omega,
        period_sph=period_sph,
        times=t,
        amplitude=a,
        peak_times=pt,
        peaks=pa,
        gamma=gamma,
        group_velocity=cg,
        n_fluid=int(x.size),
        steps=solver.itime,
    )
