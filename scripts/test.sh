#!/usr/bin/env bash
# The whole test suite: Rust (cargo test, a no_std build of the core, the bare-metal build, the API docs)
# and Python (pytest, which also builds and runs the C examples against the C ABI).
# Usage: bash scripts/test.sh [extra pytest arguments]
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# The Rust tests' build (every target but the binding's, which pytest tests; its own target folder and
# log) runs beside the set-up below, whose wheel build leaves a core idle in its link-time
# optimisation and whose pip installs wait on the disk (docs/benchmarks.md, "The test command").
RUST_TESTS="$HERE/../target/tests"
mkdir -p "$RUST_TESTS"
RUST_TEST_ARGS=(--workspace --exclude frictionlab-py --locked --target-dir "$RUST_TESTS")
# the phases' times, printed at the end (where CI's minutes go: docs/benchmarks.md, "The test command")
START=$SECONDS
PHASES=()
phase_done() { PHASES+=("$1 $((SECONDS - ${2:-$START})) s"); }
(cd "$HERE/.." && cargo test "${RUST_TEST_ARGS[@]}" --all-targets --no-run >"$RUST_TESTS/build.log" 2>&1 \
    && echo "$SECONDS" >"$RUST_TESTS/build.done") &
RUST_BUILD=$!
trap 'kill "$RUST_BUILD" 2>/dev/null || true' EXIT
source "$HERE/_setup.sh"
phase_done "set-up (venv, wheel, install) ended at"
# The bare-metal target the drive build is checked on (docs/embedded.md); rustup adds it when missing.
BARE_METAL_TARGET=thumbv7em-none-eabihf
if command -v rustup >/dev/null 2>&1 && ! rustup target list --installed | grep -qx "$BARE_METAL_TARGET"; then
    echo "==> rustup target add $BARE_METAL_TARGET (the drive build)"
    rustup target add "$BARE_METAL_TARGET" || echo "==> could not add $BARE_METAL_TARGET; the bare-metal build will be skipped (README)"
fi
if command -v rustup >/dev/null 2>&1 && ! rustup component list --installed 2>/dev/null | grep -q "^llvm-tools"; then
    echo "==> rustup component add llvm-tools (llvm-objdump: the single-precision steps' disassembly check)"
    rustup component add llvm-tools || echo "==> could not add llvm-tools; tests/test_cortex_m.py will be skipped (README)"
fi
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    # the emulated Cortex-M4F/M7 of tests/test_cortex_m.py (docs/embedded.md)
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "==> apt-get install qemu-system-arm (the emulated Cortex-M of tests/test_cortex_m.py)"
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm >/dev/null) \
            || echo "==> could not install qemu-system-arm"
    fi
    if ! command -v qemu-system-arm >/dev/null 2>&1; then
        if [ "${CI:-}" = "true" ]; then
            echo "qemu-system-arm is missing and could not be installed (Debian: apt-get install qemu-system-arm)" >&2
            exit 1
        fi
        echo "    skipped: the emulated Cortex-M tests need qemu-system-arm (Debian: apt-get install qemu-system-arm)"
    fi
fi
# every target of every crate but the binding in one build (the criterion benchmarks run once each, as a smoke test;
# their timings live in docs/benchmarks.md): a second cargo call with another package set would
# unify features differently and build the dependencies again (90 s)
echo "==> cargo test (every target but the binding's), then the doc tests"
if ! wait "$RUST_BUILD"; then
    cat "$RUST_TESTS/build.log"
    echo "the Rust tests did not build (above; target/tests/build.log)" >&2
    exit 1
fi
PHASES+=("the Rust tests' build (beside the set-up) ended at $(( $(cat "$RUST_TESTS/build.done") - START )) s")
T=$SECONDS
cargo test "${RUST_TEST_ARGS[@]}" --all-targets
cargo test "${RUST_TEST_ARGS[@]}" --doc
phase_done "cargo test" "$T"
T=$SECONDS
echo "==> cargo build -p frictionlab-core --no-default-features (the core builds without std)"
cargo build -p frictionlab-core --no-default-features --locked
echo "==> cargo build --target $BARE_METAL_TARGET (the core and the C ABI build for a Cortex-M4F/M7 drive)"
if command -v rustup >/dev/null 2>&1 && rustup target list --installed | grep -qx "$BARE_METAL_TARGET"; then
    cargo build -p frictionlab-core -p frictionlab-ffi --release --target "$BARE_METAL_TARGET" --locked
elif [ "${CI:-}" = "true" ]; then
    echo "the target $BARE_METAL_TARGET is missing and could not be added" >&2
    exit 1
else
    echo "    skipped: the target $BARE_METAL_TARGET is not installed (rustup target add $BARE_METAL_TARGET)"
fi
phase_done "the no-std and bare-metal builds" "$T"
echo "==> cargo doc (the API docs build without a warning: no broken links)"
T=$SECONDS
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked
phase_done "cargo doc" "$T"
echo "==> pytest (one worker per core, each test file on one worker: its fixtures run once)"
T=$SECONDS
python -m pytest -n auto --dist loadfile "$@"
phase_done "pytest" "$T"
phase_done "in all"
echo "==> where the time went: ${PHASES[*]/%/;}"
