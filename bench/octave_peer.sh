#!/usr/bin/env bash
# The Octave (ode45) peer: bench/octave_peer.m on the Sec 8 design beside absorber-sim.
#   bench/octave_peer.sh BUILD_DIR/absorber-sim [octave_peer.m options: --t-end 100 --rtol 1e-9|default ...]
# GNU Octave comes with `./setup.sh bench`; without it this says so and exits 0 (skipped).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: bench/octave_peer.sh PATH/absorber-sim [--t-end S] [--rtol R|default] [--sim-rtol R] [--check]" >&2; exit 2; }
SIM=$1
shift
if ! command -v octave-cli >/dev/null; then
  echo "octave peer skipped: GNU Octave is not installed (./setup.sh bench installs it)"
  exit 0
fi
# Debian's Octave 7.3 prints "ignoring const execution_exception" at every exit (its exit status is
# right): filtered so that a real error stands out.
octave-cli --no-init-file --quiet bench/octave_peer.m --sim "$SIM" "$@" 2> >(grep -v 'ignoring const execution_exception' >&2)
