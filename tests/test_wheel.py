"""The wheel the set-up built (scripts/_setup.sh: target/wheels/) carries the FMU binary beside the
extension: installed alone into a fresh virtual environment, with no index and no build, it makes an
FMU that FMPy validates (issue 37, item 6)."""
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WHEELS = sorted((ROOT / "target" / "wheels").glob("frictionlab-*.whl"))


@pytest.fixture(scope="module")
def wheel():
    if len(WHEELS) != 1:
        if os.environ.get("CI") == "true":
            pytest.fail(f"expected the one wheel the set-up builds in target/wheels/, found {len(WHEELS)}")
        pytest.skip(f"no single wheel in target/wheels/ ({len(WHEELS)} found): run scripts/_setup.sh")
    return WHEELS[0]


def test_the_wheel_holds_the_extension_and_the_fmu_binary(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "frictionlab/_fmu/frictionlab_fmu.so" in names, names
    assert any(n.startswith("frictionlab/_core") and n.endswith(".so") for n in names), names


def test_the_installed_wheel_makes_an_fmu_fmpy_validates(wheel, tmp_path):
    pytest.importorskip("fmpy")
    env_dir = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True, timeout=120)
    python = env_dir / "bin" / "python"
    # the wheel alone, from the file: no index, no dependency resolution, no build
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--no-index", "--no-deps", str(wheel)],
                   check=True, timeout=300)
    # its dependencies (numpy, scipy, fmpy, ...) from this environment, after the new one's own packages
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    (Path(site) / "outer.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items() if k != "FRICTIONLAB_FMU_BINARY"}
    where = subprocess.run([str(python), "-c", "import frictionlab.io.fmu as f; print(f.fmu_binary())"],
                           check=True, capture_output=True, text=True, env=env, cwd=tmp_path).stdout.strip()
    assert Path(where).is_relative_to(env_dir), f"the FMU binary came from {where}, not the installed wheel"
    fmu = tmp_path / "plant.fmu"
    subprocess.run([str(env_dir / "bin" / "frictionlab"), "fmu", "--kind", "plant", "--out", str(fmu)],
                   check=True, env=env, cwd=tmp_path, timeout=120)
    check = subprocess.run([str(python), "-c", f"from fmpy.validation import validate_fmu; "
                            f"print(validate_fmu({str(fmu)!r}))"], check=True, capture_output=True, text=True,
                           env=env, cwd=tmp_path)
    assert check.stdout.strip() == "[]", check.stdout
