#!/usr/bin/env bash
# Cost of a parallel loop under each waiting policy, 2 threads (docs/benchmarks.md).
# Usage: bash benchmarks/omp_wait/run.sh   (needs gfortran; run on an idle machine,
# then again with a competing job to see the shared-core case)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
exe="$(mktemp -d)/fork_join"
gfortran -O2 -fopenmp "$here/fork_join.f90" -o "$exe"
for policy in OMP_WAIT_POLICY=PASSIVE GOMP_SPINCOUNT=1000 GOMP_SPINCOUNT=10000 OMP_WAIT_POLICY=ACTIVE; do
  printf '%-24s ' "$policy"
  env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT "$policy" OMP_NUM_THREADS=2 "$exe"
done
