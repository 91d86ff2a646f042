"""The house's rules that a change could break without a test failing elsewhere."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_no_source_file_is_over_600_lines():
    # inline #[cfg(test)] modules not counted (scripts/file_sizes.py)
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "file_sizes.py")], capture_output=True, text=True,
                       cwd=ROOT)
    assert p.returncode == 0, p.stdout + p.stderr


def test_no_import_runs_in_a_circle():
    # the Python package's subpackages and modules, and each crate's top-level modules (scripts/import_graph.py)
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "import_graph.py")], capture_output=True, text=True,
                       cwd=ROOT)
    assert p.returncode == 0, "\n".join(line for line in p.stdout.splitlines() if "CIRCLE" in line) + p.stderr
