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

from .cli_parser import UsageError, _controls, build_parser
from .solver.mpi_env import launched_ranks


def _run(args: argparse.Namespace) -> int:
    from .run.runner import resume_run, run_case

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
        shifting=args.shifting,
        sps=args.sps,
        numerics=args.numerics,
        vtk=args.vtk,
        controls=_controls(args),  # type: ignore[arg-type]
        still_water_level=args.still_water_level,
        progress=False if args.quiet else None,
    )
    print(summary.describe())
    return 0


def _resume_refusals(args: argparse.Namespace, what: str) -> None:
    """A resumed run keeps the controls of its checkpoint: refuse new ones."""
    from .run.controls import DEFAULT_CHECKPOINT_INTERVAL

    options = (
        ("--out", args.out),
        ("--no-part", args.no_part or None),
        ("--gauge-interval", args.gauge_interval),
        ("--settle", args.settle or None),
        ("--shifting", args.shifting or None),
    )
    given = [name for name, value in options if value is not None]
    if args.checkpoint_interval != DEFAULT_CHECKPOINT_INTERVAL:
        given.append("--checkpoint-interval")
    if given:
        raise UsageError(f"{what} goes on with the output clocks of its checkpoint: no {', '.join(given)}")
    if args.numerics != "sphysics":
        raise UsageError(f"{what} goes on with the numerics of its checkpoint: no --numerics")


def _check(args: argparse.Namespace) -> int:
    from .casefile import parse_case_file
    from .check.case import check_case_file
    from .check.support import unsupported_options
    from .errors import printable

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
    from .run.case_dir import generate_case_directory

    generated = generate_case_directory(
        args.case,
        args.output,
        overwrite=args.overwrite,
        max_particles=args.max_particles,
        sphysics_compat=args.sphysics_compat,
    )
    p = generated.particles
    print(f"wrote {args.output}: {p.np} particles ({p.nb} boundary, {p.n_fluid} fluid)")
    return 0


def _solve(args: argparse.Namespace) -> int:
    from .run.runner import resume_run, solve_directory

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
        shifting=args.shifting,
        sps=args.sps,
        numerics=args.numerics,
        vtk=args.vtk,
        controls=_controls(args),  # type: ignore[arg-type]
    )
    print(summary.describe())
    return 0


def _convert(args: argparse.Namespace) -> int:
    from .errors import RunDirectoryError
    from .run.convert import convert_run, convert_vtk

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


def _sweep(args: argparse.Namespace) -> int:
    from .cli_sweep import sweep_command

    return sweep_command(args)


COMMANDS = {
    "run": _run,
    "check": _check,
    "generate": _generate,
    "solve": _solve,
    "convert": _convert,
    "analyze": _analyze,
    "plot": _plot,
    "sweep": _sweep,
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
        command = COMMANDS[args.command]
        if launched_ranks() > 1:  # mpirun -np N: rank 0 runs the command, the others serve it
            from .solver.parallel import launch

            return launch(lambda: command(args))
        return command(args)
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
