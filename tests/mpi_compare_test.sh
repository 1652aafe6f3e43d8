#!/usr/bin/env bash
# CTest Mpi.CompareSameStudyAsThreads: absorber-compare under `mpirun -np 2 --oversubscribe` (one
# thread a rank) writes the threaded run's files (2 threads): every CSV, comparison.json and
# comparison.md, and report.html bit for bit, the wall time and the thread count aside. Reference:
# the threaded run (an invariant of the run-wide executor: where a run happens changes no number).
# And the work is shared: rank 1 made runs of the searches and sweeps ("MPI: runs per rank"),
# which a study that ran everything on rank 0, or every rank the whole study, would not print.
# The study: --quick (25 Dec 2026, a shared 2-core machine at load 6: the test took 36 s, the
# threaded run about 14 s of CPU time, the mpirun run about 22 s; bench/README.md).
set -euo pipefail
B=$1 S=$2
CMP=$B/absorber-compare
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$S"  # the default bounds files are named from the project's root
STUDY=(--quick)
"$CMP" "${STUDY[@]}" --out "$T/threads" --threads 2 --quiet
mpirun -np 2 --oversubscribe "$CMP" "${STUDY[@]}" --out "$T/mpi" --threads 1 > "$T/mpi.log" </dev/null
/usr/bin/python3 - "$T/threads" "$T/mpi" "$T/mpi.log" <<'PY'
import json, os, re, sys
a, b, log = sys.argv[1:4]
runs = [int(n) for n in re.search(r"MPI: runs per rank:((?: \d+)+)", open(log).read()).group(1).split()]
assert len(runs) == 2 and runs[1] > 0, f"rank 1 made no runs: {runs}"
files = sorted(os.listdir(a))
assert files == sorted(os.listdir(b)), f"different files: {files} and {sorted(os.listdir(b))}"
def masked(name, text):
    # The wall time (comparison.md, report.html) is the run's, not the study's.
    return re.sub(r"[0-9.]+ s wall time", "T s wall time", text)
checked = 0
for f in files:
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if not os.path.isfile(pa):
        continue
    if f == "comparison.json":
        ja, jb = json.load(open(pa)), json.load(open(pb))
        for j in (ja, jb):
            j.pop("wall_time_s")
            j["options"].pop("threads")
        assert ja == jb, "comparison.json differs in " + ", ".join(k for k in ja if ja[k] != jb.get(k))
    else:
        ta, tb = open(pa, encoding="utf-8", errors="surrogateescape").read(), open(pb, encoding="utf-8", errors="surrogateescape").read()
        assert masked(f, ta) == masked(f, tb), f + " differs"
    checked += 1
assert checked >= 8, f"only {checked} files compared"
print("ranks made", runs, "runs;", checked, "files the same:", ", ".join(files))
PY
