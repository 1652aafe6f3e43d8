#!/usr/bin/env bash
# Throughput of a robust search, in simulations per second of the search phase:
# 1 rank x 1 thread, 1 rank x 2 threads, 2 ranks x 1 thread (mpirun), on bounds/robust.json
# (K = 16) with ITERATIONS PSO iterations (default 3) and no polish. The rate is the progress
# line's designs per second at the last PSO iteration (since the search started) times K.
#   bench/mpi_throughput.sh [BUILD_DIR] [ITERATIONS]
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
IT=${2:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
K=$(/usr/bin/python3 -c "import json; print(json.load(open('bounds/robust.json'))['uncertainty']['samples'])")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
rate() {  # the last "pso N/N: ..., X eval/s" line of a run's progress (stderr)
  grep -E '^pso [0-9]+/[0-9]+:' "$1" | tail -1 | sed -E 's/.* ([0-9.]+) eval\/s$/\1/'
}
run() {
  local name=$1; shift
  "$@" --bounds bounds/robust.json --iterations "$IT" --polish none --no-report --out "$T/$name" 2> "$T/$name.log" > /dev/null
  local r; r=$(rate "$T/$name.log")
  /usr/bin/python3 -c "print('%-22s %8.1f simulations/s' % ('$name', $r * $K))"
  echo "$r" > "$T/$name.rate"
}
echo "robust search, K = $K, $IT iterations, swarm 20; $(nproc) cores"
run "1 rank x 1 thread" "$B/absorber-opt" --threads 1
run "1 rank x 2 threads" "$B/absorber-opt" --threads 2
run "2 ranks x 1 thread" mpirun -np 2 --oversubscribe "$B/absorber-opt" --threads 1
/usr/bin/python3 - "$T" <<'PY'
import sys
d = sys.argv[1]
r = {n: float(open(f"{d}/{n}.rate").read()) for n in ("1 rank x 1 thread", "1 rank x 2 threads", "2 ranks x 1 thread")}
base = r["1 rank x 1 thread"]
for n in ("1 rank x 2 threads", "2 ranks x 1 thread"):
    print(f"{n}: speed-up {r[n] / base:.2f} on 2 cores, efficiency {r[n] / base / 2:.0%}")
PY
