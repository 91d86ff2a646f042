"""The single-precision path on the drive's processor: no double-precision arithmetic reachable from
an f32 step of the C ABI's thumbv7em build (the Cortex-M4F has a single-precision FPU only, so a
double becomes a call into the compiler's software helpers), read from the disassembly, with the
double interface's steps as the check that it can fail."""
import os
import re
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TARGET = "thumbv7em-none-eabihf"


def _objdump():
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True).stdout.strip()
    for candidate in (Path(sysroot) / "lib" / "rustlib" / "x86_64-unknown-linux-gnu" / "bin" / "llvm-objdump",
                      shutil.which("llvm-objdump"), shutil.which("arm-none-eabi-objdump")):
        if candidate and Path(candidate).is_file():
            return str(candidate)
    return None


def _needs_tools():
    if shutil.which("rustup") is None or shutil.which("cargo") is None:
        return "needs rustup and cargo"
    installed = subprocess.run(["rustup", "target", "list", "--installed"], capture_output=True, text=True).stdout
    if TARGET not in installed.split():
        return f"needs the {TARGET} target (rustup target add {TARGET})"
    if _objdump() is None:
        return "needs an objdump for ARM (rustup component add llvm-tools, or binutils-arm-none-eabi)"
    return None


MISSING = _needs_tools()
pytestmark = pytest.mark.skipif(MISSING is not None and os.environ.get("CI") != "true", reason=str(MISSING))

#: The compiler's double-precision helpers (software double on an FPU without it), and the
#: conversions between float and double.
DOUBLE = re.compile(r"^(__aeabi_(d[a-z0-9]+|f2d|i2d|ui2d|l2d|ul2d)|__(add|sub|mul|div|neg)df3|__extendsfdf2|"
                    r"__truncdfsf2|__fix(uns)?df[sd]i|__float(un)?(s|d|t)idf|__(eq|ne|lt|le|gt|ge|unord)df2)$")
#: The single-precision steps of the C ABI.
F32_STEPS = [f"fl_{k}_sp_step{c}" for k in ("pid", "dob", "feedforward", "adaptive_gms") for c in ("", "_checked")]


@pytest.fixture(scope="module")
def call_graph():
    """Function -> the functions it calls or takes the address of, from the release thumbv7em build's
    relocations (each function its own section)."""
    assert MISSING is None, MISSING
    subprocess.run(["cargo", "build", "-p", "frictionlab-ffi", "--release", "--target", TARGET, "--locked", "--quiet"],
                   cwd=ROOT, check=True, timeout=1800)
    lib = ROOT / "target" / TARGET / "release" / "libfrictionlab_ffi.a"
    text = subprocess.run([_objdump(), "-dr", "--no-show-raw-insn", str(lib)], capture_output=True, text=True,
                          check=True).stdout
    graph, current = defaultdict(set), None
    head = re.compile(r"^[0-9a-f]+ <(.+)>:$")
    reloc = re.compile(r"^\s+[0-9a-f]+:\s+R_ARM_\w+\s+(\S+?)(?:[+-]0x[0-9a-f]+)?$")
    for line in text.splitlines():
        m = head.match(line)
        if m:
            current = m.group(1)
            graph.setdefault(current, set())
            continue
        m = reloc.match(line)
        if m and current is not None:
            graph[current].add(m.group(1))
    return graph


def reachable(graph, root):
    seen, todo = set(), [root]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo.extend(graph.get(f, ()))
    return seen


def doubles_reached(graph, root):
    return sorted(f for f in reachable(graph, root) if DOUBLE.match(f))


@pytest.mark.parametrize("step", F32_STEPS)
def test_no_double_precision_is_reachable_from_an_f32_step(call_graph, step):
    assert step in call_graph, f"{step} is not in the build"
    assert len(reachable(call_graph, step)) > 1  # it calls something: the graph is read
    assert doubles_reached(call_graph, step) == []


def test_the_check_finds_the_double_interfaces_doubles(call_graph):
    """The negative check: the double interface's steps (the same laws in f64, and the f32 law behind
    a double interface) reach the helpers, so an f32 step that did would be caught."""
    for step in ("fl_pid_step_checked", "fl_dob_step_checked", "fl_adaptive_gms_step_checked",
                 "fl_adaptive_gms_f32_step_checked"):
        found = doubles_reached(call_graph, step)
        assert any(f.startswith("__aeabi_d") for f in found), (step, found)
    # the f32 law behind the double interface converts its inputs and output: f2d and d2f
    assert {"__aeabi_f2d", "__aeabi_d2f"} <= set(doubles_reached(call_graph, "fl_adaptive_gms_f32_step_checked"))
