"""The house's room rule: no source file over 600 lines, inline `#[cfg(test)]` modules not counted.

    python scripts/file_sizes.py        # lists every file over the limit; exit status 1 if any
"""
import re
import subprocess
import sys
from pathlib import Path

LIMIT = 600
ROOT = Path(__file__).resolve().parent.parent


def counted_lines(path: Path) -> int:
    lines = path.read_text().splitlines()
    if path.suffix != ".rs":
        return len(lines)
    n, skip_depth, i = 0, None, 0
    while i < len(lines):
        line = lines[i]
        if skip_depth is None and line.strip() == "#[cfg(test)]" and i + 1 < len(lines) \
                and re.match(r"\s*(pub\s+)?mod\s+\w+\s*\{", lines[i + 1]):
            depth = 0
            i += 1
            while i < len(lines):
                depth += lines[i].count("{") - lines[i].count("}")
                i += 1
                if depth <= 0:
                    break
            continue
        n += 1
        i += 1
    return n


def main() -> int:
    files = subprocess.run(["git", "ls-files", "*.rs", "*.py"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    over = [(counted_lines(ROOT / f), f) for f in files if (ROOT / f).exists()]
    over = sorted((n, f) for n, f in over if n > LIMIT)
    for n, f in over:
        print(f"{f}: {n} lines (limit {LIMIT})")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
