# Sourced by gate.sh, same_meshes.sh and speed.sh (from the repository root).
#
#   soak_options USAGE "$@"
# reads [BASE_REV] [--n N] [--start SEED] into `base` (default main), `n` (1000) and `start`
# (4500); prints USAGE and exits 2 on anything else.
#
#   soak_table LABEL EXAMPLES_DIR
# soaks seeds start..start+n with that build's `soak --table` into $work/LABEL.tsv (its
# summary in $work/LABEL.soak); exits 2 if it wrote no table (a revision before --table).
#
#   two_builds BASE_REV
# builds the examples `soak` and `pave_domains` of BASE_REV in a temporary worktree (with its
# own target dir, never shared with another tree) and of the working tree (its usual target
# dir), and sets `work` (a temporary dir, removed on exit with the worktree), `base_examples`
# and `new_examples` (the two examples dirs). Also sets `shared_domains`: the shared domains
# the comparisons mesh, those present of the paper's four and the others.
two_builds() {
  local base=$1 here
  here=$(pwd)
  work=$(mktemp -d "${TMPDIR:-/tmp}/quadpave-cmp.XXXXXX")
  trap 'git worktree remove --force "$work/base" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
  git worktree add --detach -q "$work/base" "$base"
  local build='cargo build --release -q -p quadpave --example soak --example pave_domains'
  echo "building $base and the working tree ..." >&2
  (cd "$work/base" && CARGO_TARGET_DIR="$work/target" $build)
  local new_target=${CARGO_TARGET_DIR:-$here/target}
  (cd "$here" && CARGO_TARGET_DIR="$new_target" $build)
  base_examples="$work/target/release/examples"
  new_examples="$new_target/release/examples"
  shared_domains=()
  local d f
  for d in pit transition three_circles complex perforated sliver scale_1e3 scale_1e4 scale_1e5; do
    f="$here/../shared/domains/$d.json"
    [ -e "$f" ] && shared_domains+=("$f")
  done
  return 0
}

soak_options() {
  local usage=$1
  shift
  base=main
  n=1000
  start=4500
  while [ $# -gt 0 ]; do
    case "$1" in
      --n) n=$2; shift 2 ;;
      --start) start=$2; shift 2 ;;
      -*) echo "usage: $usage" >&2; exit 2 ;;
      *) base=$1; shift ;;
    esac
  done
}

soak_table() {
  echo "soak $1: seeds $start..$((start + n)) ..." >&2
  RAYON_NUM_THREADS=1 "$2/soak" --n "$n" --start "$start" --timeout 30 --quiet \
    --out "$work/failures-$1" --table "$work/$1.tsv" >"$work/$1.soak" 2>&1 || true
  if [ ! -s "$work/$1.tsv" ]; then
    echo "the $1 soak wrote no table (a revision before soak --table?):" >&2
    tail -3 "$work/$1.soak" >&2
    exit 2
  fi
}
