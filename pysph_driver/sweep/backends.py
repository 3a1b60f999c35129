"""Where the runs of a sweep execute: a local process pool, or a Dask cluster.

Every backend is a `concurrent.futures.Executor` to which the sweep submits
`execute.execute_run` (Dask's ``Client.get_executor()`` is one), so all share one code path.

- ``local`` (default): `local.LocalPool`, at most ``workers`` runs at once, each in a
  new process with ``OMP_NUM_THREADS`` set to the threads of a run (a process that dies
  fails its own run only).
- ``dask``: a running Dask scheduler (``--scheduler tcp://host:8786``); start its workers
  with ``--nthreads 1`` and as many processes as runs that fit, e.g.
  ``dask worker tcp://host:8786 --nworkers 8 --nthreads 1``.
- ``slurm`` / ``pbs``: a dask-jobqueue cluster from the sweep file's ``[cluster]`` table:
  ``jobs`` (batch jobs to ask for, default 1) and the keywords of
  ``dask_jobqueue.SLURMCluster`` / ``PBSCluster`` (``cores``, ``memory``, ``walltime``,
  ``queue``, ``account``, ``job_extra_directives``, ...). ``cores`` is the runs per job
  (Dask's worker threads): sphdrive makes each a worker process of one thread
  (``processes = cores``), books ``cores x threads`` CPUs per job (``job_cpu`` on SLURM,
  ``resource_spec`` ``ncpus`` on PBS) and exports ``OMP_NUM_THREADS`` in the job script.

Dask and dask-jobqueue are the optional extra ``sphdrive[dask]``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from concurrent.futures import Executor
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from ..errors import MissingDependencyError
from .execute import worker_environment
from .local import LocalPool
from .spec import SweepSpecError

__all__ = ["BACKENDS", "Backend", "available_cores", "jobqueue_cluster", "open_executor"]

BACKENDS = ("local", "dask", "slurm", "pbs")


@dataclass(frozen=True)
class Backend:
    """How to execute a sweep's runs.

    Attributes
    ----------
    kind
        ``local``, ``dask`` (needs ``scheduler``), ``slurm`` or ``pbs`` (need ``cluster``).
    workers
        Local processes (default: the cores, at most one per run).
    scheduler
        The Dask scheduler address (``tcp://host:8786``).
    cluster
        The ``[cluster]`` table of the sweep file (``kind`` there is ignored).
    spec_path, cluster_line
        Where ``cluster`` was written, for error messages.
    """

    kind: str = "local"
    workers: int | None = None
    scheduler: str | None = None
    cluster: Mapping[str, Any] = field(default_factory=dict)
    spec_path: str = "<sweep>"
    cluster_line: int = 0


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _dask() -> Any:
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError(
            "the Dask backend needs dask.distributed (and dask-jobqueue for SLURM/PBS): "
            "pip install 'sphdrive[dask]'"
        ) from None
    return distributed


def jobqueue_cluster(backend: Backend, threads: int) -> Any:
    """The dask-jobqueue cluster of ``backend`` (nothing is submitted until it is scaled).

    Raises
    ------
    MissingDependencyError
        dask-jobqueue is not installed.
    SweepSpecError
        The ``[cluster]`` table holds a keyword the cluster class refuses.
    """
    _dask()
    try:
        import dask_jobqueue
    except ImportError:
        raise MissingDependencyError("--cluster needs dask-jobqueue: pip install 'sphdrive[dask]'") from None
    cls = dask_jobqueue.SLURMCluster if backend.kind == "slurm" else dask_jobqueue.PBSCluster
    options = {k: v for k, v in backend.cluster.items() if k not in ("kind", "jobs")}
    runs = options.setdefault("cores", 1)  # Dask's cores: one thread per worker process, one run each
    options.setdefault("processes", runs)
    options.setdefault("memory", "4GB")
    cpus = int(runs) * threads if isinstance(runs, int) else threads
    if backend.kind == "slurm":
        options.setdefault("job_cpu", cpus)
    elif "resource_spec" not in options:
        from dask.utils import parse_bytes
        from dask_jobqueue.pbs import pbs_format_bytes_ceil

        try:
            memory = pbs_format_bytes_ceil(parse_bytes(options["memory"]))
        except (TypeError, ValueError) as exc:
            raise SweepSpecError(
                backend.spec_path, backend.cluster_line, 'memory (e.g. "8GB")', str(exc)
            ) from None
        options["resource_spec"] = f"select=1:ncpus={cpus}:mem={memory}"
    prologue = list(options.get("job_script_prologue", []))
    options["job_script_prologue"] = [f"export OMP_NUM_THREADS={threads}", *prologue]
    try:
        return cls(**options)
    except (TypeError, ValueError) as exc:
        expected = f"keywords of dask_jobqueue.{cls.__name__}"
        raise SweepSpecError(backend.spec_path, backend.cluster_line, expected, str(exc)) from None


@contextmanager
def open_executor(backend: Backend, runs: int, threads: int) -> Iterator[Executor]:
    """An executor for ``runs`` runs of ``threads`` OpenMP threads each; closed on exit."""
    if backend.kind == "local":
        workers = backend.workers or max(1, min(runs, available_cores() // threads))
        pool = LocalPool(workers, threads)
        try:
            yield pool
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        return
    distributed = _dask()
    cluster = None
    if backend.kind == "dask":
        client = distributed.Client(backend.scheduler)
    else:
        cluster = jobqueue_cluster(backend, threads)
        cluster.scale(jobs=int(backend.cluster.get("jobs", 1)))
        client = distributed.Client(cluster)
    try:
        client.run(worker_environment, threads)
        yield client.get_executor(pure=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
