#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds apps/sweep_mass_bound.cpp as a separate
# project with find_package(absorber), and runs it on a tiny problem. Reference: it must build,
# run, and print one row per swept bound with the bound it was given. The sweep's optimum is not
# re-run with more modes or at other link dampings (checks off: ~90 % of its time otherwise; what
# this test checks, the rows and their bounds, does not depend on them).
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > /dev/null
cmake -S "$source_dir/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DSWEEP_SOURCE="$source_dir/apps/sweep_mass_bound.cpp" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/build" -j2 > /dev/null
cat > "$work/b.json" <<'JSON'
{"scenario": {"impact": {"target_peak_m": 0.0881}, "simulation": {"t_end_s": 20}},
 "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
               "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
 "pso": {"swarm_size": 2, "iterations": 1}, "polish": {"algorithm": "none"},
 "checks": {"modal_extra_modes": 0, "damping_table": false}}
JSON
out=$("$work/build/sweep" "$work/b.json" 0.1 0.2)
echo "$out"
rows=$(echo "$out" | grep -c -E '^0\.(1|2),')
[ "$rows" -eq 2 ] || { echo "expected 2 rows, got $rows"; exit 1; }
# The bounds files are installed and found by name from any directory, the installed ones first.
for f in "$source_dir"/bounds/*.json; do
  cmp -s "$f" "$work/prefix/share/absorber/bounds/$(basename "$f")" || { echo "not installed: bounds/$(basename "$f")"; exit 1; }
done
msg=$(cd "$work" && "$work/prefix/bin/absorber-opt" --bounds no-such.json --out o 2>&1) && { echo "a missing bounds file was accepted"; exit 1; }
case "$msg" in *"looked in $work/no-such.json, $work/prefix/share/absorber/bounds/no-such.json"*) ;; *) echo "unexpected: $msg"; exit 1;; esac
msg=$(cd "$work" && "$work/prefix/bin/absorber-opt" --bounds paper.json --iterations 1000000 --out o 2>&1) && { echo "no limit"; exit 1; }
case "$msg" in *"must be <= 1e+06"*) ;; *) echo "paper.json not found from $work: $msg"; exit 1;; esac
# The public surface (tests/consumer/public_api.cpp): every check prints its reference; any failure exits 1.
"$work/build/public_api"
# Only the public headers are installed: no internal one (src/<layer>/*.hpp) leaks into the prefix.
leaked=$(find "$work/prefix/include" -name '*.hpp' | grep -v -E '/absorber/(absorber\.hpp|(core|model|dynamics|analysis|search|report)/[a-z_]+\.hpp)$' || true)
[ -z "$leaked" ] || { echo "installed headers outside the public API: $leaked"; exit 1; }
for internal in exact_model floating_frame integrator butcher opt_report report_runs html atomic_file json_reader; do
  if find "$work/prefix/include" -name "$internal.hpp" | grep -q .; then echo "internal header installed: $internal.hpp"; exit 1; fi
done
