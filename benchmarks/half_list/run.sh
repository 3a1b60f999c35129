#!/usr/bin/env bash
# Full-list gather against a symmetric half list (docs/benchmarks.md, issue 11): CPU time,
# then instructions per particle of each pass under callgrind (1 thread, exact under load).
# Usage: bash benchmarks/half_list/run.sh   (needs gfortran and valgrind)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp="$(mktemp -d)"
# the kernel's flags (meson.build: -O3, native, no trapping math, OpenMP)
gfortran -O3 -march=native -fno-trapping-math -fopenmp -Wall "$here/half_list.f90" -o "$tmp/half_list"
for size in "30 30" "100 50" "200 100"; do      # 900 (records in cache), 5 000 (SF2005), 20 000 particles
  for bsize in 128 256 1024; do
    OMP_NUM_THREADS=1 "$tmp/half_list" 30 $size $bsize | sed -n '1,5p'
  done
done
OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$tmp/half_list" 10 100 50 256 >/dev/null 2>&1
np=5000
callgrind_annotate "$tmp/cg.out" 2>/dev/null | grep -E "_omp_fn" |
  sed -E 's/^ *([0-9,]+).*:([a-z_0-9]+)\.[0-9]+\._omp_fn.*/\1 \2/' |
  awk -v np="$np" '{gsub(",", "", $1); printf "%8.0f instructions per particle  %s\n", $1 / (10 * np), $2}'
echo "(full_fused: both fused variants together, one run each)"
rm -rf "$tmp"
