#!/usr/bin/env bash
# A real `sphdrive sweep --cluster slurm` end to end on a one-node SLURM started here (not for CI).
#
# Starts munged, slurmctld and slurmd as root from a private directory (no file under /etc is
# changed: SLURM_CONF points at the generated slurm.conf, munged gets its own key and socket),
# runs the 2-run sweep of sweep.toml through dask-jobqueue's SLURMCluster (one batch job holding
# two one-thread Dask workers), checks that the runs completed inside a SLURM job, copies the
# summary and the job's records into results/, runs the same sweep on the local process pool for
# comparison (check.py: same steps and end time), and stops the daemons.
#
# Needs: Debian's slurmctld, slurmd, slurm-client and munge packages
#   (apt-get install -y slurmctld slurmd slurm-client munge), .ci/setup's .venv with the dask extra,
#   and root (the daemons and the job run as root).
# Usage: bash validation/sweep_slurm/run.sh [WORKDIR]   (default /tmp/sphdrive-slurm)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
WORK="${1:-/tmp/sphdrive-slurm}"
for tool in munged slurmctld slurmd sbatch squeue sacct scontrol; do
  command -v "$tool" > /dev/null || { echo "run.sh: $tool not found: apt-get install -y slurmctld slurmd slurm-client munge" >&2; exit 2; }
done
[ "$(id -u)" = 0 ] || { echo "run.sh: the daemons are started as root here; run as root" >&2; exit 2; }
rm -rf "$WORK"
mkdir -p "$WORK"/{munge,spool/ctld,spool/d,log}
chmod 700 "$WORK/munge"

# munge: a private key, socket and pid file
dd if=/dev/urandom bs=1 count=1024 of="$WORK/munge/munge.key" status=none
chmod 400 "$WORK/munge/munge.key"
SOCKET="$WORK/munge/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$SOCKET" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/log/munged.log" --seed-file="$WORK/munge/seed"

# slurm.conf: this host as controller and the one compute node, all its CPUs
HOST="$(hostname -s)"
CPUS="$(nproc)"
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" << CONF
ClusterName=sphdrive-local
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$WORK/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$WORK/spool/ctld
SlurmdSpoolDir=$WORK/spool/d
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=60 State=UP OverSubscribe=NO
CONF

stop() {
  for pid_file in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
    [ -f "$pid_file" ] && kill "$(cat "$pid_file")" 2> /dev/null || true
  done
}
trap stop EXIT
slurmctld -i
slurmd
for _ in $(seq 60); do
  if sinfo -h -N -o '%T' 2> /dev/null | grep -q -E '^idle'; then break; fi
  sleep 1
done
sinfo -N -l
scontrol show node "$HOST" | grep -E 'CPUTot|RealMemory|State' || true

# the sweep: 2 runs through dask-jobqueue's SLURMCluster
. "$REPO/.venv/bin/activate"
cd "$WORK"
cp "$REPO/inputs/dambreak.txt" "$HERE/sweep.toml" .
SECONDS=0
set +e
OMP_NUM_THREADS=1 sphdrive sweep sweep.toml -o sweep --cluster slurm 2>&1 | tee "$WORK/log/sweep.out"
rc=${PIPESTATUS[0]}
set -e
wall=$SECONDS
echo "sweep exit status $rc in ${wall} s"
# the same sweep on the local process pool, for comparison
OMP_NUM_THREADS=1 sphdrive sweep sweep.toml -o sweep-local > "$WORK/log/sweep-local.out" 2>&1 || true

# the evidence: the jobs SLURM ran, the runs' records, the summary
mkdir -p "$HERE/results"
cp "$WORK/log/jobcomp.txt" "$HERE/results/jobcomp.txt" 2> /dev/null || echo "no job records" > "$HERE/results/jobcomp.txt"
cp "$WORK/sweep/summary.csv" "$HERE/results/summary.csv" 2> /dev/null || true
cp "$WORK/sweep/sweep.log" "$HERE/results/sweep.log" 2> /dev/null || true
cat "$WORK"/slurm-*.out > "$HERE/results/job_output.txt" 2> /dev/null || true
python "$HERE/check.py" "$WORK/sweep" "$WORK/log/jobcomp.txt" "$rc" "$wall" "$HERE/results/job_output.txt" \
  "$WORK/sweep-local" > "$HERE/results/result.json"
cat "$HERE/results/result.json"
exit "$rc"
