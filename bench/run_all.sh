#!/usr/bin/env bash
# Every figure of bench/README.md in one run, on this machine:
#   bench/run_all.sh [BUILD_DIR]           the full set (~15 min on 2 cores), printed and kept in
#                                          bench-results.txt
#   bench/run_all.sh [BUILD_DIR] --quick   each program once at a tiny size (CTest Bench.Smoke: they
#                                          still build and run; the numbers mean nothing)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
QUICK=0
[ "${2:-}" = "--quick" ] && QUICK=1

if [ $QUICK = 1 ]; then
  "$B/bench/bench_simulate" --benchmark_filter='BM_Rhs/0|BM_SlowFlow/0/0|BM_FullSameCase/0' --benchmark_min_time=0.01
  "$B/bench/bench_optimize" --benchmark_filter='BM_PsoBatch20/1' --benchmark_min_time=0.01 >/dev/null
  "$B/bench/bench_ensemble" 2 1 paper >/dev/null
  if [ -x "$B/bench/bench_simd_types" ]; then "$B/bench/bench_simd_types" 1 2 >/dev/null; fi
  if [ -x "$B/bench/bench_pagmo" ]; then "$B/bench/bench_pagmo" --budget 80 --seeds 1 --t-end 12; fi
  if [ -x "$B/bench/bench_mopso_pagmo" ]; then "$B/bench/bench_mopso_pagmo" --iterations 2 --seeds 1 --t-end 12; fi
  if [ -x "$B/bench/bench_mopso_suite" ]; then "$B/bench/bench_mopso_suite" --iterations 3 --swarm 12 --seeds 1; fi
  if [ -x "$B/bench/bench_runtime_distribution" ]; then "$B/bench/bench_runtime_distribution" --problems sphere,two-basins --budget 120 --seeds 2; fi
  exit 0
fi

exec > >(tee bench-results.txt) 2>&1
echo "date: $(date -u '+%Y-%m-%d %H:%M UTC'); nproc: $(nproc); cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2-)"
echo "== single simulation, slow flow, RHS per model"
"$B/bench/bench_simulate" --benchmark_counters_tabular=true
echo "== the ensemble integrator against ARKStep (per width, 1 and 2 threads)"
"$B/bench/bench_ensemble" 16 3
echo "== the ensemble's SIMD type: std::experimental::simd, xsimd, Highway (skipped without their headers)"; if [ -x "$B/bench/bench_simd_types" ]; then nice -n 10 "$B/bench/bench_simd_types" 201 2000; fi
echo "== peer 1: scipy solve_ivp on the same equations"
/usr/bin/python3 bench/scipy_peer.py --sim "$B/absorber-sim" --method both
echo "== peer 1b: GNU Octave ode45 on the same equations (the MATLAB user's path; skipped without octave; ~10 min)"
for rtol in default 1e-6; do bench/octave_peer.sh "$B/absorber-sim" --rtol $rtol; done
# At 1e-9 a 100 s run takes ~4 CPU minutes in Octave: the README's figure is for 30 s.
bench/octave_peer.sh "$B/absorber-sim" --rtol 1e-9 --t-end 30
echo "== peer 2: pagmo2 pso_gen on the same objective"
"$B/bench/bench_pagmo" --budget 400 --seeds 10
echo "== peer 3: pagmo2 nsga2 and nspso on the two-objective problem of bounds/wide.json (~16 min)"
"$B/bench/bench_mopso_pagmo" --iterations 31 --seeds 10
echo "== the multi-objective engine's problem suite (ZDT1-4, 6, DTLZ2) beside nsga2 and nspso (~2 min)"
"$B/bench/bench_mopso_suite" --seeds 10
echo "== runtime distributions (COCO method): the functions (51 runs), bounds/paper.json and bounds/wide-single.json (9 and 5 runs, ~30 CPU-minutes under load), our PSO alone at 1860 on the wide box (15 runs); the table and bench/runtime-distribution.png"
"$B/bench/bench_runtime_distribution" --problems sphere,rastrigin,two-basins --budget 600 --seeds 51 --threads 1 --trace rd-functions.csv
"$B/bench/bench_runtime_distribution" --problems paper --budget 600 --seeds 9 --trace rd-paper.csv
"$B/bench/bench_runtime_distribution" --problems wide --budget 600 --seeds 5 --trace rd-wide.csv
"$B/bench/bench_runtime_distribution" --problems wide --algorithms ours,ours-x3 --budget 1860 --seeds 15 --trace rd-wide1860.csv
/usr/bin/python3 bench/runtime_distribution.py rd-functions.csv rd-paper.csv rd-wide.csv rd-wide1860.csv
echo "== the optimiser on 1 and 2 threads (whole runs: bounds/paper.json and bounds/paper-equations.json)"
"$B/bench/bench_optimize" --benchmark_counters_tabular=true
echo "== instruction counts (callgrind; do not move with the machine's load)"
valgrind --tool=callgrind --callgrind-out-file=/tmp/absorber-callgrind.out "$B/absorber-sim" --quiet 2>&1 | grep 'refs'
valgrind --tool=callgrind --callgrind-out-file=/tmp/absorber-callgrind-sf.out "$B/absorber-sim" --model slowflow --quiet 2>&1 | grep 'refs'
