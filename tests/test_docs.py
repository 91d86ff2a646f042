"""Docstrings run (doctest), every public item is documented, and the stub matches the module."""
import doctest
import importlib
import inspect
from pathlib import Path

import pytest

import frictionlab as fl
from frictionlab import _core

MODULES = ["frictionlab.models", "frictionlab.simulate", "frictionlab.result", "frictionlab.io", "frictionlab.cli"]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.IGNORE_EXCEPTION_DETAIL)
    assert res.failed == 0


def test_every_public_item_has_a_docstring():
    for name in fl.__all__:
        obj = getattr(fl, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert (obj.__doc__ or "").strip(), name
            for meth, f in inspect.getmembers(obj, inspect.isfunction):
                if not meth.startswith("_"):
                    assert (f.__doc__ or "").strip(), f"{name}.{meth}"


def test_stub_lists_what_the_compiled_module_has():
    stub = (Path(fl.__file__).parent / "_core.pyi").read_text()
    public = {n for n in dir(_core) if not n.startswith("_")}
    for n in public:
        assert (f"def {n}(" in stub) or (f"class {n}" in stub) or (f"{n}:" in stub), f"{n} missing from _core.pyi"
