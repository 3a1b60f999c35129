"""``sphdrive sweep``: its arguments and its command (the sweep itself is `pysph_driver.sweep`)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["SWEEP_FAILED", "add_sweep_parser", "sweep_command"]

SWEEP_FAILED = 9
"""The exit status of a sweep some of whose runs failed (`errors.EXIT_CODES`)."""


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def add_sweep_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` command to the ``sphdrive`` sub-parsers."""
    sw = sub.add_parser(
        "sweep",
        help="run a set of cases: a case file with parameter ranges, or several case files",
        description="Run every run of a sweep file (TOML: README, 'Sweeps') into its own "
        "directory under the sweep directory, on a local process pool or a Dask cluster, "
        "then write summary.csv and summary.nc (dimension run). Failed runs are recorded "
        "without stopping the others (exit 9 if any failed); --resume continues a sweep.",
    )
    sw.add_argument("spec", type=Path, nargs="?", help="sweep file (TOML)")
    sw.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="DIR",
        help="sweep directory (default: runs/<sweep name>)",
    )
    sw.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="DIR",
        help="continue the sweep in DIR: the runs not completed are run again "
        "(failed ones only with --retry-failed)",
    )
    sw.add_argument("--retry-failed", action="store_true", help="with --resume: also rerun the failed runs")
    sw.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="local worker processes (default: the cores divided by the threads of a run, "
        "at most one per run)",
    )
    sw.add_argument(
        "--threads",
        type=_positive_int,
        default=None,
        metavar="T",
        help="OpenMP threads of each run (default: the sweep file's [run] threads, else cores / workers; "
        "1 on a cluster)",
    )
    where = sw.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on the Dask cluster of this scheduler (tcp://host:8786); needs sphdrive[dask]",
    )
    where.add_argument(
        "--cluster",
        choices=("slurm", "pbs"),
        default=None,
        help="start a dask-jobqueue cluster from the sweep file's [cluster] table; needs sphdrive[dask]",
    )
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress output (sweep.log still gets it)")


def sweep_command(args: argparse.Namespace) -> int:
    """Run or resume a sweep; 0 if every run completed, `SWEEP_FAILED` if some did not."""
    from dataclasses import replace

    from .cli_parser import UsageError
    from .sweep import Backend, load_sweep, resume_sweep, run_sweep

    if (args.spec is None) == (args.resume is None):
        raise UsageError("sweep needs a SPEC file, or --resume DIR without one")
    if args.retry_failed and args.resume is None:
        raise UsageError("--retry-failed goes with --resume DIR")
    kind = "dask" if args.scheduler else args.cluster or "local"
    if args.workers is not None and kind != "local":
        raise UsageError("--workers is for the local process pool; a Dask cluster has its own workers")
    backend = Backend(kind=kind, workers=args.workers, scheduler=args.scheduler)
    progress = False if args.quiet else None
    if args.resume is not None:
        if args.output is not None:
            raise UsageError("sweep --resume DIR continues DIR: no -o")
        result = resume_sweep(
            args.resume,
            backend=backend,
            retry_failed=args.retry_failed,
            progress=progress,
            threads=args.threads,
        )
    else:
        spec = load_sweep(args.spec)
        if args.threads is not None:
            spec = replace(spec, options=replace(spec.options, threads=args.threads))
        output = args.output or Path("runs") / args.spec.stem
        result = run_sweep(spec, output, backend=backend, progress=progress)
    print(result.describe())
    return SWEEP_FAILED if result.failed else 0
