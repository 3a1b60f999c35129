"""Check a finished `sphdrive sweep --cluster slurm` run of run.sh; print its result as JSON.

Usage: python check.py SWEEP_DIR JOBCOMP_FILE EXIT_STATUS WALL_S JOB_OUTPUT LOCAL_SWEEP_DIR

Passes (``"passed": true``) when the sweep exited 0, both runs are ``completed`` in
summary.csv with a run.json each, and SLURM's job-completion log holds a job that dask-jobqueue
submitted (its default job name ``dask-worker``) and that ran on this host, whose output shows
the Dask workers (``SLURMCluster-0-*``) registering with the sweep's scheduler, both runs
ended (sweep.log) between the job's start and end, and the same sweep on the local process
pool gave the same step counts and end times (the kernel is deterministic: equal, not close).
"""

from __future__ import annotations

import csv
import json
import re
import socket
import sys
from pathlib import Path


def jobs(path: Path) -> list[dict[str, str]]:
    """The records of SLURM's jobcomp/filetxt log (``key=value`` fields, one job a line)."""
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
        rows.append(fields)
    return rows


def main() -> int:
    """Collect the evidence and print it."""
    sweep, jobcomp, status, wall = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    output = Path(sys.argv[5]).read_text() if Path(sys.argv[5]).exists() else ""
    workers = sorted(set(re.findall(r"Worker name:\s+(SLURMCluster-\S+)", output)))
    log = (sweep / "sweep.log").read_text().splitlines() if (sweep / "sweep.log").exists() else []
    ended = [line.split()[0].rstrip("Z") for line in log if " completed in " in line]
    summary = sweep / "summary.csv"
    runs = list(csv.DictReader(summary.open())) if summary.exists() else []
    state = json.loads((sweep / "sweep.json").read_text()) if (sweep / "sweep.json").exists() else {}
    hosts = {r.get("name"): r.get("host") for r in state.get("runs", [])}
    for r in runs:
        r["host"] = hosts.get(r.get("name"), "")
    records = jobs(jobcomp)
    local_summary = Path(sys.argv[6]) / "summary.csv"
    local = list(csv.DictReader(local_summary.open())) if local_summary.exists() else []
    same = [
        (a.get("steps"), a.get("sim_time")) == (b.get("steps"), b.get("sim_time"))
        for a, b in zip(runs, local, strict=False)
    ]
    host = socket.gethostname().split(".")[0]
    dask_jobs = [r for r in records if r.get("Name", "").startswith("dask-worker")]
    on_host = [r for r in dask_jobs if host in r.get("NodeList", "")]
    run_json = [(sweep / r["name"] / "run.json").exists() for r in runs if "name" in r]
    result = {
        "sweep_exit_status": status,
        "wall_s": wall,
        "runs": [
            {k: r.get(k) for k in ("name", "status", "exit_code", "host", "steps", "wall_time_s")}
            for r in runs
        ],
        "run_json_present": run_json,
        "slurm_jobs": [
            {
                k: r.get(k)
                for k in ("JobId", "Name", "JobState", "NodeList", "ProcCnt", "StartTime", "EndTime")
            }
            for r in dask_jobs
        ],
    }
    result["dask_workers_in_job"] = workers
    result["runs_ended_utc"] = ended
    inside = [
        any(r.get("StartTime", "~") <= e <= r.get("EndTime", "") for r in on_host) for e in ended
    ]  # ISO times compare as text; SLURM logs local time, which is UTC on this VM
    result["runs_ended_inside_the_job"] = inside
    result["same_steps_and_time_as_the_local_pool"] = same
    result["passed"] = bool(
        status == 0
        and len(runs) == 2
        and all(r.get("status") == "completed" for r in runs)
        and all(run_json)
        and on_host
        and workers
        and len(inside) == 2
        and all(inside)
        and len(same) == 2
        and all(same)
    )
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
