"""Where a controller's step spends its instructions on the emulated Cortex-M (a profile, not a test).

Used by ``bash scripts/cortex-m.sh profile``: it reads QEMU's execution log (``-d in_asm,exec,nochain``)
of the harness's firmware built with line tables, keeps the instructions executed inside the calls of the
controller's step (from the entry of the firmware's ``common::NAME`` to the return into ``run``), and
attributes each to its innermost inlined frictionlab source line with ``arm-none-eabi-addr2line -i``.

    python scripts/cortex_m_profile.py ELF EXEC.LOG --controller NAME [--lines N] [--by function|line|part]
"""

from __future__ import annotations

import argparse
import re
import subprocess
from collections import Counter
from pathlib import Path

from arm_callgraph import DOUBLE

_TB_START = re.compile(r"^0x([0-9a-f]+):")


def _tool(name: str) -> str:
    return f"arm-none-eabi-{name}"


def step_window(elf: str, controller: str) -> tuple[int, range]:
    """The address of the firmware's step function for `controller` (`common::adaptive_f32` for
    adaptive-f32), and the address range of `run` (or of `reset`, where `run` is inlined), its caller:
    a window ends on the return there."""
    nm = subprocess.run([_tool("nm"), "-S", elf], capture_output=True, text=True, check=True).stdout
    fn = controller.replace("-", "_")
    want = f"frictionlab_firmware6common{len(fn)}{fn}17h"
    start, run = [], []
    for w in (line.split() for line in nm.splitlines()):
        if len(w) == 4 and want in w[3]:
            start.append(int(w[0], 16))
        if len(w) == 4 and ("frictionlab_firmware3run17h" in w[3] or w[3] == "reset"):
            run.append(range(int(w[0], 16), int(w[0], 16) + int(w[1], 16)))
    if len(start) != 1 or len(run) != 1:
        raise SystemExit(f"cortex_m_profile: {elf}: expected one common::{fn} and one run or reset, found {len(start)} and "
                         f"{len(run)}")
    return start[0], run[0]


def executed(log: str, start: int, back: range) -> tuple[Counter, int, dict[int, list[int]]]:
    """Each instruction's executions inside the step windows, the number of windows, and the
    translation blocks (QEMU's basic blocks: first address -> the instructions' addresses)."""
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
                elif pc in back:
                    inside = False
                if inside:
                    for a in blocks.get(pc, [pc]):
                        counts[a] += 1
    return counts, windows, blocks


#: The adaptive law's parts, each from an anchor in the law's source (control/adaptive_gms/law.rs) to
#: the next, within the function it is in: an instruction belongs to the part of the statement of
#: `step_order` or `adapt` it was inlined into (the optimiser's innermost line is often not the
#: statement's). Outside them: the C entry point, the f32 sample and the maths calls.
LAW_PARTS = {
    "step_order": [
        ("fn step_order", "set-up (deferred laws, the last position)"),
        ("let pw", "the regressor: [1, w, ...] and its 4x4 turn into Γ's eigenbasis"),
        ("// errors (18)-(19)", "errors and the laws' gains"),
        ("// per block: the estimator", "estimator and friction estimate (blocks: re-stick, breakaway, forces)"),
        ("// control law (20)", "robust term and control law"),
        ("if !(u.abs() <= self.u_max)", "saturation check, hand-over to the laws"),
        ("witness += self.adapt::<NO, W>(s, &pending)", "adaptation laws, which of them lost"),
    ],
    "adapt": [
        ("fn adapt", "adaptation laws (30): stiffness and slip parameters, per block"),
        ("// projection onto the ball", "projection onto the slip parameters' ball"),
        ("// laws (29) and (31)", "adaptation laws (29), (31): mass and robust bound"),
    ],
}


def _law_ranges(root: Path) -> dict[str, list[tuple[int, str | None]]]:
    """Each part's first line in the law's source, and (None) the line after the function."""
    src = (root / "crates" / "frictionlab-core" / "src" / "control" / "adaptive_gms" / "law.rs").read_text()
    lines = src.splitlines()
    out: dict[str, list[tuple[int, str]]] = {}
    for fn, parts in LAW_PARTS.items():
        at, found = 0, []
        for anchor, name in parts:
            while at < len(lines) and anchor not in lines[at]:
                at += 1
            if at == len(lines):
                raise SystemExit(f"cortex_m_profile: law.rs has no {anchor!r} after the previous anchor")
            found.append((at + 1, name))
        # the function ends where the next one at its indentation begins
        end = at + 1
        while end < len(lines) and not re.match(r"^    (pub(\(\w+\))? )?fn |^    #\[|^    ///|^}", lines[end]):
            end += 1
        found.append((end + 1, None))
        out[fn] = found
    return out


def _part(frames: list[tuple[str, str]], ranges: dict[str, list[tuple[int, str]]]) -> str:
    for func, loc in frames:
        name = re.sub(r"<.*", "", func)
        if name in ranges and "law.rs:" in loc:
            m = re.search(r"law\.rs:(\d+)", loc)
            if m:
                line = int(m.group(1))
                # a line outside the function's own is the optimiser's (merged from elsewhere)
                part = None
                for first, label in ranges[name]:
                    if line >= first:
                        part = label
                if part and line >= ranges[name][0][0]:
                    return part
    locs = " ".join(loc for _, loc in frames)
    funcs = " ".join(f for f, _ in frames)
    if re.search(r"(^| )(step_order|adapt)<", funcs):
        return "the law, lines lost (the optimiser's line tables name no statement of it)"
    if "expf" in funcs or "tanh" in funcs:
        return "robust term and control law (tanh's expf)"
    if "frictionlab-ffi" in locs:
        return "the C entry point (pointer, tag and input checks, status, last force)"
    if "control/single.rs" in locs:
        return "the f32 sample, the dispatch on the order, the finiteness verdict"
    return ""


def _symbols(elf: str) -> list[tuple[int, int, str]]:
    """The ELF's functions: (address, size, name), by address."""
    nm = subprocess.run([_tool("nm"), "-S", "-C", elf], capture_output=True, text=True, check=True).stdout
    out = []
    for line in nm.splitlines():
        w = line.split(maxsplit=3)
        if len(w) == 4 and w[2] in "tTwW":
            out.append((int(w[0], 16) & ~1, int(w[1], 16), w[3]))
    return sorted(out)


def _outside(a: int, symbols: list[tuple[int, int, str]]) -> str:
    """What an instruction without a frictionlab line is: a compiler helper, or the harness."""
    for start, size, name in symbols:
        if start <= a < start + size:
            if DOUBLE.match(name) or name.startswith("compiler_builtins::float::"):
                return "software double precision (the compiler's helpers: conversions, arithmetic)"
            if "frictionlab_firmware" in name:
                return "the harness's call of the entry point"
            return f"other: {name[:60]}"
    return "other"


def _frames(elf: str, addrs: list[int]) -> dict[int, list[tuple[str, str]]]:
    """Each address's inlined frames, innermost first: (function, file:line)."""
    out = subprocess.run([_tool("addr2line"), "-f", "-i", "-C", "-a", "-e", elf],
                         input="\n".join(hex(a) for a in addrs) + "\n", capture_output=True, text=True,
                         check=True).stdout
    raw: dict[int, list[str]] = {}
    here = None
    for line in out.splitlines():
        if line.startswith("0x"):
            here = int(line, 16)
            raw[here] = []
        elif here is not None:
            raw[here].append(line)
    return {a: list(zip(e[0::2], e[1::2])) for a, e in raw.items()}


def _parts_by_block(addrs, frames, ranges, blocks) -> dict[int, str]:
    """Each instruction's part; one whose line tables name no statement of the law (the optimiser
    moved or merged it) takes the part most of its basic block's instructions have."""
    own = {a: _part(frames.get(a, []), ranges) for a in addrs}
    law = {label for parts in ranges.values() for _, label in parts if label}
    for block in blocks.values():
        named = Counter(own[a] for a in block if a in own and own[a] in law)
        if named:
            majority = named.most_common(1)[0][0]
            for a in block:
                if a in own and own[a] not in law and own[a].startswith(("the law, lines lost", "the f32")):
                    own[a] = majority
    return own


def attribute(elf: str, counts: Counter, by: str, root: Path, blocks: dict[int, list[int]]) -> Counter:
    addrs = sorted(counts)
    frames = _frames(elf, addrs)
    totals: Counter = Counter()
    if by == "part":
        symbols = _symbols(elf)
        for a, part in _parts_by_block(addrs, frames, _law_ranges(root), blocks).items():
            totals[part or _outside(a, symbols)] += counts[a]
        return totals
    for a in addrs:
        e = frames.get(a, [])
        key = "(no frictionlab line)"
        for func, loc in e:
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
    ap.add_argument("--controller", required=True, help="the controller the log ran (adaptive-f32, pid, ...)")
    ap.add_argument("--lines", type=int, default=30, help="how many rows to print (default 30)")
    ap.add_argument("--by", choices=["function", "line", "part"], default="function",
                    help="part: the adaptive law's parts (LAW_PARTS)")
    a = ap.parse_args()
    start, back = step_window(a.elf, a.controller)
    counts, windows, blocks = executed(a.log, start, back)
    if windows == 0:
        raise SystemExit("cortex_m_profile: the log holds no step")
    totals = attribute(a.elf, counts, a.by, Path(__file__).resolve().parents[1], blocks)
    total = sum(totals.values())
    print(f"{windows} steps, {total / windows:.1f} instructions a step")
    for key, n in totals.most_common(a.lines):
        print(f"{n / windows:8.1f}  {100 * n / total:5.1f}%  {key}")


if __name__ == "__main__":
    main()
