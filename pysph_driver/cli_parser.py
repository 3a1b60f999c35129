"""The ``sphdrive`` argument parser: commands, options and their checks (no command runs here)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import __version__
from .cli_sweep import add_sweep_parser
from .errors import EXIT_CODES, InputPathError

__all__ = ["UsageError", "build_parser"]


class UsageError(InputPathError):
    """A combination of command-line arguments that does not make sense (exit 2)."""


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def _nonnegative_float(text: str) -> float:
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be 0 or positive, got {text}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``sphdrive``."""
    parser = argparse.ArgumentParser(
        prog="sphdrive",
        description="2-D SPH for near-shore wave breaking, compatible with SPHysics case files and outputs.",
        epilog="exit status:\n" + "\n".join(f"  {code:>3}  {text}" for code, text in EXIT_CODES.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"sphdrive {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser(
        "run",
        help="generate, solve and write the legacy outputs of a case file",
        description="Generate the particles of an SPHysics case file, write INDAT and "
        "IPART, run the solver and write PART_####, EPART, DT, ENERGY, RESTART.",
    )
    run.add_argument("case", type=Path, nargs="?", help="SPHysics case file (SPHYSICSgen2D input)")
    run.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="RUNDIR",
        help="continue the interrupted or finished run in RUNDIR from its last checkpoint "
        "(bit-identical to an uninterrupted run) to --tmax; default: an interrupted "
        "run's own tmax, a finished run's case tmax (INDAT)",
    )
    run.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="RUNDIR",
        help="run directory (default: runs/<case name>)",
    )
    run.add_argument(
        "--tmax",
        type=_positive_float,
        default=None,
        metavar="T",
        help="simulated end time [s], overriding the case file",
    )
    run.add_argument(
        "--threads",
        type=_positive_int,
        default=None,
        metavar="N",
        help="OpenMP threads (default: OMP_NUM_THREADS or all cores)",
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an earlier run in RUNDIR (only files sphdrive wrote are removed; a "
        "directory holding other files, the case file or the current directory is refused)",
    )
    _size_option(run)
    _compat_option(run)
    _shifting_option(run)
    _sps_option(run)
    _numerics_option(run)
    _gauge_options(run, "default: <case>.gauges.csv next to the case file, if present")
    _vtk_option(run)
    _control_options(run)
    run.add_argument("-q", "--quiet", action="store_true", help="no progress output (run.log still gets it)")

    check = sub.add_parser("check", help="parse and validate a case file and print a readable summary")
    check.add_argument("case", type=Path, help="SPHysics case file")
    _size_option(check)

    gen = sub.add_parser("generate", help="write the legacy input files of a case (SPHYSICSgen2D)")
    gen.add_argument("case", type=Path, help="SPHysics case file")
    gen.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="case directory")
    gen.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the files of an earlier generate/run in DIR (as for run --overwrite)",
    )
    _size_option(gen)
    _compat_option(gen)

    solve = sub.add_parser(
        "solve",
        help="run the solver in an existing legacy case directory",
        description="Run the solver on INDAT, IPART (and NORMALS.init, wavemaker, gate) "
        "in DIR, e.g. as written by the original SPHYSICSgen2D; the outputs "
        "go into DIR (as the original solver does) or into RUNDIR with -o.",
    )
    solve.add_argument("directory", type=Path, help="directory with INDAT and IPART")
    solve.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="RUNDIR",
        help="a new run directory for the outputs (the inputs are copied into it)",
    )
    solve.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the outputs of an earlier run (PART_####, DT, ...; never the inputs)",
    )
    solve.add_argument("--tmax", type=_positive_float, default=None, metavar="T")
    _compat_option(solve)
    _shifting_option(solve)
    _sps_option(solve)
    _numerics_option(solve)
    solve.add_argument("--threads", type=_positive_int, default=None, metavar="N")
    solve.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in DIR from its last checkpoint (see run --resume)",
    )
    _gauge_options(solve, "default: none")
    _vtk_option(solve)
    _control_options(solve)
    solve.add_argument("-q", "--quiet", action="store_true")

    conv = sub.add_parser(
        "convert",
        help="PART files to CF NetCDF gauge datasets or a ParaView series",
        description="Sample the PART files of DIR (with its INDAT and DT; from sphdrive or "
        "the original SPHysics) at the gauges and write OUT.nc (surface "
        "elevation, featureType timeSeries) and OUT_profiles.nc (velocity, "
        "pressure, vorticity profiles, timeSeriesProfile); with --vtk, write "
        "the particles as VTP files and particles.pvd for ParaView.",
    )
    conv.add_argument("directory", type=Path, help="run directory with INDAT, DT and PART_####")
    conv.add_argument(
        "--gauges", type=Path, default=None, metavar="FILE", help="gauge CSV: name,x (with -o OUT.nc)"
    )
    conv.add_argument("-o", "--output", type=Path, default=None, metavar="OUT.nc")
    conv.add_argument(
        "--vtk",
        type=Path,
        default=None,
        metavar="VTKDIR",
        help="also (or only) write the ParaView series of the particles into VTKDIR: "
        "IPART/PART_####/EPART.vtp and particles.pvd (open that in ParaView)",
    )
    conv.add_argument(
        "--overwrite", action="store_true", help="replace the files of an earlier convert --vtk in VTKDIR"
    )
    conv.add_argument(
        "--still-water-level",
        type=float,
        default=None,
        metavar="Z",
        help="still-water level [m] (default: the filled water level at the gauges in "
        "IPART, with a warning where it is not h_SWL; h_SWL of INDAT without IPART)",
    )

    an = sub.add_parser(
        "analyze",
        help="surf-zone analysis of a run's gauge files (NetCDF + CSV summary)",
        description="Wave height and period, set-up, phase-averaged surface and velocity, "
        "undertow, mass transport, mean velocity and vorticity profiles, "
        "turbulence and crest celerity from gauges.nc and gauges_profiles.nc.",
    )
    an.add_argument("gauges", type=Path, help="gauges.nc (its <stem>_profiles.nc is found automatically)")
    an.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="ANALYSIS.nc",
        help="default: analysis.nc next to GAUGES.nc; the CSV goes alongside",
    )
    an.add_argument(
        "--period",
        type=_positive_float,
        default=None,
        metavar="T",
        help="wave period [s] (default: the run's wavemaker, else estimated)",
    )
    an.add_argument(
        "--periods",
        type=_positive_int,
        default=None,
        metavar="N",
        help="analyse the last N whole periods (default 10, after 3 periods of start-up)",
    )
    an.add_argument("--start", type=float, default=None, metavar="T0", help="window start [s]")
    an.add_argument("--end", type=float, default=None, metavar="T1", help="window end [s]")

    pl = sub.add_parser(
        "plot",
        help="figures of an analysis (PNG and PDF)",
        description="The figures of Makris, Memos & Krestenitis: H and set-up along the "
        "flume, phase-averaged surface and velocity, mean velocity vectors and "
        "profiles, turbulence, gauge time series, particle snapshots.",
    )
    pl.add_argument("analysis", type=Path, help="ANALYSIS.nc from sphdrive analyze")
    pl.add_argument(
        "--gauges",
        type=Path,
        default=None,
        metavar="GAUGES.nc",
        help="default: gauges.nc next to ANALYSIS.nc",
    )
    pl.add_argument(
        "--run",
        type=Path,
        default=None,
        metavar="RUNDIR",
        help="run directory, for the particle snapshots (PART files)",
    )
    pl.add_argument(
        "-o", "--output", type=Path, default=None, metavar="DIR", help="default: figures/ next to ANALYSIS.nc"
    )
    pl.add_argument(
        "--gauge",
        action="append",
        dest="names",
        default=None,
        metavar="NAME",
        help="gauge to show (repeatable; default: the paper's)",
    )
    add_sweep_parser(sub)
    return parser


def _compat_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sphysics-compat",
        action="store_true",
        help="reproduce the original SPHysics' recorded defects (README: 'Where sphdrive "
        "differs from SPHysics'), for side-by-side comparisons",
    )


def _shifting_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--shifting",
        action="store_true",
        help="particle shifting after every step (Fickian, Lind et al. 2012 / Skillen et al. "
        "2013, with a free-surface treatment and the ALE corrections; README 'Particle shifting')",
    )


def _sps_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sps",
        choices=("static", "dynamic"),
        default="static",
        help="SPS model of i_viscos = 3: static Smagorinsky C_s = 0.12 (SPHysics, default) or "
        "dynamic (Germano-Lilly coefficient from a kernel test filter; recorded in run.json)",
    )


def _numerics_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--numerics",
        choices=("sphysics", "modern"),
        default="sphysics",
        help="sphysics (default): the case file's numerics; modern: the low-dissipation scheme "
        "(density diffusion, corrected pressure gradient, laminar nu = 1e-6, free-slip walls, "
        "no filter; README 'Low-dissipation numerics'), recorded in run.json",
    )


def _size_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--max-particles",
        type=_positive_int,
        default=None,
        metavar="N",
        help="refuse a case estimated (from its geometry, before anything is built) to "
        "need more than N particles; default 5,000,000 and half the machine's memory, "
        "an explicit N lifts the memory limit",
    )


def _vtk_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--vtk",
        action="store_true",
        help="also write the particles for ParaView: IPART/PART_####/EPART.vtp and "
        "particles.pvd in the run directory (needs the vtk package)",
    )


def _gauge_options(parser: argparse.ArgumentParser, default: str) -> None:
    parser.add_argument(
        "--gauges",
        type=Path,
        default=None,
        metavar="FILE",
        help=f"gauge CSV (name,x) for in-situ NetCDF gauges ({default})",
    )
    parser.add_argument(
        "--still-water-level",
        type=float,
        default=None,
        metavar="Z",
        help="still-water level for the gauges [m] (default: the filled water level at "
        "the gauges in the initial particles, IPART or the settled ones with --settle, "
        "with a warning where it is not h_SWL)",
    )


def _control_options(parser: argparse.ArgumentParser) -> None:
    from .run.controls import DEFAULT_CHECKPOINT_INTERVAL

    parser.add_argument(
        "--out",
        type=_positive_float,
        default=None,
        metavar="DT",
        help="PART (and ENERGY) output interval [s], overriding INDAT's out",
    )
    parser.add_argument(
        "--no-part",
        action="store_true",
        help="gauges only: no PART_####, VORT_#### or RESTART files (EPART, DT with its "
        "EPART row, ENERGY, the gauges and the checkpoint for --resume are written; "
        "an SPHysics restart, i_restartRun 1 or 3, needs PART files)",
    )
    parser.add_argument(
        "--gauge-interval",
        type=_positive_float,
        default=None,
        metavar="DT",
        help="interval of the in-situ gauge records [s] (default: the PART interval)",
    )
    parser.add_argument(
        "--checkpoint-interval",
        type=_nonnegative_float,
        default=DEFAULT_CHECKPOINT_INTERVAL,
        metavar="S",
        help="wall seconds between the checkpoints that --resume continues "
        "from (also written at the start, end and stop; 0: at every output; default "
        f"{DEFAULT_CHECKPOINT_INTERVAL:g})",
    )
    parser.add_argument(
        "--settle",
        type=_nonnegative_float,
        default=0.0,
        metavar="T",
        help="settled start: let the particles relax for T simulated seconds with the "
        "paddle, gate and wedge at rest, then set the clock to 0 and start them "
        "(default 0; recorded in run.json)",
    )


def _controls(args: argparse.Namespace) -> object:
    from .run.controls import RunControls

    return RunControls(
        out=args.out,
        part_files=not args.no_part,
        gauge_interval=args.gauge_interval,
        checkpoint_interval=args.checkpoint_interval,
        settle_time=args.settle,
    )
