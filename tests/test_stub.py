"""The hand-written stub python/stairdog/_native.pyi matches the built extension: the same public
names at module level and in each class, getters declared as properties and methods as methods,
and the same parameter names and defaults wherever pyo3 gives a `__text_signature__`."""

from __future__ import annotations

import ast
import importlib
import types
from pathlib import Path

import pytest

pytestmark = pytest.mark.binding

STUB = Path(__file__).resolve().parents[1] / "python" / "stairdog" / "_native.pyi"
TREE = ast.parse(STUB.read_text(), filename=str(STUB))
STUB_CLASSES = {node.name: node for node in TREE.body if isinstance(node, ast.ClassDef)}


def is_dunder(name: str) -> bool:
    return name.startswith("__") and name.endswith("__")


@pytest.fixture(scope="module")
def native() -> types.ModuleType:
    """The built `stairdog._native` (scripts/test builds it into the checkout with `pip install -e`)."""
    try:
        return importlib.import_module("stairdog._native")
    except ModuleNotFoundError:
        pytest.fail("stairdog._native is not built: build it with `pip install -e .` (scripts/test does)")


def declared(body: list[ast.stmt]) -> dict[str, ast.stmt]:
    """Names a stub body declares (classes, functions, annotated or plain assignments), imports aside."""
    names: dict[str, ast.stmt] = {}
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            names.update({t.id: node for t in node.targets if isinstance(t, ast.Name)})
    return names


def public(names) -> set[str]:
    return {n for n in names if not is_dunder(n)}


def is_property(node: ast.stmt) -> bool:
    return isinstance(node, ast.FunctionDef) and any(
        isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list
    )


def params(args: ast.arguments) -> tuple[list[str], list[str], dict[str, object]]:
    """(positional names, keyword-only names, literal defaults by name; `...` for a default the
    text cannot show)."""
    positional = [a.arg for a in args.posonlyargs + args.args]
    defaults = {}
    for arg, default in zip(reversed(args.posonlyargs + args.args), reversed(args.defaults)):
        defaults[arg.arg] = ast.literal_eval(default)
    for arg, default in zip(args.kwonlyargs, args.kw_defaults):
        if default is not None:
            defaults[arg.arg] = ast.literal_eval(default)
    return positional, [a.arg for a in args.kwonlyargs], defaults


def runtime_params(text_signature: str) -> tuple[list[str], list[str], dict[str, object]]:
    """`params` of a pyo3 `__text_signature__` such as "($self, actions)" or "(worlds, threads=1)"."""
    fn = ast.parse(f"def f{text_signature.replace('$', '')}: ...").body[0]
    assert isinstance(fn, ast.FunctionDef)
    return params(fn.args)


def test_module_names_match(native):
    assert public(declared(TREE.body)) == public(dir(native))
    assert "__version__" in declared(TREE.body) and isinstance(native.__version__, str)
    stub_all = ast.literal_eval(declared(TREE.body)["__all__"].value)
    assert stub_all == list(native.__all__)


@pytest.mark.parametrize("cls_name", sorted(STUB_CLASSES))
def test_class_names_match(native, cls_name):
    runtime_cls = getattr(native, cls_name)
    stub_names = public(declared(STUB_CLASSES[cls_name].body))
    assert stub_names == public(dir(runtime_cls))


@pytest.mark.parametrize("cls_name", sorted(STUB_CLASSES))
def test_getters_are_properties_and_methods_are_methods(native, cls_name):
    runtime_cls = getattr(native, cls_name)
    members = declared(STUB_CLASSES[cls_name].body)
    for name in public(members):
        runtime = runtime_cls.__dict__.get(name)
        if is_property(members[name]):
            assert isinstance(runtime, types.GetSetDescriptorType), f"{cls_name}.{name} is no getter"
        else:
            assert isinstance(runtime, types.MethodDescriptorType), f"{cls_name}.{name} is no method"


@pytest.mark.parametrize("cls_name", sorted(STUB_CLASSES))
def test_signatures_match_text_signatures(native, cls_name):
    runtime_cls = getattr(native, cls_name)
    members = declared(STUB_CLASSES[cls_name].body)
    ctor = members.get("__new__") or members.get("__init__")
    assert isinstance(ctor, ast.FunctionDef), f"the stub gives {cls_name} no constructor"
    # (stub node, runtime text signature, whether the stub's first parameter is absent there)
    pairs = [(ctor, runtime_cls.__text_signature__, True)]
    for name in public(members):
        if not is_property(members[name]):
            method = getattr(runtime_cls, name, None)
            pairs.append((members[name], getattr(method, "__text_signature__", None), False))
    for node, text, drop_first in pairs:
        if text is None:  # pyo3 gave none: nothing to compare with
            continue
        positional, kwonly, defaults = params(node.args)
        if drop_first:  # `cls` / `self` of the constructor; the class's text signature omits it
            positional = positional[1:]
        want_positional, want_kwonly, want_defaults = runtime_params(text)
        where = f"{cls_name}.{node.name}: stub {positional + kwonly}, runtime {text}"
        assert (positional, kwonly) == (want_positional, want_kwonly), where
        shown = {k: v for k, v in want_defaults.items() if v is not Ellipsis}
        assert set(defaults) == set(want_defaults), where
        assert {k: defaults[k] for k in shown} == shown, where
