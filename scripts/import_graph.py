"""The import graph of the house, from the code: what each room imports, and whether any import runs
in a circle or upwards (docs/architecture.md).

* Python (`python/frictionlab/`): one node per subpackage or top-level module; an edge for every
  import of another node, at module level or inside a function (marked `local`), relative or
  absolute. The compiled core (`_core`) is a leaf.
* Rust (`crates/*/src/`): one node per top-level module of a crate (`stribeck`, `friction`, ...); an
  edge for every path that names another (`use crate::friction::…`, `crate::stribeck::…` in code).
  The crate root (`lib.rs`) declares every module, so an item defined there and used by a module is
  an edge to `(root)`, and a circle.

The Python rooms stand on floors (:data:`LAYERS`, lowest first): a room imports only rooms on lower
floors (an import upwards is reported as one, and fails the check as a circle does), and never a private
name (``_x``) of another room. The compiled core's names are the core's (``from ._core import X``).

    python scripts/import_graph.py [--python | --rust]   # exit status 1 on a circle, an upward or a private import
"""
from __future__ import annotations

import argparse
import ast
import re
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "python" / "frictionlab"


#: The Python package's floors, lowest first: a room imports only from the floors below its own.
LAYERS = (
    ("_core",), ("_errors",), ("_convert",),
    ("models",), ("io",), ("simulate",), ("identify",), ("control",), ("drive",), ("actuators",), ("emps",), ("experiments",), ("studies",),
    ("paper",), ("cli",), ("(package)",),
)
FLOOR = {room: i for i, rooms in enumerate(LAYERS) for room in rooms}


def _py_node(module: str) -> str:
    """A module's node: its subpackage (``frictionlab.cli.track`` -> ``cli``) or its own name."""
    parts = module.split(".")[1:]
    if not parts:
        return "(package)"
    return parts[0]


PRIVATE: list[str] = []  # "file: name from room", filled by python_graph


def python_graph() -> dict[str, dict[str, set[str]]]:
    """node -> imported node -> {"top", "local"}: where the imports stand."""
    graph: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    PRIVATE.clear()
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        module = ".".join(parts)
        package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        tree = ast.parse(path.read_text(), str(path))
        here = _py_node(module)
        local_nodes = set()
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                local_nodes.update(id(n) for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom)))
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - node.level + 1]
                    stem = ".".join(base + ([node.module] if node.module else []))
                else:
                    stem = node.module or ""
                targets = [stem] if node.module else [f"{stem}.{a.name}" for a in node.names]
            for t in targets:
                if t == "frictionlab" or t.startswith("frictionlab."):
                    there = _py_node(t)
                    if there != here:
                        graph[here][there].add("local" if id(node) in local_nodes else "top")
                        if isinstance(node, ast.ImportFrom) and node.module and there != "_core":
                            PRIVATE.extend(f"{path.relative_to(PACKAGE)}: {a.name} from {there}" for a in node.names
                                           if a.name.startswith("_") and not a.name.startswith("__"))
        graph.setdefault(here, defaultdict(set))
    return graph


RUST_PATH = re.compile(r"\b(crate|super)::([A-Za-z_][A-Za-z0-9_]*|\*)")
RUST_GROUP = re.compile(r"\b(crate|super)::\{([^{}]*(?:\{[^{}]*\}[^{}]*)*)\}")


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def rust_graphs() -> dict[str, dict[str, dict[str, set[str]]]]:
    """crate -> node -> imported node -> {file names}."""
    out = {}
    for src in sorted(ROOT.glob("crates/*/src")):
        crate = src.parent.name
        modules = {p.stem if p.name != "mod.rs" else p.parent.name
                   for p in list(src.glob("*.rs")) + list(src.glob("*/mod.rs")) if p.name != "lib.rs"}
        graph: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
        root_items = set()
        lib = src / "lib.rs"
        if lib.exists():
            code = _strip_comments(lib.read_text())
            root_items = set(re.findall(r"\b(?:fn|struct|enum|trait|type|const|static)\s+([A-Za-z_][A-Za-z0-9_]*)", code))
        for path in sorted(src.rglob("*.rs")):
            rel = path.relative_to(src)
            here = "(root)" if rel.name == "lib.rs" else rel.parts[0].removesuffix(".rs")
            graph.setdefault(here, defaultdict(set))
            code = _strip_comments(path.read_text())
            code = code.split("#[cfg(test)]")[0]
            names = RUST_PATH.findall(code)
            for kind, group in RUST_GROUP.findall(code):
                names += [(kind, item.strip().split("::")[0].split(" ")[0]) for item in
                          re.sub(r"\{[^{}]*\}", "", group).split(",") if item.strip()]
            for kind, name in names:
                if kind == "super" and len(rel.parts) > 1:
                    continue  # a sibling inside its own module
                there = name if name in modules else ("(root)" if name in root_items or name == "*" else None)
                if there and there != here:
                    graph[here][there].add(str(rel))
            if here != "(root)":
                continue
            for m in re.findall(r"^\s*(?:pub(?:\([a-z]+\))?\s+)?mod\s+([a-z_0-9]+)\s*;", code, flags=re.M):
                graph[here][m].add("lib.rs (declares)")
        out[crate] = graph
    return out


def cycles(graph) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan)."""
    index, low, stack, on, comps = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in list(graph):
        if v not in index:
            visit(v)
    return comps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", action="store_true")
    ap.add_argument("--rust", action="store_true")
    a = ap.parse_args()
    both = not (a.python or a.rust)
    bad = 0
    if a.python or both:
        g = python_graph()
        print("Python (python/frictionlab): node -> what it imports (local: inside a function only)")
        for n in sorted(g):
            deps = ", ".join(f"{d}{'' if 'top' in w else ' (local)'}" for d, w in sorted(g[n].items()))
            print(f"  {n:<18} {deps or '-'}")
        for c in cycles(g):
            bad += 1
            print("  CIRCLE: " + " -> ".join(c))
        for n in sorted(g):
            for d in sorted(g[n]):
                if n not in FLOOR or d not in FLOOR:
                    bad += 1
                    print(f"  NO FLOOR: {n if n not in FLOOR else d} is not in LAYERS")
                elif FLOOR[d] >= FLOOR[n] and d != n:
                    bad += 1
                    print(f"  UPWARD: {n} (floor {FLOOR[n]}) imports {d} (floor {FLOOR[d]})")
        for line in PRIVATE:
            bad += 1
            print(f"  PRIVATE: {line}")
    if a.rust or both:
        for crate, g in rust_graphs().items():
            print(f"Rust {crate}:")
            for n in sorted(g):
                deps = ", ".join(d for d in sorted(g[n]) if not (n == "(root)"))
                if n != "(root)":
                    print(f"  {n:<18} {deps or '-'}")
            for c in cycles(g):
                bad += 1
                where = {f"{u}->{v}": sorted(g[u][v]) for u in c for v in c if v in g.get(u, {}) and u != "(root)"}
                print("  CIRCLE: " + " <-> ".join(c) + "   " + "; ".join(f"{k} in {', '.join(v)}" for k, v in where.items()))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
