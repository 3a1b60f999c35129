"""The ``sphdrive`` command line: a thin shell over the public Python API.

Every deliberate error (`SphdriveError`) becomes one line on stderr and a
distinct exit code; a user never sees a traceback for bad input.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from .errors import EXIT_CODES, InputPathError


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
    return parser


def _compat_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sphysics-compat",
        action="store_true",
        help="reproduce the original SPHysics' recorded defects (README: 'Where sphdrive "
        "differs from SPHysics'), for side-by-side comparisons",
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
    from .controls import DEFAULT_CHECKPOINT_INTERVAL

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
    from .controls import RunControls

    return RunControls(
        out=args.out,
        part_files=not args.no_part,
        gauge_interval=args.gauge_interval,
        checkpoint_interval=args.checkpoint_interval,
        settle_time=args.settle,
    )


def _run(args: argparse.Namespace) -> int:
    from .runner import resume_run, run_case

    if (args.case is None) == (args.resume is None):
        raise UsageError("run needs a CASE file, or --resume RUNDIR without one")
    if args.resume is not None:
        if args.vtk:
            raise UsageError("run --resume continues with the outputs of the run: no --vtk")
        _resume_refusals(args, "run --resume")
        summary = resume_run(
            args.resume, tmax=args.tmax, threads=args.threads, progress=False if args.quiet else None
        )
        print(summary.describe())
        return 0
    summary = run_case(
        args.case,
        args.output,
        tmax=args.tmax,
        threads=args.threads,
        overwrite=args.overwrite,
        gauges=args.gauges,
        max_particles=args.max_particles,
        sphysics_compat=args.sphysics_compat,
        vtk=args.vtk,
        controls=_controls(args),  # type: ignore[arg-type]
        still_water_level=args.still_water_level,
        progress=False if args.quiet else None,
    )
    print(summary.describe())
    return 0


def _resume_refusals(args: argparse.Namespace, what: str) -> None:
    """A resumed run keeps the controls of its checkpoint: refuse new ones."""
    from .controls import DEFAULT_CHECKPOINT_INTERVAL

    options = (
        ("--out", args.out),
        ("--no-part", args.no_part or None),
        ("--gauge-interval", args.gauge_interval),
        ("--settle", args.settle or None),
    )
    given = [name for name, value in options if value is not None]
    if args.checkpoint_interval != DEFAULT_CHECKPOINT_INTERVAL:
        given.append("--checkpoint-interval")
    if given:
        raise UsageError(f"{what} goes on with the output clocks of its checkpoint: no {', '.join(given)}")


def _check(args: argparse.Namespace) -> int:
    from .casefile import parse_case_file
    from .check import check_case_file
    from .errors import printable
    from .support import unsupported_options

    refusals = unsupported_options(parse_case_file(args.case))
    if refusals:  # every one at once, on the one line of a user error
        items = "; ".join(
            f"{Path(exc.file).name}:{exc.line}: {printable(exc.found, 300)}" for exc in refusals
        )
        print(f"sphdrive: {len(refusals)} unsupported option(s): {items}", file=sys.stderr)
        return refusals[0].exit_code
    limits = (
        {} if args.max_particles is None else {"max_particles": args.max_particles, "max_memory_bytes": None}
    )
    result = check_case_file(args.case, **limits)  # counts from the geometry: nothing is generated
    print(result.text)
    print("solver: every option of this case is supported")
    return 0


def _generate(args: argparse.Namespace) -> int:
    from .case_dir import generate_case_directory

    generated = generate_case_directory(
        args.case, args.output, overwrite=args.overwrite, max_particles=args.max_particles
    )
    p = generated.particles
    print(f"wrote {args.output}: {p.np} particles ({p.nb} boundary, {p.n_fluid} fluid)")
    return 0


def _solve(args: argparse.Namespace) -> int:
    from .runner import resume_run, solve_directory

    if args.resume:
        if args.output is not None or args.gauges is not None or args.overwrite or args.vtk:
            raise UsageError("solve --resume continues DIR as it is: no -o, --gauges, --overwrite or --vtk")
        _resume_refusals(args, "solve --resume")
        summary = resume_run(
            args.directory, tmax=args.tmax, threads=args.threads, progress=False if args.quiet else None
        )
        print(summary.describe())
        return 0

    summary = solve_directory(
        args.directory,
        tmax=args.tmax,
        threads=args.threads,
        gauges=args.gauges,
        still_water_level=args.still_water_level,
        progress=False if args.quiet else None,
        output=args.output,
        overwrite=args.overwrite,
        sphysics_compat=args.sphysics_compat,
        vtk=args.vtk,
        controls=_controls(args),  # type: ignore[arg-type]
    )
    print(summary.describe())
    return 0


def _convert(args: argparse.Namespace) -> int:
    from .convert import convert_run, convert_vtk
    from .errors import RunDirectoryError

    if args.output is None and args.vtk is None:
        raise UsageError("convert needs --gauges FILE -o OUT.nc, or --vtk VTKDIR, or both")
    if (args.output is None) != (args.gauges is None):
        raise UsageError("convert writes gauges with both --gauges FILE and -o OUT.nc")
    if args.output is not None:
        folder = args.output.parent
        if not folder.is_dir():
            what = "is a file" if folder.exists() else "does not exist"
            raise RunDirectoryError(f"cannot write {args.output}: the folder {folder} {what}")
    if args.vtk is not None:
        pvd = convert_vtk(args.directory, args.vtk, overwrite=args.overwrite)
        print(f"wrote {pvd} and its VTP files")
    if args.output is not None:
        eta, profiles = convert_run(
            args.directory, args.gauges, args.output, still_water_level=args.still_water_level
        )
        print(f"wrote {eta} and {profiles}")
    return 0


def _analyze(args: argparse.Namespace) -> int:
    from .analysis import analyze_files

    out = args.output or args.gauges.with_name("analysis.nc")
    ds = analyze_files(
        args.gauges, out, period=args.period, n_periods=args.periods, t_start=args.start, t_end=args.end
    )
    attrs = ds.attrs
    n = int(attrs["analysis_n_periods"])
    print(
        f"wrote {out} and {out.with_suffix('.csv')}: T = {float(attrs['analysis_period']):.4g} s, "
        f"{n} period{'' if n == 1 else 's'} from t = {float(attrs['analysis_t_start']):.4g} s"
    )
    return 0


def _plot(args: argparse.Namespace) -> int:
    from .plots import plot_all

    gauges_nc = args.gauges
    if gauges_nc is None and (args.analysis.parent / "gauges.nc").is_file():
        gauges_nc = args.analysis.parent / "gauges.nc"
    out = args.output or args.analysis.parent / "figures"
    paths = plot_all(args.analysis, gauges_nc, out, run_dir=args.run, gauges=args.names)
    print(f"wrote {len(paths)} files to {out}")
    return 0


COMMANDS = {
    "run": _run,
    "check": _check,
    "generate": _generate,
    "solve": _solve,
    "convert": _convert,
    "analyze": _analyze,
    "plot": _plot,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sphdrive`` command; returns the exit status."""
    # sphdrive never uses threaded BLAS, whose idle threads spin against the kernel's OpenMP
    # threads; this must be set before numpy is first imported.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    args = build_parser().parse_args(argv)
    from .errors import Interrupted, NumericalInstability, SphdriveError, printable

    def terminate(signum: int, frame: object) -> None:  # SIGTERM outside a solve: unwind cleanly
        raise Interrupted("SIGTERM")

    def show_warning(message: Warning | str, category: type[Warning], *rest: object, **kw: object) -> None:
        print(f"sphdrive: warning: {printable(str(message), 400)}", file=sys.stderr)

    warnings.showwarning = show_warning
    previous = signal.signal(signal.SIGTERM, terminate) if _main_thread() else None
    try:
        return COMMANDS[args.command](args)
    except NumericalInstability as exc:
        print(f"sphdrive: {exc}; the outputs written so far are valid", file=sys.stderr)
        return exc.exit_code
    except Interrupted as exc:
        final = "; the state at the stop is in EPART" if exc.time is not None else ""
        print(f"sphdrive: {exc}{final}; the outputs written so far are valid", file=sys.stderr)
        return exc.exit_code
    except SphdriveError as exc:
        print(f"sphdrive: {printable(str(exc), limit=400)}", file=sys.stderr)
        return exc.exit_code
    except FileNotFoundError as exc:
        print(
            f"sphdrive: {printable(str(exc.filename or exc), 400)}: no such file or directory",
            file=sys.stderr,
        )
        return 2
    except (IsADirectoryError, NotADirectoryError) as exc:
        print(f"sphdrive: {printable(str(exc.filename or exc), 400)}: {exc.strerror}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.filename is None or exc.strerror is None:
            return _internal_error(exc)
        # e.g. a full disk or a permission change during the run: the output cannot be written
        print(f"sphdrive: {printable(str(exc.filename), 400)}: {exc.strerror}", file=sys.stderr)
        return 4
    except BrokenPipeError:  # e.g. `sphdrive check CASE | head`: the reader went away
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except KeyboardInterrupt:
        print("sphdrive: interrupted; the outputs written so far are valid", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: say so, keep the traceback on request
        return _internal_error(exc)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _internal_error(exc: BaseException) -> int:
    from .errors import printable

    if os.environ.get("SPHDRIVE_DEBUG"):
        raise exc
    print(
        f"sphdrive: internal error: {type(exc).__name__}: {printable(str(exc), 400)} "
        "(set SPHDRIVE_DEBUG=1 for the traceback and please report it)",
        file=sys.stderr,
    )
    return 70


if __name__ == "__main__":
    sys.exit(main())
