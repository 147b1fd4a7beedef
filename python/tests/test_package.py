"""The package itself: its stub file lists exactly its public API, every public function and
method has a docstring, and the version is the CLI's."""
import ast
import inspect
import os

import geardyn
from conftest import run_cli


def stub_names():
    """{name: None for a function, the set of member names for a class} of __init__.pyi."""
    tree = ast.parse(open(os.path.join(os.path.dirname(geardyn.__file__), "__init__.pyi")).read())
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name if isinstance(n, ast.FunctionDef) else n.target.id
                                for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
    return names


def public(cls):
    """The public members a class defines itself (its stub lists those; a subclass stub inherits)."""
    return {k for k in vars(cls) if not k.startswith("_") or k in ("__getitem__", "__contains__", "__len__")}


def test_the_stub_lists_the_public_api():
    stubs = stub_names()
    for name in geardyn.__all__:
        if name == "__version__":
            continue
        assert name in stubs, f"{name} is missing from __init__.pyi"
        obj = getattr(geardyn, name)
        if inspect.isclass(obj) and not issubclass(obj, Exception):
            # Attributes set in __init__ (annotated in the stub) are not in the class dict.
            attrs = {a for a in stubs[name] if not callable(getattr(obj, a, None)) and not isinstance(getattr(obj, a, None), property)}
            mine = {a for a in public(obj) if a in vars(obj)} | attrs
            assert stubs[name] == mine, f"{name}: stub {sorted(stubs[name] ^ mine)} differ"


def test_every_public_function_has_a_docstring():
    for name in geardyn.__all__:
        obj = getattr(geardyn, name)
        if inspect.isclass(obj):
            for k, v in vars(obj).items():
                if k.startswith("_") or not (inspect.isfunction(v) or isinstance(v, (property, classmethod))):
                    continue
                f = v.fget if isinstance(v, property) else v.__func__ if isinstance(v, classmethod) else v
                assert f.__doc__, f"{name}.{k} has no docstring"
        elif callable(obj):
            assert obj.__doc__, f"{name} has no docstring"


def test_version_is_the_cli_version():
    assert run_cli("--version").stdout.split()[-1] == geardyn.__version__
