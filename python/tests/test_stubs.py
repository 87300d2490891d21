"""The type stubs and docstrings cover every public call of the extension, and nothing else."""

import ast
import inspect
from pathlib import Path

import vdc
from vdc import _vdc

STUBS = Path(__file__).resolve().parents[1] / "vdc" / "_vdc.pyi"


def stub_names():
    tree = ast.parse(STUBS.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {
                n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            }
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, members


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_every_public_name_of_the_module_has_a_stub():
    top, members = stub_names()
    exported = public(dir(_vdc))
    assert exported <= top, exported - top
    assert set(vdc.__all__) == exported
    for name in exported:
        value = getattr(_vdc, name)
        if inspect.isclass(value) and not issubclass(value, BaseException):
            runtime = public(vars(value))
            assert runtime == public(members[name]), (name, runtime ^ public(members[name]))


def test_every_public_call_has_a_docstring():
    for name in public(dir(_vdc)):
        value = getattr(_vdc, name)
        if inspect.isclass(value):
            assert value.__doc__ and value.__doc__.strip(), name
            for member, attribute in vars(value).items():
                if not member.startswith("_"):
                    assert attribute.__doc__ and attribute.__doc__.strip(), f"{name}.{member}"
        elif callable(value):
            assert value.__doc__ and value.__doc__.strip(), name
    assert vdc.__doc__ and "VdcError" in vdc.__doc__
    assert (STUBS.parent / "py.typed").exists()
