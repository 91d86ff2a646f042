"""The extension's size and where its code goes: the largest symbol families (a generic function's
instances counted together), from `nm -S -C`. docs/benchmarks.md, "The first build".

Usage: python benchmarks/binary_size.py [LIBRARY.so] [--top N]
(default: the installed frictionlab's compiled core)
"""
from __future__ import annotations

import argparse
import collections
import pathlib
import re
import subprocess


def families(path: pathlib.Path) -> tuple[int, dict[str, tuple[int, int]]]:
    """The code's total size and, per symbol family (its name without generic arguments), the
    number of instances and their bytes."""
    out = subprocess.run(["nm", "-S", "-C", "--defined-only", str(path)], capture_output=True, text=True, check=True)
    sizes: dict[str, list[int]] = collections.defaultdict(list)
    total = 0
    for line in out.stdout.splitlines():
        parts = line.split(" ", 3)
        if len(parts) < 4 or parts[2] not in "tTwW":
            continue
        size = int(parts[1], 16)
        total += size
        name = parts[3]
        # drop generic arguments (nested <...>) and the hash suffix: one family per generic function
        prev = None
        while prev != name:
            prev, name = name, re.sub(r"<[^<>]*>", "", name)
        name = re.sub(r"::h[0-9a-f]{16}$", "", name)
        sizes[name].append(size)
    return total, {k: (len(v), sum(v)) for k, v in sizes.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("library", nargs="?")
    ap.add_argument("--top", type=int, default=12)
    a = ap.parse_args()
    if a.library:
        path = pathlib.Path(a.library)
    else:
        import frictionlab._core as core

        path = pathlib.Path(core.__file__)
    total, fam = families(path)
    print(f"{path.name}: {path.stat().st_size / 1e6:.1f} MB on disk, {total / 1e6:.1f} MB of code in symbols")
    for name, (n, size) in sorted(fam.items(), key=lambda kv: -kv[1][1])[: a.top]:
        print(f"  {size / 1e6:6.2f} MB  {n:4d} x  {name[:110]}")


if __name__ == "__main__":
    main()
