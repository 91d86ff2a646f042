"""Two builds of frictionlab side by side: `compare.py --quick` run in each one's Python, in turn,
`--runs` times, and the median of each frictionlab row with the ratio B / A (docs/benchmarks.md).

Usage: python benchmarks/ab.py PYTHON_A PYTHON_B [--runs 5] [--json OUT]
(each PYTHON a virtual environment's interpreter with a build of frictionlab installed)
"""
from __future__ import annotations

import argparse
import json
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent


def rows(report: dict) -> dict[str, float]:
    """The rows that depend on frictionlab's build, ns per (plant) step, by name."""
    out = {f"open loop {r['setting']}": r["ns_per_step"] for r in report["results"] if r["name"] == "frictionlab"}
    for t in report["targets"]:
        if t["target"].startswith("closed loop (GMS-4 + adaptive) <= 60 ns"):
            out["closed loop adaptive, dt = 1e-5"] = float(re.match(r"([\d.]+) ns", t["measured"]).group(1))
    for i in report["information"]:
        out[i["what"].split(":")[0]] = i["ns_per_plant_step"]
    return out


def run(python: str, out: pathlib.Path) -> dict[str, float]:
    subprocess.run([python, str(HERE / "compare.py"), "--quick", "--json", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    return rows(json.loads(out.read_text()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--json")
    args = ap.parse_args()
    got: dict[str, list[dict[str, float]]] = {"a": [], "b": []}
    with tempfile.TemporaryDirectory() as d:
        for k in range(args.runs):
            for side, py in (("a", args.a), ("b", args.b)):
                got[side].append(run(py, pathlib.Path(d) / f"{side}{k}.json"))
                print(f"run {k + 1}/{args.runs} {side} done", file=sys.stderr)
    names = list(got["a"][0])
    table = {}
    print(f"{'row':<62} {'A [ns]':>9} {'B [ns]':>9} {'B/A':>7}")
    for n in names:
        a = statistics.median(r[n] for r in got["a"])
        b = statistics.median(r[n] for r in got["b"])
        table[n] = {"a_ns": a, "b_ns": b, "ratio": b / a}
        print(f"{n:<62} {a:9.1f} {b:9.1f} {b / a:7.3f}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps({"runs": args.runs, "rows": table, "raw": got}, indent=1))


if __name__ == "__main__":
    main()
