"""The measured cost model of the MPI slabs: parallel efficiency projected to 16 and 64 ranks.

Two designs of one SF2005 run split into P slabs along x (docs/mpi.md):

- **(a) replicated** (the current kernel): every rank holds all N particles. The pair sums
  are split between the ranks; the per-particle loops, the binning and the reorder are repeated
  on every rank (the replicated fraction, measured with callgrind at P = 1, 2, 3); at each list
  rebuild every rank all-gathers 32 B per particle.
- **(b) halo exchange** (not built): each rank holds its slab and ghost copies of the other
  slabs' particles within the list radius. Per evaluation each rank sends its ghosts' 13
  doubles to its two neighbours; a ghost costs at most the non-pair work of a particle. (b1) is
  (b) with the step's reductions merged into one collective per step (SWIFT's style).

Both designs keep the kernel's measured reduction pattern (``collectives`` per step). The time
of a step on the slowest rank is its compute plus its communication (no overlap)::

    compute_a = t_ps N (f_split imb / P + f_rep)
    compute_b = t_ps (N imb / P + c_ghost g)
    p2p       = evaluations (2 alpha + 104 B g / beta)
    coll      = collectives alpha ceil(log2 P)
    rebuild_a = rebuilds (alpha ceil(log2 P) + 32 B N (P - 1) / P / beta)
    rebuild_b = rebuilds (2 alpha + 320 B g skin / (1 + skin) / beta)      (migration)
    E         = t_ps N / (P step time)

with t_ps the serial time per particle-step, g the ghosts of the rank with most of them and imb
the pair-work imbalance of equal-count cuts (benchmarks/mpi_halo.py). The measured inputs are
the JSON files of benchmarks/mpi_measure.py and mpi_halo.py (``--inputs``, default
docs/bench/2026-12-18_mpicost). Usage::

    python benchmarks/mpi_cost_model.py
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
INPUTS = REPO / "docs" / "bench" / "2026-12-18_mpicost"
#: SF2005, 1 thread, idle (docs/benchmarks.md, "end of the late session": 1.62 M particle-steps/s)
T_PS = 1.0 / 1.62e6
GHOST_BYTES = 8 * 13  #: sph_decomp's nhalo doubles per ghost and evaluation
POSITION_BYTES = 8 * 4  #: (id, x, z, iflag) per particle at a rebuild (gather_positions)
FULL_BYTES = 8 * 40  #: nfull doubles of a migrating particle
SKIN = 0.1


@dataclass(frozen=True)
class Network:
    """Point-to-point latency `alpha` [s] and bandwidth `beta` [B/s]; a collective costs
    `alpha` per stage of a recursive-doubling tree (ceil(log2 P) stages)."""

    name: str
    alpha: float
    beta: float


NETWORKS = (
    # ConnectX-6 HDR adapters: "sub-600 ns latency", 200 Gb/s (NVIDIA ConnectX-6 user manual);
    # 1.5 us adds the MPI stack and switch hops; 12 GB/s is EDR (100 Gb/s), half of HDR.
    Network("InfiniBand (1.5 us, 12 GB/s)", 1.5e-6, 12e9),
    # 10 GbE over TCP: 20-50 us MPI latency, ~1.1 GB/s (shared/docs/scale_out.md section 5).
    Network("10 GbE TCP (25 us, 1.1 GB/s)", 25e-6, 1.1e9),
)


@dataclass(frozen=True)
class Kernel:
    """The measured per-step costs of the kernel."""

    t_ps: float  #: serial time per particle-step [s]
    f_split: float  #: fraction of the serial work that the ranks split (the pair sums)
    f_rep: float  #: fraction that every rank repeats in design (a)
    c_ghost: float  #: cost of a ghost relative to an owned particle in design (b) (upper bound)
    evaluations: float  #: rate evaluations (halo refreshes) per step
    rebuilds: float  #: list rebuilds per step
    collectives: float  #: collectives per step and rank (reductions, all-gathers)


@dataclass(frozen=True)
class Slabs:
    """One particle distribution cut into P equal-count slabs."""

    particles: int
    ranks: int
    ghosts: float  #: ghosts of the rank with the most (list radius)
    imbalance: float  #: pair-work max / mean


def stages(p: int) -> int:
    """Stages of a recursive-doubling collective over `p` ranks (0 for one rank)."""
    return math.ceil(math.log2(p)) if p > 1 else 0


def step_time(
    design: str, k: Kernel, s: Slabs, net: Network, collectives: float | None = None
) -> dict[str, float]:
    """Seconds per step on the slowest rank for `design` ``a`` or ``b``: compute and communication."""
    n, p = s.particles, s.ranks
    coll = k.collectives if collectives is None else collectives
    if p == 1:
        return {"compute": k.t_ps * n, "p2p": 0.0, "collectives": 0.0, "rebuild": 0.0}
    p2p = k.evaluations * (2 * net.alpha + GHOST_BYTES * s.ghosts / net.beta)
    collective = coll * net.alpha * stages(p)
    if design == "a":
        compute = k.t_ps * n * (k.f_split * s.imbalance / p + k.f_rep)
        rebuild = k.rebuilds * (net.alpha * stages(p) + POSITION_BYTES * n * (p - 1) / p / net.beta)
    elif design == "b":
        compute = k.t_ps * (n * s.imbalance / p + k.c_ghost * s.ghosts)
        migrants = s.ghosts * SKIN / (1 + SKIN)
        rebuild = k.rebuilds * (2 * net.alpha + FULL_BYTES * migrants / net.beta)
    else:
        raise ValueError(f"design: expected 'a' or 'b', found {design!r}")
    return {"compute": compute, "p2p": p2p, "collectives": collective, "rebuild": rebuild}


def efficiency(design: str, k: Kernel, s: Slabs, net: Network, collectives: float | None = None) -> float:
    """Parallel efficiency T_1 / (P T_P) of `design` (see `step_time`)."""
    t = sum(step_time(design, k, s, net, collectives).values())
    return k.t_ps * s.particles / (s.ranks * t)


def fit_replicated(ranks: list[int], per_rank: list[float]) -> tuple[float, float]:
    """(f_split, f_rep) of instructions per rank I(P) = a + b / P, least squares, as fractions of a + b."""
    design = np.column_stack([np.ones(len(ranks)), 1.0 / np.asarray(ranks, dtype=float)])
    (a, b), *_ = np.linalg.lstsq(design, np.asarray(per_rank, dtype=float), rcond=None)
    return float(b / (a + b)), float(a / (a + b))


def load_kernel(inputs: Path, t_ps: float = T_PS) -> tuple[Kernel, dict[str, Any]]:
    """The `Kernel` from the measurements in `inputs` (callgrind.json, counts.json)."""
    cg = json.loads((inputs / "callgrind.json").read_text())
    counts = json.loads((inputs / "counts.json").read_text())
    ranks = [row["ranks"] for row in cg]
    per_rank = [float(np.mean(row["kernel_ir_per_particle_step"])) for row in cg]
    f_split, f_rep = fit_replicated(ranks, per_rank)
    pair_share = cg[0]["pair_ir_per_particle_step"][0] / cg[0]["kernel_ir_per_particle_step"][0]
    last = counts[-1]["per_step"]
    kernel = Kernel(
        t_ps=t_ps,
        f_split=f_split,
        f_rep=f_rep,
        c_ghost=1.0 - pair_share,
        evaluations=last["evaluations"],
        rebuilds=last["list_rebuilds"],
        collectives=last["collectives_per_rank"],
    )
    return kernel, {"ranks": ranks, "ir_per_rank": per_rank, "pair_share": pair_share}


def load_slabs(inputs: Path) -> dict[tuple[float, int], Slabs]:
    """The `Slabs` of every (dx, P) in halo.json."""
    rows = json.loads((inputs / "halo.json").read_text())
    return {
        (row["dx"], row["ranks"]): Slabs(
            row["particles"], row["ranks"], row["ghosts_max_list"], row["work_imbalance"]
        )
        for row in rows
    }


def main() -> int:
    """Print the measured inputs and the efficiency table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=Path, default=INPUTS)
    parser.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.005])
    parser.add_argument("--t-ps", type=float, default=T_PS, help="serial seconds per particle-step")
    args = parser.parse_args()
    kernel, fit = load_kernel(args.inputs, args.t_ps)
    slabs = load_slabs(args.inputs)
    print(
        f"inputs: t_ps {kernel.t_ps * 1e6:.3f} us; instructions per rank and particle-step "
        f"{', '.join(f'P={p}: {i:.0f}' for p, i in zip(fit['ranks'], fit['ir_per_rank'], strict=True))}; "
        f"split {kernel.f_split:.3f}, replicated {kernel.f_rep:.3f}; pair share {fit['pair_share']:.3f}; "
        f"per step {kernel.evaluations:.3f} evaluations, {kernel.rebuilds:.4f} rebuilds, "
        f"{kernel.collectives:.2f} collectives"
    )
    check_here(args.inputs, kernel, slabs)
    for net in NETWORKS:
        print(f"\n{net.name}: efficiency E = T1 / (P T_P)")
        print("dx [m]  particles  P   ghosts  imb    (a) replicated  (b) halo  (b1) halo, 1 collective")
        for dx in args.dx:
            for (d, p), s in sorted(slabs.items()):
                if d != dx or p == 1:
                    continue
                ea = efficiency("a", kernel, s, net)
                eb = efficiency("b", kernel, s, net)
                eb1 = efficiency("b", kernel, s, net, collectives=1.0)
                print(
                    f"{dx:<7g} {s.particles:<9d} {p:<3d} {s.ghosts:6.0f}  {s.imbalance:5.3f}  "
                    f"{ea:14.2f}  {eb:8.2f}  {eb1:8.2f}"
                )
    print("\nWhere the time goes (InfiniBand), us per step on the slowest rank:")
    print("dx      P   design  compute  p2p  collectives  rebuild")
    for dx in args.dx:
        for p in (16, 64):
            for design in ("a", "b"):
                t = step_time(design, kernel, slabs[(dx, p)], NETWORKS[0])
                print(
                    f"{dx:<7g} {p:<3d} ({design})     {1e6 * t['compute']:7.1f} {1e6 * t['p2p']:5.1f} "
                    f"{1e6 * t['collectives']:11.1f} {1e6 * t['rebuild']:8.1f}"
                )
    return 0


def check_here(inputs: Path, kernel: Kernel, slabs: dict[tuple[float, int], Slabs]) -> None:
    """The model's compute term against the callgrind counts of the slowest rank (SF2005, dx 0.02),
    and its step time on this machine's measured shared-memory latency and bandwidth."""
    cg = json.loads((inputs / "callgrind.json").read_text())
    lat = {row["ranks"]: row for row in json.loads((inputs / "latency.json").read_text())}
    serial = cg[0]["kernel_ir_per_particle_step"][0]
    alpha = lat[2]["allreduce_2int"]["median_us"] * 1e-6
    beta = 2**20 / (lat[2]["sendrecv_bytes"][str(2**20)]["median_us"] * 1e-6)
    here = Network(f"this VM, 2 ranks ({alpha * 1e6:.1f} us, {beta / 1e9:.1f} GB/s)", alpha, beta)
    print(f"\ncheck on this machine, SF2005 dx 0.02 (network: {here.name}):")
    print("P  slowest rank's instructions / serial  model compute / T1  model E(a) with this network")
    for row in cg[1:]:
        p = row["ranks"]
        measured = max(row["kernel_ir_per_particle_step"]) / serial
        s = slabs[(0.02, p)]
        share = step_time("a", kernel, s, here)["compute"] / (kernel.t_ps * s.particles)
        print(f"{p:<2d} {measured:37.3f}  {share:18.3f}  {efficiency('a', kernel, s, here):9.2f}")


if __name__ == "__main__":
    sys.exit(main())
