#!/bin/sh
# Fill fuzz/corpus/<target>/ with seed inputs from the repository's examples and fixtures and
# the shared benchmark domains (small ones). Safe to rerun: it only adds files.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
fx="$root/crates/quadpave/tests/fixtures"
shared="${QUADPAVE_DOMAINS:-$root/../shared/domains}"
c="$here/corpus"
mkdir -p "$c/geometry_toml" "$c/geometry_json" "$c/nodes_json" "$c/poly" "$c/msh" "$c/mesh_polygon"

cp "$root"/examples/*.toml "$c/geometry_toml/"
# The same geometries in JSON syntax (one schema, two syntaxes).
python3 - "$root/examples" "$c/geometry_json" <<'PY'
import json, pathlib, sys, tomllib
src, dst = map(pathlib.Path, sys.argv[1:])
for f in sorted(src.glob("*.toml")):
    (dst / (f.stem + ".json")).write_text(json.dumps(tomllib.loads(f.read_text())))
PY
# Small benchmark domains (the big scale_* files only slow the fuzzer down) and saved
# regression domains.
for f in "$shared"/*.json "$fx"/regressions/*.json; do
    [ -f "$f" ] || continue
    [ "$(wc -c <"$f")" -le 30000 ] && cp "$f" "$c/nodes_json/"
done
cp "$fx"/input/*.poly "$c/poly/"
cp "$fx"/input/*.msh "$c/msh/"
# A few polygons for mesh_polygon: a plain star, one with holes, one at 1e12, one on the grid.
python3 - "$c/mesh_polygon" <<'PY'
import pathlib, sys
d = pathlib.Path(sys.argv[1])
seeds = {
    "star": [0, 0, 5] + [128, 200] * 8 + [4] * 8,
    "holes": [2, 0, 7] + [100, 255] * 10 + [6] * 10
             + [60, 60, 100, 5] + [128, 255] * 5 + [2] * 5
             + [200, 200, 60, 3] + [128, 255] * 3 + [3] * 3,
    "huge": [0xD0, 0, 4] + [128, 255] * 7 + [5] * 7,
    "tiny": [0xC0, 0, 4] + [128, 255] * 7 + [5] * 7,
    "far": [0, 255, 4] + [128, 255] * 7 + [5] * 7,
    "grid": [4, 0, 1, 0, 0, 15, 0, 15, 15, 0, 15, 3, 3, 3, 3],
}
for name, b in seeds.items():
    (d / name).write_bytes(bytes(b))
PY
for t in "$c"/*; do echo "$(basename "$t"): $(ls "$t" | wc -l) seeds"; done
