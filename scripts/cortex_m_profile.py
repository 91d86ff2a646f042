"""Where a controller's step spends its instructions on the emulated Cortex-M (a profile, not a test).

Used by ``bash scripts/cortex-m.sh profile``: it reads QEMU's execution log (``-d in_asm,exec,nochain``)
of the harness's firmware built with line tables, keeps the instructions executed inside the
firmware's ``common::step`` calls (from its entry to the return after its one call site), and
attributes each to its innermost inlined frictionlab source line with ``arm-none-eabi-addr2line -i``.

    python scripts/cortex_m_profile.py ELF EXEC.LOG [--lines N] [--by function|line]
"""

from __future__ import annotations

import argparse
import re
import subprocess
from collections import Counter

_TB_START = re.compile(r"^0x([0-9a-f]+):")


def _tool(name: str) -> str:
    return f"arm-none-eabi-{name}"


def step_window(elf: str) -> tuple[int, int]:
    """The step function's address and the return address of its call site."""
    nm = subprocess.run([_tool("nm"), elf], capture_output=True, text=True, check=True).stdout
    step = [int(w[0], 16) for w in (line.split() for line in nm.splitlines())
            if len(w) == 3 and "frictionlab_firmware6common4step" in w[2]]
    if len(step) != 1:
        raise SystemExit(f"cortex_m_profile: {elf}: expected one common::step, found {len(step)}")
    dump = subprocess.run([_tool("objdump"), "-d", "--no-show-raw-insn", elf],
                          capture_output=True, text=True, check=True).stdout
    calls = [int(m.group(1), 16) for m in re.finditer(rf"^\s+([0-9a-f]+):\s+bl\s+{step[0]:x} <", dump, re.M)]
    if len(calls) != 1:
        raise SystemExit(f"cortex_m_profile: {elf}: expected one call of common::step, found {len(calls)}")
    return step[0], calls[0] + 4


def executed(log: str, start: int, back: int) -> tuple[Counter, int]:
    """Each instruction's executions inside the step windows, and the number of windows."""
    blocks: dict[int, list[int]] = {}
    counts: Counter = Counter()
    cur: list[int] | None = None
    inside, windows = False, 0
    with open(log) as fh:
        for line in fh:
            if line.startswith("IN:"):
                cur = []
                continue
            if cur is not None:
                m = _TB_START.match(line)
                if m:
                    cur.append(int(m.group(1), 16))
                    continue
                if cur:
                    blocks[cur[0]] = cur
                cur = None
            if line.startswith("Trace"):
                pc = int(line.split("[")[1].split("/")[1], 16)
                if pc == start:
                    inside, windows = True, windows + 1
                elif pc == back:
                    inside = False
                if inside:
                    for a in blocks.get(pc, [pc]):
                        counts[a] += 1
    return counts, windows


def attribute(elf: str, counts: Counter, by: str) -> Counter:
    addrs = sorted(counts)
    out = subprocess.run([_tool("addr2line"), "-f", "-i", "-C", "-a", "-e", elf],
                         input="\n".join(hex(a) for a in addrs) + "\n", capture_output=True, text=True,
                         check=True).stdout
    frames: dict[int, list[str]] = {}
    here = None
    for line in out.splitlines():
        if line.startswith("0x"):
            here = int(line, 16)
            frames[here] = []
        elif here is not None:
            frames[here].append(line)
    totals: Counter = Counter()
    for a in addrs:
        e = frames.get(a, [])
        key = "(no frictionlab line)"
        for func, loc in zip(e[0::2], e[1::2]):
            if "frictionlab" in loc or "libm" in loc:
                where = loc.split("/")[-1].split(" (discriminator")[0]
                func = re.sub(r"<.*?>", "", func)
                key = f"{func[-60:]} @ {re.sub(r':[0-9?]+$', '', where)}" if by == "function" else where
                break
        totals[key] += counts[a]
    return totals


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("elf")
    ap.add_argument("log")
    ap.add_argument("--lines", type=int, default=30, help="how many rows to print (default 30)")
    ap.add_argument("--by", choices=["function", "line"], default="function")
    a = ap.parse_args()
    start, back = step_window(a.elf)
    counts, windows = executed(a.log, start, back)
    if windows == 0:
        raise SystemExit("cortex_m_profile: the log holds no step")
    totals = attribute(a.elf, counts, a.by)
    total = sum(totals.values())
    print(f"{windows} steps, {total / windows:.1f} instructions a step")
    for key, n in totals.most_common(a.lines):
        print(f"{n / windows:8.1f}  {100 * n / total:5.1f}%  {key}")


if __name__ == "__main__":
    main()
