#!/usr/bin/env bash
# The one command that runs the whole quadpave test suite on a fresh machine (Debian, a Rust
# toolchain, Python 3.11 with pip):
#   1. a virtualenv in .venv with the Python test dependencies (requirements-dev.txt),
#   2. the Python package built and installed into it (once its pyproject.toml exists),
#   3. cargo test for the Rust workspace (the Python extension crate excluded: it is tested
#      through Python),
#   4. rustfmt and clippy (each counted as one test),
#   5. pytest tests/python.
# It exits non-zero if anything failed and ends with a line "total: N passed, M failed, K skipped".
#
# Environment: PYTHON (interpreter for the venv, default python3.11 or python3),
# QUADPAVE_PROFILE (cargo profile, default dev: the workspace's dev profile is optimized, and
# sharing it with everyday builds keeps the suite fast on 2 cores), QUADPAVE_STEP_TIMEOUT
# (seconds each of cargo test and pytest may take, default 2400: a hanging test fails the run
# with a message instead of running into CI's time limit).
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT" || exit 1
PROFILE=${QUADPAVE_PROFILE:-dev}
STEP_TIMEOUT=${QUADPAVE_STEP_TIMEOUT:-2400}
VENV="$ROOT/.venv"
LOGDIR="$ROOT/target/test-logs"
mkdir -p "$LOGDIR"
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1

passed=0
failed=0
skipped=0
problems=()
t_start=$SECONDS

step() { printf '\n==> %s\n' "$*"; }
problem() {
    problems+=("$*")
    printf 'FAILED: %s\n' "$*"
}

# The default (no flag) for dev, so that the build is shared with plain `cargo test`.
case "$PROFILE" in
dev) TARGET_SUBDIR=debug CARGO_PROFILE_FLAGS=() ;;
*) TARGET_SUBDIR=$PROFILE CARGO_PROFILE_FLAGS=(--profile "$PROFILE") ;;
esac

# ---- 1. Python environment ------------------------------------------------------------------
pick_python() {
    if [ -n "${PYTHON:-}" ]; then
        echo "$PYTHON"
    elif command -v python3.11 >/dev/null 2>&1; then
        echo python3.11
    else
        echo python3
    fi
}

setup_venv() {
    if [ ! -x "$VENV/bin/python" ]; then
        local py
        py=$(pick_python)
        step "creating $VENV with $py ($($py --version 2>&1))"
        "$py" -m venv "$VENV" || {
            echo "could not create a virtualenv: on Debian, 'apt-get install python3-venv'"
            return 1
        }
    fi
    # Reinstall only when the requirements changed (keeps reruns fast).
    local stamp="$VENV/.requirements.sha256" want
    want=$(sha256sum requirements-dev.txt | cut -d' ' -f1)
    if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
        step "installing Python test dependencies (requirements-dev.txt)"
        "$VENV/bin/python" -m pip install -q --upgrade pip &&
            "$VENV/bin/python" -m pip install -q -r requirements-dev.txt || return 1
        echo "$want" >"$stamp"
    fi
    ensure_gmsh_libs
}

# The gmsh wheel links a few X11/OpenGL libraries that a minimal Debian may lack.
ensure_gmsh_libs() {
    "$VENV/bin/python" -c "import gmsh" 2>/dev/null && return 0
    step "gmsh does not import; installing its shared libraries with apt-get"
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        DEBIAN_FRONTEND=noninteractive apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
                libglu1-mesa libgl1 libxrender1 libxcursor1 libxft2 libxinerama1 libxi6 \
                libxext6 libfontconfig1 >/dev/null
    fi
    "$VENV/bin/python" -c "import gmsh" || {
        echo "gmsh still does not import (see the error above)"
        return 1
    }
}

# ---- 2. the Python package ------------------------------------------------------------------
install_python_package() {
    local dir
    for dir in "$ROOT" "$ROOT/crates/quadpave-py"; do
        if [ -f "$dir/pyproject.toml" ]; then
            step "building and installing the Python package in .${dir#"$ROOT"} (maturin develop, profile $PROFILE)"
            (cd "$dir" && VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" \
                "$VENV/bin/maturin" develop --quiet --profile "$PROFILE")
            return $?
        fi
    done
    step "no pyproject.toml yet (root or crates/quadpave-py): skipping the Python package"
}

# ---- 3. Rust --------------------------------------------------------------------------------
# Add up cargo test's results per test binary: its "test result:" line, or, for a binary that
# crashed or was killed before printing one, its per-test lines plus one failure for the crash.
count_cargo() {
    local log=$1 p f i
    read -r p f i < <(awk '
        function flush() {
            if (!open) return
            if (have) { P += rp; F += rf; I += ri } else { P += sp; F += sf + 1; I += si }
            open = 0
        }
        /^ *(Running|Doc-tests) / { flush(); open = 1; have = sp = sf = si = 0; next }
        /^test .* \.\.\. ok$/ { sp++ }
        /^test .* \.\.\. FAILED$/ { sf++ }
        /^test .* \.\.\. ignored/ { si++ }
        /^test result:/ {
            have = 1; rp = rf = ri = 0
            for (k = 1; k <= NF; k++) {
                if ($k ~ /^passed;?$/) rp = $(k-1)
                if ($k ~ /^failed;?$/) rf = $(k-1)
                if ($k ~ /^ignored;?$/) ri = $(k-1)
            }
        }
        END { flush(); print P+0, F+0, I+0 }' "$log")
    passed=$((passed + p))
    failed=$((failed + f))
    skipped=$((skipped + i))
    echo "cargo: $p passed, $f failed, $i ignored"
}

run_cargo_tests() {
    step "cargo test --workspace --exclude quadpave-py (profile $PROFILE)"
    local log="$LOGDIR/cargo-test.log"
    timeout --kill-after=30 "$STEP_TIMEOUT" \
        cargo test --workspace --exclude quadpave-py "${CARGO_PROFILE_FLAGS[@]}" --no-fail-fast 2>&1 | tee "$log"
    local rc=${PIPESTATUS[0]}
    [ "$rc" = 124 ] && problem "cargo test did not finish within $STEP_TIMEOUT s (a hanging test?)"
    count_cargo "$log"
    if [ "$rc" != 0 ]; then
        grep -q '^test result:' "$log" || failed=$((failed + 1)) # did not even build
        problem "cargo test (exit code $rc, log: ${log#"$ROOT"/})"
    fi
}

# ---- 4. lints -------------------------------------------------------------------------------
# rustfmt and clippy (warnings are errors) over every crate and target, each one test of the
# count: a lint that slips in fails the run like a test. Skipped, with a notice, on a toolchain
# without the component.
run_lints() {
    step "cargo fmt --check; cargo clippy --workspace --all-targets -D warnings"
    local log="$LOGDIR/lints.log" name
    : >"$log"
    for name in fmt clippy; do
        if ! cargo "$name" --version >/dev/null 2>&1; then
            echo "cargo $name is not installed: skipped"
            skipped=$((skipped + 1))
            continue
        fi
        local ok=0
        case $name in
        fmt) cargo fmt --all -- --check >>"$log" 2>&1 && ok=1 ;;
        clippy) cargo clippy -q --workspace --all-targets "${CARGO_PROFILE_FLAGS[@]}" -- -D warnings >>"$log" 2>&1 && ok=1 ;;
        esac
        if [ "$ok" = 1 ]; then
            passed=$((passed + 1))
            echo "cargo $name: clean"
        else
            failed=$((failed + 1))
            tail -n 40 "$log"
            problem "cargo $name (log: ${log#"$ROOT"/})"
        fi
    done
}

# ---- 5. Python tests ------------------------------------------------------------------------
run_pytest() {
    step "pytest tests/python"
    local xml="$LOGDIR/pytest.xml"
    rm -f "$xml"
    # The CLI tests run the binary cargo built above.
    QUADPAVE_BIN="$ROOT/target/$TARGET_SUBDIR/quadpave" timeout --kill-after=30 "$STEP_TIMEOUT" \
        "$VENV/bin/python" -m pytest tests/python -q -ra --junitxml="$xml"
    local rc=$?
    [ "$rc" = 124 ] && problem "pytest did not finish within $STEP_TIMEOUT s (a hanging test?)"
    if [ -f "$xml" ]; then
        local p f s
        read -r p f s < <("$VENV/bin/python" - "$xml" <<'EOF'
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
suites = [root] if root.tag == "testsuite" else list(root)
n = lambda k: sum(int(s.get(k, 0)) for s in suites)
fail = n("failures") + n("errors")
skip = n("skipped")
print(n("tests") - fail - skip, fail, skip)
EOF
        )
        passed=$((passed + p))
        failed=$((failed + f))
        skipped=$((skipped + s))
        echo "pytest: $p passed, $f failed, $s skipped"
    fi
    if [ "$rc" = 5 ]; then
        # "No tests collected": a failure only if there are test files to collect.
        if compgen -G "tests/python/test_*.py" >/dev/null; then
            problem "pytest collected no tests although tests/python has test files"
            failed=$((failed + 1))
        else
            echo "no Python tests yet"
        fi
    elif [ "$rc" != 0 ]; then
        [ -f "$xml" ] || failed=$((failed + 1))
        problem "pytest (exit code $rc)"
    fi
}

if setup_venv; then
    # A failed build step counts as a failed test, so the closing line agrees with the exit code.
    install_python_package || { problem "building/installing the Python package"; failed=$((failed + 1)); }
    t_rust=$SECONDS
    run_cargo_tests
    echo "(cargo test took $((SECONDS - t_rust)) s)"
    t_lint=$SECONDS
    run_lints
    echo "(lints took $((SECONDS - t_lint)) s)"
    # Make sure the CLI binary exists for the Python CLI tests even if a test target failed.
    cargo build -q -p quadpave-cli "${CARGO_PROFILE_FLAGS[@]}" ||
        { problem "building the quadpave CLI"; failed=$((failed + 1)); }
    t_py=$SECONDS
    run_pytest
    echo "(pytest took $((SECONDS - t_py)) s)"
else
    problem "setting up the Python environment in .venv"
    failed=$((failed + 1))
    run_cargo_tests
fi

printf '\n==> summary (%d s)\n' $((SECONDS - t_start))
for p in "${problems[@]}"; do
    echo "  - $p"
done
echo "total: $passed passed, $failed failed, $skipped skipped"
[ ${#problems[@]} = 0 ] && [ "$failed" = 0 ]
