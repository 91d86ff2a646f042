"""frictionlab's build backend: maturin's PEP 517 hooks, with the FMU binary built first.

A wheel carries two native libraries: the Python extension (``frictionlab/_core``, which maturin
builds) and the FMU binary (``frictionlab/_fmu/frictionlab_fmu.so``, the crate ``frictionlab-fmu``:
the FMI 2.0 functions that ``frictionlab fmu`` puts into every FMU it writes). The FMU binary cannot
be the extension itself: an FMU is loaded by Simulink, OpenModelica or Dymola, which have no Python
for the extension's Python symbols to resolve against. So before maturin builds the wheel, this
hook builds that second library with cargo, in the same target folder and profile as the extension
(the two share every compiled dependency, so it costs the FMU crate's own build: about 10 s), and
puts it into the package, where maturin's wheel picks it up (``[tool.maturin] include``). The sdist
carries this folder, so a wheel built from it does the same.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from maturin import (  # noqa: F401  (the hooks this backend hands on unchanged)
    build_sdist,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_wheel,
)
import maturin

ROOT = Path(__file__).resolve().parents[1]
FMU_CRATE = "frictionlab-fmu"
FMU_LIBRARY = {"linux": "libfrictionlab_fmu.so"}
FMU_IN_PACKAGE = ROOT / "python" / "frictionlab" / "_fmu" / "frictionlab_fmu.so"


def _profile() -> str:
    """The cargo profile of the extension's build: ``[tool.maturin] profile`` in pyproject.toml."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f).get("tool", {}).get("maturin", {}).get("profile", "release")


def build_fmu_binary() -> Path:
    """Builds the FMU binary with cargo and copies it into the package; returns where it went."""
    platform = "linux" if sys.platform.startswith("linux") else sys.platform
    if platform not in FMU_LIBRARY:
        raise RuntimeError(f"frictionlab's FMU binary is built for Linux only (linux64 FMUs), not {sys.platform!r}")
    profile = _profile()
    cargo = os.environ.get("CARGO", "cargo")
    # cargo's own output on stderr, as maturin's: pip shows it with -v
    subprocess.run([cargo, "build", "-p", FMU_CRATE, "--profile", profile], cwd=ROOT, check=True,
                   stdout=sys.stderr)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    built = target / ("debug" if profile == "dev" else profile) / FMU_LIBRARY[platform]
    FMU_IN_PACKAGE.parent.mkdir(exist_ok=True)
    shutil.copyfile(built, FMU_IN_PACKAGE)
    return FMU_IN_PACKAGE


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    build_fmu_binary()
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    build_fmu_binary()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)
