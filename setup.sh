#!/usr/bin/env bash
# The whole set-up on Debian 12, in one place:
#   ./setup.sh run   installs what is missing, builds (Release) and runs the main job
#   ./setup.sh test  installs what is missing, builds and runs the whole test suite
#   ./setup.sh sanitize  the test suite built with AddressSanitizer + UBSan (build-asan/)
#   ./setup.sh fuzz      the libFuzzer targets of tests/fuzz, FUZZ_RUNS inputs each (build-fuzz/)
#   ./setup.sh bench     builds everything and runs every benchmark of bench/README.md (bench/run_all.sh;
#                        installs GNU Octave too, for its peer)
#   ./setup.sh screenshot PAGE.html OUT.png   looks at a report as a reader would (installs Chromium)
# Every dependency is a Debian package listed here, or an npm package pinned by package-lock.json
# (installed by `npm ci`); nothing is installed by hand.
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(
  g++ cmake make
  libeigen3-dev libsundials-dev nlohmann-json3-dev libnlopt-cxx-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  python3-scipy  # the independent SciPy implementation that a test compares against
  libpagmo-dev   # the peer optimiser of bench/bench_pagmo (pagmo2's pso_gen)
  gnuplot-nox    # the figures of report.html (without it the reports say how to get them)
  libopenmpi-dev openmpi-bin  # absorber-opt under mpirun; without them it runs on threads
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib  # the Python module, its tests, examples/sweep_r.py
  clang libclang-rt-14-dev libomp-14-dev  # ./setup.sh fuzz: libFuzzer, its sanitizers, clang's OpenMP
)

install_missing() {
  local missing=() p
  for p in "${PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo=sudo
    $sudo apt-get update
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
  fi
}

# The report pages' chart library and their browser test: Debian's nodejs, npm and chromium, then
# `npm ci` from package-lock.json (echarts, inlined into every page at build time; puppeteer-core,
# which drives the system Chromium). Optional: where any of it cannot be installed (no network, a
# nodejs from elsewhere that conflicts with Debian's npm) the build still works, the pages fall back
# to gnuplot images and the browser test reports itself skipped.
install_web() {
  local missing=()
  command -v node >/dev/null || missing+=(nodejs)
  command -v npm >/dev/null || missing+=(npm)
  [ -x /usr/bin/chromium ] || missing+=(chromium)
  if ((${#missing[@]})); then
    (PACKAGES=(); install_missing "${missing[@]}") ||
      echo "setup: could not install ${missing[*]}: the report pages fall back to gnuplot images" >&2
  fi
  if command -v npm >/dev/null; then
    # npm ci starts from scratch each time: only when the lockfile changed since the last install.
    if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
      npm ci --no-audit --no-fund || echo "setup: npm ci failed: the report pages fall back to gnuplot images" >&2
    fi
  fi
}

# The MATLAB user's path as a peer benchmark (bench/octave_peer.sh): GNU Octave and its ode45.
# Only for `bench`: it is ~50-90 packages that nothing else needs. Optional: without it the Octave
# peer reports itself skipped.
install_bench_extras() {
  if ! command -v octave-cli >/dev/null; then
    (PACKAGES=(); install_missing octave) ||
      echo "setup: could not install octave: the Octave peer is skipped" >&2
  fi
  # Header-only SIMD libraries for bench/bench_simd_types (the ensemble's lane type, measured
  # against std::experimental::simd); without them that benchmark is not built.
  (PACKAGES=(); install_missing libxsimd-dev libhwy-dev) ||
    echo "setup: could not install libxsimd-dev libhwy-dev: bench_simd_types is skipped" >&2
}

PROGRAMS=(absorber-opt absorber-sim absorber-compare absorber-landscape absorber-report)

# build [TARGET...]: everything, or only the named targets (and what they need); the Python module
# too when they are named and pybind11 is there.
build() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  local targets=()
  if (($#)); then
    targets=(--target "$@")
    # grep reads the whole list: grep -q would stop early, and under pipefail the pipe would fail
    cmake --build build --target help | grep absorber_python >/dev/null && targets+=(absorber_python)
  fi
  cmake --build build -j"$(nproc)" "${targets[@]}"
}

case "${1:-}" in
  run)
    install_missing
    install_web
    # The programs and the Python module (the README's tour uses them); the tests and benchmarks
    # build with `test`.
    build "${PROGRAMS[@]}"
    ./build/absorber-opt --bounds bounds/paper.json --out out
    ;;
  test)
    install_missing
    install_web
    build
    ctest --test-dir build --output-on-failure -j"$(nproc)"
    ;;
  bench)
    install_missing
    install_web
    install_bench_extras
    build
    bench/run_all.sh build
    ;;
  sanitize)
    # The whole suite but the benchmark smoke run, the install test (neither exercises new code
    # paths; the install test builds a second project), the mpirun tests (Open MPI's own
    # start-up allocations read as leaks to LeakSanitizer: the MPI test and the rank-kill fault
    # test) and the browser test (Chromium's own memory is not ours to check; check_report.py
    # covers the pages' writers under the sanitizers); and four long searches whose code other
    # cases run under the sanitizers too (the comparison's 1-against-2-threads study and its
    # damping axis, the NES and TMD searches: 9 of the sanitized run's CPU minutes while the SIMD
    # lanes were address-checked, not measured since; for CI's time);
    # and the three kill-and-resume fault tests (42 absorber-opt runs killed and resumed: they check
    # what a resumed run writes, and the checkpoint code they pass through is run sanitized by the
    # journal tests, the Ctrl-C and resume cases and the corrupt and disk-full fault tests).
    # Any sanitizer report fails the test.
    install_missing
    cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=None -DABSORBER_SANITIZE=ON -DABSORBER_BUILD_BENCH=OFF
    cmake --build build-asan -j"$(nproc)"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E 'Install\.|Bench\.|Mpi\.|Faults\.rank-kill|Browser\.|Compare\.OneAndTwoThreadsGiveTheSameStudy|CompareAxes\.TheBareArmRow|OptimizeFamilies\.(Nes|Tmd)Search|Faults\.interrupt\.'
    ;;
  fuzz)
    install_missing
    CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=None -DABSORBER_FUZZ=ON \
      -DABSORBER_BUILD_TESTS=OFF -DABSORBER_BUILD_BENCH=OFF
    cmake --build build-fuzz -j"$(nproc)" --target fuzz_scenario fuzz_bounds fuzz_report fuzz_checkpoint
    for t in scenario bounds report checkpoint; do
      # A copy of the seeds: libFuzzer adds what it finds to its first corpus directory.
      corpus=$(mktemp -d)
      cp tests/fuzz/corpus/$t/* "$corpus"/
      # Its progress lines run to megabytes: the last 200 keep any crash report and the final stats
      # (pipefail keeps the fuzzer's exit status).
      echo "fuzz_$t: ${FUZZ_RUNS:-100000} inputs"
      # A fixed seed (FUZZ_SEED, default 1): CI replays the same inputs, so its verdict is reproducible.
      ASAN_OPTIONS=detect_leaks=1 ./build-fuzz/tests/fuzz/fuzz_$t -runs="${FUZZ_RUNS:-100000}" -seed="${FUZZ_SEED:-1}" -max_len=16384 \
        -print_final_stats=1 "$corpus" 2>&1 | tail -n 200
      rm -rf "$corpus"
    done
    ;;
  screenshot)
    # Not needed to build or test: only to look at report.html the way a reader's browser shows it.
    [ $# -eq 3 ] || { echo "usage: ./setup.sh screenshot PAGE.html OUT.png" >&2; exit 2; }
    PACKAGES=()
    install_missing chromium
    chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1200,"${HEIGHT:-6000}" \
      --screenshot="$3" "file://$(realpath "$2")"
    ;;
  *)
    echo "usage: ./setup.sh run|test|bench|sanitize|fuzz|screenshot" >&2
    exit 2
    ;;
esac
