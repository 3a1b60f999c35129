"""The ``sphdrive`` command line: a thin shell over the public Python API.

Every deliberate error (`SphdriveError`) becomes one line on stderr and a
distinct exit code; a user never sees a traceback for bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from . import __version__


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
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
    )
    parser.add_argument("--version", action="version", version=f"sphdrive {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="generate, solve and write the legacy outputs of a case file",
                         description="Generate the particles of an SPHysics case file, write INDAT and "
                                     "IPART, run the solver and write PART_####, EPART, DT, ENERGY, RESTART.")
    run.add_argument("case", type=Path, help="SPHysics case file (SPHYSICSgen2D input)")
    run.add_argument("-o", "--output", type=Path, default=None, metavar="RUNDIR",
                     help="run directory (default: runs/<case name>)")
    run.add_argument("--tmax", type=_positive_float, default=None, metavar="T",
                     help="simulated end time [s], overriding the case file")
    run.add_argument("--threads", type=_positive_int, default=None, metavar="N",
                     help="OpenMP threads (default: OMP_NUM_THREADS or all cores)")
    run.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress output")

    solve = sub.add_parser("solve", help="run the solver in an existing legacy case directory (INDAT, IPART)")
    solve.add_argument("directory", type=Path, help="directory with INDAT and IPART")
    solve.add_argument("--tmax", type=_positive_float, default=None, metavar="T")
    solve.add_argument("--threads", type=_positive_int, default=None, metavar="N")
    solve.add_argument("-q", "--quiet", action="store_true")
    return parser


def _run(args: argparse.Namespace) -> int:
    from .runner import run_case

    summary = run_case(args.case, args.output, tmax=args.tmax, threads=args.threads,
                       overwrite=args.overwrite, progress=False if args.quiet else None)
    print(summary.describe())
    return 0


def _solve(args: argparse.Namespace) -> int:
    from .runner import solve_directory

    summary = solve_directory(args.directory, tmax=args.tmax, threads=args.threads,
                              progress=False if args.quiet else None)
    print(summary.describe())
    return 0


COMMANDS = {"run": _run, "solve": _solve}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sphdrive`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    from .errors import NumericalInstability, SphdriveError

    try:
        return COMMANDS[args.command](args)
    except NumericalInstability as exc:
        print(f"sphdrive: {exc}; the outputs written so far are valid", file=sys.stderr)
        return exc.exit_code
    except SphdriveError as exc:
        print(f"sphdrive: {exc}", file=sys.stderr)
        return exc.exit_code
    except FileNotFoundError as exc:
        print(f"sphdrive: {exc.filename or exc}: no such file or directory", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sphdrive: interrupted; the outputs written so far are valid", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
