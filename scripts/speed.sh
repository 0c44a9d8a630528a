#!/usr/bin/env bash
# The speed of the working tree against a base revision, stage by stage, on one core.
#
#   scripts/speed.sh [BASE_REV] [--runs N] [--instructions] [DOMAIN ...]
#       (default: main, 15 runs, three_circles transition complex pit)
#
# Builds BASE_REV in a temporary worktree (its own target dir) and the working tree, then runs
# `pave_domains` on each domain (a name in ../shared/domains or a path) N times, base and new
# in turn, with RAYON_NUM_THREADS=1, and prints the fastest time of each stage (paving,
# clean-up, smoothing, whole pipeline, in-process) and new / base of the whole. Turns
# interleave and the fastest counts, so that a machine shared with other work slows both
# alike. `--instructions` adds the instruction counts of one run of each under callgrind
# (valgrind), which do not depend on the load at all. Check that the meshes are the same
# with scripts/same_meshes.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
base=main
runs=15
instructions=0
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --instructions) instructions=1; shift ;;
    -*) echo "usage: scripts/speed.sh [BASE_REV] [--runs N] [--instructions] [DOMAIN ...]" >&2; exit 2 ;;
    *) if [ -z "${base_set:-}" ] && git rev-parse -q --verify "$1^{commit}" >/dev/null; then
         base=$1; base_set=1
       else
         names+=("$1")
       fi
       shift ;;
  esac
done
[ ${#names[@]} -gt 0 ] || names=(three_circles transition complex pit)
files=()
for d in "${names[@]}"; do
  f=$d
  [ -e "$f" ] || f="../shared/domains/$d.json"
  [ -e "$f" ] || { echo "no domain $d (neither a file nor ../shared/domains/$d.json)" >&2; exit 2; }
  files+=("$(cd "$(dirname "$f")" && pwd)/$(basename "$f")")
done
. scripts/compare_common.sh
two_builds "$base"

# One run: "pave clean-up smooth total" in ms.
stages() {
  RAYON_NUM_THREADS=1 "$1/pave_domains" "$2" 2>/dev/null | head -n 1 | awk '
    function ms(x) { if (x ~ /µs$/) return substr(x, 1, length(x) - 2) / 1000
                     if (x ~ /ms$/) return substr(x, 1, length(x) - 2) + 0
                     return substr(x, 1, length(x) - 1) * 1000 }
    { for (i = 1; i < NF; i++) {
        if ($i == "pave") p = ms($(i + 1)); if ($i == "clean-up") c = ms($(i + 1))
        if ($i == "smooth") s = ms($(i + 1)); if ($i == "total") t = ms($(i + 1)) }
      print p, c, s, t }'
}
printf '%-16s %-5s %9s %9s %9s %9s\n' domain build "pave ms" "clean ms" "smooth ms" "total ms"
for f in "${files[@]}"; do
  d=$(basename "$f" .json)
  for i in $(seq "$runs"); do
    echo "base $(stages "$base_examples" "$f")"
    echo "new $(stages "$new_examples" "$f")"
  done | awk -v d="$d" '
    { for (k = 2; k <= 5; k++) if (!(($1, k) in best) || $k < best[$1, k]) best[$1, k] = $k }
    END {
      for (w = 0; w < 2; w++) {
        b = w ? "new" : "base"
        printf "%-16s %-5s %9.2f %9.2f %9.2f %9.2f\n", d, b, best[b, 2], best[b, 3], best[b, 4], best[b, 5]
      }
      printf "%-16s new / base of the total: %.3f\n", d, best["new", 5] / best["base", 5]
    }'
done
if [ $instructions = 1 ]; then
  command -v valgrind >/dev/null || { echo "--instructions needs valgrind" >&2; exit 2; }
  echo "instructions (callgrind, one run of pave_domains):"
  for f in "${files[@]}"; do
    for w in base new; do
      ex=$base_examples
      [ $w = new ] && ex=$new_examples
      n=$(RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file=/dev/null \
          "$ex/pave_domains" "$f" 2>&1 >/dev/null | sed -n 's/.*Collected : *//p')
      printf '%-16s %-5s %14s\n' "$(basename "$f" .json)" $w "$n"
    done
  done
fi
