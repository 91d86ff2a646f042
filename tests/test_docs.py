"""Docstrings run (doctest) and fail when wrong, every public item is documented, and the stub matches
the compiled module name by name and parameter by parameter."""
import ast
import doctest
import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest

import frictionlab as fl
from frictionlab import _core

#: Every module of the package: a module whose examples are not run is found here, not left out.
MODULES = sorted(m.name for m in pkgutil.walk_packages(fl.__path__, "frictionlab.") if not m.name.endswith("._core"))
#: Exception messages are compared too: an example that raises must show the message users see.
FLAGS = doctest.ELLIPSIS


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=FLAGS)
    assert res.failed == 0
    examples = Path(mod.__file__).read_text(encoding="utf-8").count(">>> ")
    assert res.attempted >= examples, f"{name}: {examples} example lines in the source, {res.attempted} run"


def test_a_wrong_expectation_fails_under_the_same_flags():
    """The harness itself can fail: a wrong value, and a wrong exception message, are both caught."""
    import types
    mod = types.ModuleType("fake")
    mod.__doc__ = ">>> 1 + 1\n3\n"
    mod.f = lambda: None
    mod.f.__doc__ = (">>> import frictionlab as fl\n>>> fl.GMS(stiffness_n_per_m=[1e4], alpha=[0.9], c_n_per_s=24.0,"
                     " stribeck=fl.ExponentialStribeck.paper())\nTraceback (most recent call last):\n...\n"
                     "frictionlab.ParameterError: invalid sum(alpha) = 9e-1: the fractions alpha_i must sum to 1\n")
    mod.f.__module__ = "fake"
    runner = doctest.DocTestRunner(optionflags=FLAGS, verbose=False)
    for test in doctest.DocTestFinder().find(mod, "fake", module=False):
        runner.run(test, out=lambda _: None)
    assert runner.failures == 2


def test_every_public_item_has_a_docstring():
    for name in fl.__all__:
        obj = getattr(fl, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert (obj.__doc__ or "").strip(), name
            for meth, f in inspect.getmembers(obj, inspect.isfunction):
                if not meth.startswith("_"):
                    assert (f.__doc__ or "").strip(), f"{name}.{meth}"


def _params(args: ast.arguments):
    """(name, kind) of each parameter of a stub's def, without self."""
    out = [(a.arg, "positional") for a in args.posonlyargs + args.args]
    if args.vararg:
        out.append(("*" + args.vararg.arg, "var"))
    out += [(a.arg, "keyword") for a in args.kwonlyargs]
    return [p for p in out if p[0] != "self"]


def _runtime_params(obj):
    kinds = {inspect.Parameter.POSITIONAL_ONLY: "positional", inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional",
             inspect.Parameter.KEYWORD_ONLY: "keyword", inspect.Parameter.VAR_POSITIONAL: "var"}
    out = []
    for p in inspect.signature(obj).parameters.values():
        if p.kind is inspect.Parameter.VAR_KEYWORD and p.name == "design":
            # the adaptive compensator's **design: the core's one list of the design's fields, in order
            out += [(name, "keyword") for name, _ in _core.adaptive_design_defaults()]
        elif p.name != "self":
            out.append(("*" + p.name if p.kind is inspect.Parameter.VAR_POSITIONAL else p.name, kinds[p.kind]))
    return out


def _stub():
    """Name -> parameters for each function, class (its __init__) and method of the stub."""
    tree = ast.parse((Path(fl.__file__).parent / "_core.pyi").read_text())
    out, names = {}, set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            names.add(node.name)
            out[node.name] = _params(node.args)
        elif isinstance(node, ast.ClassDef):
            names.add(node.name)
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    key = node.name if item.name == "__init__" else f"{node.name}.{item.name}"
                    is_property = any(getattr(d, "id", None) == "property" for d in item.decorator_list)
                    out[key] = None if is_property else _params(item.args)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    return names, out


def test_stub_matches_the_compiled_module():
    names, sigs = _stub()
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public == names, f"only in the module: {sorted(public - names)}; only in the stub: {sorted(names - public)}"
    checked = 0
    for n in sorted(public):
        obj = getattr(_core, n)
        if inspect.isclass(obj) and issubclass(obj, Exception):
            continue
        targets = [(n, obj)]
        if inspect.isclass(obj):
            targets += [(f"{n}.{m}", getattr(obj, m)) for m in vars(obj) if not m.startswith("_")]
        for key, o in targets:
            try:
                runtime = _runtime_params(o)
            except (TypeError, ValueError):
                assert sigs.get(key) is None, f"{key}: the stub gives a signature the module has not"
                continue
            assert key in sigs, f"{key} missing from _core.pyi"
            assert sigs[key] == runtime, f"{key}: stub {sigs[key]} but module {runtime}"
            checked += 1
    assert checked > 20
