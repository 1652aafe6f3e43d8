#!/usr/bin/env bash
# CTest Mpi.SameOptimumAsThreads (issue 16): absorber-opt under `mpirun -np 2 --oversubscribe`
# gives the threaded run's optimum.json (timings and thread count aside) and evaluations.csv,
# bit for bit, for a nominal and a robust search. Reference: the threaded run (an invariant of the
# executor: where a run happens changes no number).
set -euo pipefail
B=$1 S=$2
OPT=$B/absorber-opt
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for case in nominal_small robust_small; do
  "$OPT" --bounds "$S/tests/mpi/$case.json" --out "$T/$case-threads" --threads 2 --quiet --no-report
  mpirun -np 2 --oversubscribe "$OPT" --bounds "$S/tests/mpi/$case.json" --out "$T/$case-mpi" --threads 1 --quiet --no-report
  /usr/bin/python3 - "$T/$case-threads" "$T/$case-mpi" <<'PY'
import json, sys
a, b = (json.load(open(d + "/optimum.json")) for d in sys.argv[1:3])
for j in (a, b):
    j.pop("wall_time_s"); j.pop("threads")
diff = [k for k in a if a[k] != b.get(k)]
assert not diff, "optimum.json differs in " + ", ".join(diff)
ea, eb = (open(d + "/evaluations.csv").read() for d in sys.argv[1:3])
assert ea == eb, "evaluations.csv differs"
print(sys.argv[1].rsplit("/", 1)[1], ": the same optimum.json and evaluations.csv,", ea.count("\n") - 1, "evaluations")
PY
done
