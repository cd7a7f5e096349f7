"""The type hints (_native.pyi) describe the native module as it is."""

import ast
import inspect
from pathlib import Path

import retarder
from retarder import _native


def test_every_native_function_has_a_stub_with_its_parameters():
    tree = ast.parse((Path(retarder.__file__).parent / "_native.pyi").read_text())
    stubs = {f.name: [a.arg for a in f.args.args] for f in tree.body if isinstance(f, ast.FunctionDef)}
    native = {n: f for n, f in vars(_native).items() if callable(f) and not n.startswith("_")}
    assert set(stubs) == set(native)
    for name, f in native.items():
        assert list(inspect.signature(f).parameters) == stubs[name], name


def test_public_functions_have_docstrings():
    for name in retarder.__all__:
        assert getattr(retarder, name).__doc__, name
