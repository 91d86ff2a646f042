"""The call graph of an ARM static library, read from its relocations (each function its own section
there): which functions a step can reach. Shared by tests/test_cortex_m.py (no double precision
reachable from a single-precision step) and scripts/cortex-m.sh budget (the flash a step needs)."""

from __future__ import annotations

import re
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

#: The compiler's double-precision helpers (software double on an FPU without it), and the
#: conversions between float and double.
DOUBLE = re.compile(r"^(__aeabi_(d[a-z0-9]+|f2d|i2d|ui2d|l2d|ul2d)|__(add|sub|mul|div|neg)df3|__extendsfdf2|"
                    r"__truncdfsf2|__fix(uns)?df[sd]i|__float(un)?(s|d|t)idf|__(eq|ne|lt|le|gt|ge|unord)df2)$")

_HEAD = re.compile(r"^[0-9a-f]+ <(.+)>:$")
_RELOC = re.compile(r"^\s+[0-9a-f]+:\s+R_ARM_\w+\s+(\S+?)(?:[+-]0x[0-9a-f]+)?$")


def llvm_tool(name: str) -> str | None:
    """rustup's llvm-tools binary `name` (llvm-objdump, llvm-nm), or one on the PATH."""
    try:
        sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True).stdout.strip()
    except OSError:
        sysroot = ""
    candidates = [Path(sysroot) / "lib" / "rustlib" / "x86_64-unknown-linux-gnu" / "bin" / name] if sysroot else []
    candidates += [shutil.which(name), shutil.which(name.replace("llvm-", "arm-none-eabi-"))]
    for c in candidates:
        if c and Path(c).is_file():
            return str(c)
    return None


def call_graph(lib: str | Path, objdump: str) -> dict[str, set[str]]:
    """Function -> the functions it calls or takes the address of."""
    text = subprocess.run([objdump, "-dr", "--no-show-raw-insn", str(lib)], capture_output=True, text=True,
                          check=True).stdout
    graph: dict[str, set[str]] = defaultdict(set)
    current = None
    for line in text.splitlines():
        m = _HEAD.match(line)
        if m:
            current = m.group(1)
            graph.setdefault(current, set())
            continue
        m = _RELOC.match(line)
        if m and current is not None:
            graph[current].add(m.group(1))
    return graph


def reachable(graph: dict[str, set[str]], root: str) -> set[str]:
    seen, todo = set(), [root]
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo.extend(graph.get(f, ()))
    return seen


def doubles_reached(graph: dict[str, set[str]], root: str) -> list[str]:
    """The double-precision helpers `root` can reach."""
    return sorted(f for f in reachable(graph, root) if DOUBLE.match(f))


def sizes(lib: str | Path, nm: str) -> dict[str, int]:
    """Each defined function's size in bytes (the largest where a name is defined more than once)."""
    out: dict[str, int] = {}
    text = subprocess.run([nm, "-S", "--defined-only", str(lib)], capture_output=True, text=True).stdout
    for line in text.splitlines():
        w = line.split()
        if len(w) == 4:
            out[w[3]] = max(out.get(w[3], 0), int(w[1], 16))
    return out
