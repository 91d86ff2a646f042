# Sourced by the other scripts: a virtual environment in .venv with frictionlab built and installed.
# Needs only python3 (>= 3.9) and a Rust toolchain (cargo); everything else comes from PyPI and crates.io.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    echo "==> creating .venv with $($PYTHON --version)"
    "$PYTHON" -m venv .venv
fi
# shellcheck disable=SC1091
. .venv/bin/activate
export PIP_DISABLE_PIP_VERSION_CHECK=1
echo "==> building and installing frictionlab (Rust core via maturin; first build takes a few minutes)"
python -m pip install --quiet ".[test]"
