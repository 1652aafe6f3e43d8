#!/usr/bin/env bash
# CTest Mpi.SameOptimumAsThreads: absorber-opt under `mpirun -np 2 --oversubscribe` gives the
# threaded run's optimum.json (timings and thread count aside) and evaluations.csv (and, for the
# multi-objective search, pareto.csv: its archive) bit for bit, for a nominal, a robust and a
# multi-objective search. Reference: the threaded run (an invariant of the executor: where a run
# happens changes no number). And the work is shared: the batches are handed out in guided chunks
# (ceil(remaining / (2 ranks)) each) and a worker holds two at a time, so rank 1 makes at least the
# first two chunks of every search batch (the closed form below), which a search evaluating on
# rank 0 alone (0 runs on rank 1) fails.
set -euo pipefail
B=$1 S=$2
OPT=$B/absorber-opt
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for case in nominal_small robust_small multi_small; do
  "$OPT" --bounds "$S/tests/mpi/$case.json" --out "$T/$case-threads" --threads 2 --quiet --no-report
  mpirun -np 2 --oversubscribe "$OPT" --bounds "$S/tests/mpi/$case.json" --out "$T/$case-mpi" --threads 1 --no-report \
    > "$T/$case-mpi.log" </dev/null
  /usr/bin/python3 - "$T/$case-threads" "$T/$case-mpi" "$S/tests/mpi/$case.json" "$T/$case-mpi.log" <<'PY'
import json, os, re, sys
bounds = json.load(open(sys.argv[3]))
runs = [int(n) for n in re.search(r"MPI: runs per rank:((?: \d+)+)", open(sys.argv[4]).read()).group(1).split()]
pso = bounds["pso"]
per_design = bounds.get("uncertainty", {}).get("samples", 1)
n = pso["swarm_size"] * per_design  # the runs of one search batch
first = -(-n // 4)
share = (first + -(-(n - first) // 4)) * (pso["iterations"] + 1)
assert len(runs) == 2 and runs[1] >= share, f"rank 1 made {runs[1]} runs, fewer than its first two chunks {share} of the search's batches"
a, b = (json.load(open(d + "/optimum.json")) for d in sys.argv[1:3])
for j in (a, b):
    j.pop("wall_time_s"); j.pop("threads")
diff = [k for k in a if a[k] != b.get(k)]
assert not diff, "optimum.json differs in " + ", ".join(diff)
ea, eb = (open(d + "/evaluations.csv").read() for d in sys.argv[1:3])
assert ea == eb, "evaluations.csv differs"
if os.path.exists(sys.argv[1] + "/pareto.csv"):
    pa, pb = (open(d + "/pareto.csv").read() for d in sys.argv[1:3])
    assert pa == pb and pa.count("\n") > 1, "pareto.csv (the archive) differs or is empty"
print(sys.argv[1].rsplit("/", 1)[1], ": ranks made", runs, "runs")
print(sys.argv[1].rsplit("/", 1)[1], ": the same optimum.json and evaluations.csv,", ea.count("\n") - 1, "evaluations")
PY
done
