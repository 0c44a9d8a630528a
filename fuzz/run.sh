#!/bin/sh
# Run one fuzz target gently (lowest priority, one job) for SECONDS (default 600):
#   fuzz/run.sh TARGET [SECONDS] [extra libFuzzer flags...]
# Targets: geometry_toml geometry_json nodes_json poly msh mesh_polygon.
# Crashes land in fuzz/artifacts/TARGET/; the corpus grows in fuzz/corpus/TARGET/.
# FUZZ_BUILD=-O builds without debug assertions (faster; the default keeps them on).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
target=$1
secs=${2:-600}
shift; [ $# -gt 0 ] && shift
cd "$here"
[ -d "corpus/$target" ] || ./seed_corpus.sh
case $target in
    geometry_toml|geometry_json) dict=dict/geometry.dict ;;
    mesh_polygon) dict= ;;
    *) dict=dict/$target.dict ;;
esac
# mesh_polygon gives the mesher a 5 s time-out: 30 s means the time-out was ignored.
case $target in mesh_polygon) timeout=30 ;; *) timeout=10 ;; esac
# A geometry file may legitimately ask for millions of boundary edges (`size` tiny against
# a curve made huge by one mutated number): seconds of honest work, not a hang. Fork mode
# records such inputs in artifacts/ and goes on; check each one (see docs/robustness.md).
fork=
jobs="-jobs=1 -workers=1"
case $target in geometry_*) fork="-fork=1 -ignore_timeouts=1 -ignore_ooms=1" jobs= ;; esac
CARGO_BUILD_JOBS=1 exec nice -n 19 cargo +nightly fuzz run -s none ${FUZZ_BUILD:-} --target-dir "${FUZZ_TARGET_DIR:-target}" "$target" "corpus/$target" -- \
    $jobs -max_total_time="$secs" -timeout="$timeout" -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 ${dict:+-dict=$dict} $fork "$@"
