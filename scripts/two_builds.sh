# Sourced by gate.sh, same_meshes.sh and speed.sh (from the repository root):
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
