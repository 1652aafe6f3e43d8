#!/usr/bin/env bash
# The report pages of the four programs in headless Chromium (check_pages.js says what is checked):
#   browser_test.sh BUILD_DIR SOURCE_DIR
# Small real runs (seconds each), then the browser. Screenshots at 1280 px stay in
# BUILD_DIR/browser-screenshots/. Exit 77 (CTest: skipped) when the browser, node or the npm
# packages are not installed, or the programs were built without the chart library.
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
skip() { echo "SKIPPED: $1 (./setup.sh test installs it)"; exit 77; }
command -v node >/dev/null || skip "node not found"
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || skip "no Chromium at ${CHROMIUM:-/usr/bin/chromium}"
[ -d "$src/node_modules/puppeteer-core" ] || skip "no node_modules/puppeteer-core (npm ci)"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/s.json" <<'J'
{"impact": {"speed_m_s": 60.0}, "simulation": {"t_end_s": 25.0}, "metrics": {"residual_window_s": 2.0}}
J
cat > "$work/b.json" <<'J'
{"scenario": {"impact": {"target_peak_m": 0.0881}, "simulation": {"t_end_s": 25.0}, "metrics": {"residual_window_s": 2.0}, "model": "paper"},
 "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
               "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
 "pso": {"swarm_size": 8, "iterations": 3}, "polish": {"max_evaluations": 4}}
J
"$build/absorber-sim" --scenario "$work/s.json" --report --out "$work/sim" --quiet
grep -q 'id="report-data"' "$work/sim/report.html" || skip "the programs were built without the chart library (npm ci, then cmake again)"
"$build/absorber-opt" --bounds "$work/b.json" --out "$work/opt" --quiet --threads 2 --no-reproduction
# Two objectives: the page of a multi-objective search, its front of several members.
"$build/absorber-opt" --bounds "$src/tests/browser/multi_objective.json" --out "$work/multi" --quiet --threads 2 --no-reproduction
"$build/absorber-landscape" --bounds "$work/b.json" --vars m3_kg,r_m --grid 5 --center "$work/opt/optimum.json" --out "$work/landscape" --threads 2 > /dev/null
# The comparison on the paper model, as the other runs here: the same seven figures and six tables as
# on the exact model (what the page check reads), a quarter less CPU.
(cd "$src" && "$build/absorber-compare" --quick --model paper --peaks 0.01 0.0881 --iterations 2 --threads 2 --out "$work/compare" --quiet)
cd "$src/tests/browser"
node check_pages.js "$build/browser-screenshots" "opt:$work/opt" "opt:$work/multi" "sim:$work/sim" "compare:$work/compare" "landscape:$work/landscape"
