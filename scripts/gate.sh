#!/usr/bin/env bash
# The quality gate of a change that alters meshes: the working tree against a base revision.
#
#   scripts/gate.sh [BASE_REV] [--n N] [--start SEED]      (default: main, 1000 seeds from 4500)
#
# Builds BASE_REV in a temporary worktree (its own target dir) and the working tree (the
# usual target dir), runs the soak with `--table` on both, compares the tables seed by seed
# (scripts/soak_compare.py: paired means with 95 % intervals and tolerances) and prints the
# shared domains' figures side by side. Exit status: that of soak_compare.py. Takes a few
# minutes (two release builds, two soaks). See docs/robustness.md.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/compare_common.sh
soak_options "scripts/gate.sh [BASE_REV] [--n N] [--start SEED]" "$@"
two_builds "$base"
domains=("${shared_domains[@]}")
run() { # label examples-dir
  soak_table "$1" "$2"
  if [ ${#domains[@]} -gt 0 ]; then
    RAYON_NUM_THREADS=1 "$2/pave_domains" "${domains[@]}" | grep " quads " >"$work/$1.dom"
  else
    : >"$work/$1.dom"
  fi
}
run base "$base_examples"
run new "$new_examples"

for w in base new; do
  echo "== soak, $w"
  grep -E "succeeded|failed|invalid|poor|stretched|worst" "$work/$w.soak" | cut -c1-110 || true
done
echo "== shared domains (name, quads, QEAS<0.1, max QEAS, min scaled Jacobian, max aspect)"
fig() {
  sed -E 's/^([a-z0-9_]+) +quads +([0-9]+).*QEAS<0.1 ([0-9.]+) %.*max QEAS ([0-9.]+).*Jacobian ([0-9.]+), max aspect ratio ([0-9.]+).*/\1 \2 \3 \4 \5 \6/' "$1"
}
paste -d' ' <(fig "$work/base.dom") <(fig "$work/new.dom") |
  awk '{printf "%-14s base %6s %6s %s %s %4s | new %6s %6s %s %s %4s\n", $1, $2, $3, $4, $5, $6, $8, $9, $10, $11, $12}'
echo "== seed by seed (new - base)"
python3 scripts/soak_compare.py "$work/base.tsv" "$work/new.tsv"
