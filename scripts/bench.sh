#!/usr/bin/env bash
# Benchmarks quadpave against Gmsh and Triangle on the shared domains and rewrites
# docs/benchmarks.md and docs/img/bench_time.png. Not part of the test suite.
#
#   scripts/bench.sh [--quick] [--runs N] [--only NAME ...]   (arguments go to scripts/bench.py)
#
# Needs python3 (>= 3.9) with venv, cargo, and ../shared/domains beside the repository.
# Honours CARGO_TARGET_DIR (the binary is looked up there). On a shared machine run it
# under `nice -n 19`; the timings are then noisier, the instruction counts of callgrind not.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV=.venv-bench
if [[ ! -x "$VENV/bin/python" ]]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --upgrade pip
"$VENV/bin/python" -m pip install --quiet -r scripts/requirements-bench.txt

cargo build --release -p quadpave-cli

exec "$VENV/bin/python" scripts/bench.py "$@"
