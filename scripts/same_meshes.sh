#!/usr/bin/env bash
# The check of a change meant to leave every mesh as it was (a speed-up, a refactoring): the
# working tree against a base revision.
#
#   scripts/same_meshes.sh [BASE_REV] [--n N] [--start SEED]   (default: main, 1000 seeds from 4500)
#
# Builds BASE_REV in a temporary worktree (its own target dir) and the working tree, writes
# the shared domains' meshes with `pave_domains --dump` and `--raw --dump` (the paver alone)
# and compares them byte for byte, then soaks the seeds on both with `--table` and compares
# the tables figure for figure (scripts/soak_compare.py --same; the time is not compared).
# Exit status 0 only if nothing differs. A few minutes (two release builds, two soaks). For a
# change that does alter meshes, scripts/gate.sh judges it instead.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/compare_common.sh
soak_options "scripts/same_meshes.sh [BASE_REV] [--n N] [--start SEED]" "$@"
two_builds "$base"
differ=0
if [ ${#shared_domains[@]} -gt 0 ]; then
  for w in base new; do
    ex=$base_examples
    [ $w = new ] && ex=$new_examples
    mkdir -p "$work/$w/full" "$work/$w/raw"
    RAYON_NUM_THREADS=1 "$ex/pave_domains" --dump "$work/$w/full" "${shared_domains[@]}" >/dev/null
    RAYON_NUM_THREADS=1 "$ex/pave_domains" --raw --dump "$work/$w/raw" "${shared_domains[@]}" >/dev/null
  done
  for f in "${shared_domains[@]}"; do
    d=$(basename "$f" .json)
    for kind in full raw; do
      if ! cmp -s "$work/base/$kind/$d.json" "$work/new/$kind/$d.json"; then
        echo "DIFFERENT: $d ($kind)"
        differ=1
      fi
    done
  done
  [ $differ = 0 ] && echo "same meshes: ${#shared_domains[@]} shared domains, full and raw"
fi
soak_table base "$base_examples"
soak_table new "$new_examples"
python3 scripts/soak_compare.py --same "$work/base.tsv" "$work/new.tsv" || differ=1
exit $differ
