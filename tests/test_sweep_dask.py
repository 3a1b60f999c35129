"""The Dask backends of ``sphdrive sweep``: a scheduler address, and dask-jobqueue clusters.

A `distributed.LocalCluster` (two worker processes of one thread) stands in for a
cluster: the sweep connects to its scheduler address as ``--scheduler`` does. SLURM and
PBS cannot be reached here: their clusters are built from a sweep file's ``[cluster]``
table and their job scripts checked, without submitting anything (dask-jobqueue submits
only when the cluster is scaled).
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest
import xarray as xr

from pysph_driver.errors import MissingDependencyError
from pysph_driver.sweep import Backend, SweepSpecError, load_sweep, run_sweep
from pysph_driver.sweep.backends import jobqueue_cluster, open_executor

from .conftest import REPO

FLUME = REPO / "tests" / "regression" / "cases" / "sf2005_mini.txt"


def sweep_file(folder: Path, cluster: str = "") -> Path:
    shutil.copy(FLUME, folder / "flume.txt")
    (folder / "flume.gauges.csv").write_text("name,x\nG1,0.1\n")
    text = 'case = "flume.txt"\n[set]\ntmax = 0.01\n[grid]\n"wavemaker.period" = [0.2, 0.3]\n' + cluster
    (folder / "s.toml").write_text(text)
    return folder / "s.toml"


@pytest.mark.slow
def test_a_sweep_on_a_dask_scheduler(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from distributed import LocalCluster

    spec = sweep_file(tmp_path)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        backend = Backend("dask", scheduler=cluster.scheduler_address)
        result = run_sweep(spec, tmp_path / "sw", backend=backend)
    assert [r.status for r in result.runs] == ["completed", "completed"]
    lines = capsys.readouterr().err.splitlines()  # no terminal: a line per finished run
    assert sorted(line.split(": ")[1] for line in lines if line.startswith("sweep: ")) == [
        "1/2 runs (0 failed)",
        "2/2 runs (0 failed)",
    ]
    for run in result.runs:  # a cluster run gets 1 thread unless the sweep file says otherwise
        assert json.loads((result.directory / run.name / "run.json").read_text())["threads"] == 1
    with xr.open_dataset(result.summary_nc) as ds:
        assert ds.sizes["run"] == 2 and list(ds["wavemaker.period"].values) == [0.2, 0.3]
        assert (ds.steps > 0).all() and list(ds.status.values) == ["completed", "completed"]


CLUSTER = """[cluster]
jobs = 3
cores = 4
memory = "8GB"
walltime = "02:00:00"
queue = "short"
account = "coast"
"""


def test_a_slurm_cluster_from_the_sweep_file_books_threads_per_run(tmp_path: Path) -> None:
    spec = load_sweep(sweep_file(tmp_path, CLUSTER))
    backend = Backend(
        "slurm", cluster=spec.cluster, spec_path=spec.path, cluster_line=spec.line_of("cluster")
    )
    cluster = jobqueue_cluster(backend, threads=2)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    for line in ("#SBATCH -p short", "#SBATCH -A coast", "#SBATCH -t 02:00:00", "#SBATCH --cpus-per-task=8"):
        assert line in script, script  # 4 runs per job x 2 threads each
    assert "export OMP_NUM_THREADS=2" in script
    assert "--nthreads 1" in script and "--nworkers 4" in script  # one run per worker process


def test_a_pbs_cluster_and_a_bad_cluster_keyword(tmp_path: Path) -> None:
    spec = load_sweep(sweep_file(tmp_path, CLUSTER.replace('queue = "short"\naccount = "coast"\n', "")))
    cluster = jobqueue_cluster(Backend("pbs", cluster=spec.cluster), threads=1)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#PBS -l select=1:ncpus=4:mem=" in script and "--nworkers 4" in script
    bad = load_sweep(sweep_file(tmp_path, CLUSTER + "colour = 1\n"))
    with pytest.raises(SweepSpecError, match=r"s\.toml:6: expected keywords of dask_jobqueue\.SLURMCluster"):
        jobqueue_cluster(Backend("slurm", cluster=bad.cluster, spec_path=bad.path, cluster_line=6), threads=1)


def test_without_dask_the_error_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install 'sphdrive\[dask\]'"):
        with open_executor(Backend("dask", scheduler="tcp://127.0.0.1:1"), runs=1, threads=1):
            pass
