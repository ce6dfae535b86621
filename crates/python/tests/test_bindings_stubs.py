"""The type stubs describe the native module as it is (no missing or stale names)."""

import ast
import inspect
import pathlib

import stewart
from stewart import _stewart

STUB = pathlib.Path(stewart.__file__).with_name("_stewart.pyi")


def stub_tree() -> ast.Module:
    return ast.parse(STUB.read_text())


def test_stub_ships_with_the_package():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_stub_module_names_match_runtime():
    tree = stub_tree()
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    public = {n for n in names if not n.startswith("_") or n == "__version__"}
    # The package adds its pure-Python names (stewart/_batch.py, typed inline) to the
    # native module's, which the stub describes.
    pure = set(stewart._batch.__all__)
    assert public == set(_stewart.__all__) == set(stewart.__all__) - pure
    assert pure <= set(stewart.__all__) and not pure & public


def test_stub_classes_match_runtime_members_and_signatures():
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef):
            continue
        runtime = getattr(_stewart, node.name)
        stub_members = {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
        runtime_members = {n for n in vars(runtime) if not n.startswith("_")}
        assert stub_members == runtime_members, node.name
        methods = [
            f for f in node.body
            if isinstance(f, ast.FunctionDef)
            and not any(isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list)
        ]
        for f in methods:
            stub_params = [a.arg for a in f.args.args + f.args.kwonlyargs if a.arg != "self"]
            sig = inspect.signature(getattr(runtime, f.name))
            assert stub_params == [p for p in sig.parameters if p != "self"], (node.name, f.name)


def test_plan_signature_matches_stub():
    sig = inspect.signature(stewart.plan)
    assert list(sig.parameters) == ["task", "seed", "threads"]
    assert sig.parameters["seed"].kind is inspect.Parameter.KEYWORD_ONLY
    assert sig.parameters["threads"].default is None
