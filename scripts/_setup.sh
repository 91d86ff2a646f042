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
echo "==> building frictionlab's wheel into target/wheels/ (the Rust core via maturin, the FMU binary beside it; about 2 minutes the first time)"
rm -f target/wheels/frictionlab-*.whl
python -m pip wheel --quiet --no-deps --wheel-dir target/wheels .
WHEEL="$(ls target/wheels/frictionlab-*.whl)"
echo "==> installing it, with what it and the tests need"
# the same version number as any earlier build: reinstalled, its dependencies left as they are
python -m pip install --quiet --force-reinstall --no-deps "$WHEEL"
python -m pip install --quiet "$WHEEL[test]"
