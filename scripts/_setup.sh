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
echo "==> building the FMU binary (frictionlab fmu; docs/fmi.md) and putting it beside the installed package"
cargo build -p frictionlab-fmu --release --locked --quiet
FL_PACKAGE="$(python -c 'import frictionlab, pathlib; print(pathlib.Path(frictionlab.__file__).parent)')"
mkdir -p "$FL_PACKAGE/_fmu"
cp target/release/libfrictionlab_fmu.so "$FL_PACKAGE/_fmu/frictionlab_fmu.so"
