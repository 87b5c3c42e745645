"""Every Python code block of docs/python.md and of the README runs, and the package's
docstring examples hold."""

import doctest
import re

import pytest

import frta

BLOCK = re.compile(r"```python\n(.*?)```", re.S)


def _blocks(path):
    return BLOCK.findall(path.read_text())


def _cases(root):
    out = []
    for name in ("docs/python.md", "docs/learning.md", "README.md"):
        for k, code in enumerate(_blocks(root / name)):
            out.append(pytest.param(code, id=f"{name}#{k}"))
    return out


def test_the_pages_have_python_examples(root):
    assert len(_blocks(root / "docs" / "python.md")) >= 6
    assert len(_blocks(root / "docs" / "learning.md")) >= 2
    assert len(_blocks(root / "README.md")) >= 1


def pytest_generate_tests(metafunc):
    if "code" in metafunc.fixturenames:
        import pathlib

        root = pathlib.Path(__file__).resolve().parents[3]
        metafunc.parametrize("code", _cases(root))


def test_each_block_runs(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "<docs>", "exec"), {"__name__": "__docs__"})
    assert capsys.readouterr().out.strip(), "a page's example prints what it shows"


@pytest.mark.parametrize(
    "module", ["frta", "frta.fuzzy", "frta._allocator", "frta.conformance", "frta.env", "frta.env.policies"]
)
def test_docstring_examples(module):
    import importlib

    m = importlib.import_module(module)
    failures, tried = doctest.testmod(m, verbose=False, optionflags=doctest.ELLIPSIS)
    assert failures == 0


@pytest.mark.parametrize("module", ["frta", "frta.fuzzy", "frta.conformance", "frta.env", "frta.env.policies"])
def test_every_public_name_is_there(module):
    """The pure-Python modules carry their own annotations (no stub shadows them: mypy
    --strict reads the code); every name they export exists."""
    import importlib
    import pathlib

    m = importlib.import_module(module)
    assert not pathlib.Path(m.__file__).with_suffix(".pyi").exists(), "a stub shadows the module"
    missing = [n for n in getattr(m, "__all__", []) if not hasattr(m, n)]
    assert not missing, f"{module} lacks {missing}"


def test_the_native_stub_names_every_native_name():
    """`_native.pyi` names everything the native module exports (`python -m mypy.stubtest
    frta._native` in CI checks the signatures too)."""
    import ast
    import pathlib

    import frta._native as native

    stub = pathlib.Path(native.__file__).parent / "_native.pyi"
    names = set()
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    missing = set(native.__all__) - names
    assert not missing, f"_native.pyi lacks {sorted(missing)}"
