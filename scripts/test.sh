#!/usr/bin/env bash
# The whole test suite: Rust (cargo test, a no_std build of the core, the API docs) and Python (pytest).
# Usage: bash scripts/test.sh [extra pytest arguments]
source "$(dirname "${BASH_SOURCE[0]}")/_setup.sh"
echo "==> cargo test --workspace"
cargo test --workspace --locked
echo "==> cargo build -p frictionlab-core --no-default-features (the core builds without std)"
cargo build -p frictionlab-core --no-default-features --locked
echo "==> cargo doc (the API docs build without a warning: no broken links)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked
echo "==> cargo test --benches (each criterion benchmark once, as a smoke test; timings live in docs/benchmarks.md)"
cargo test -p frictionlab-sim --benches --locked
echo "==> pytest"
python -m pytest "$@"
