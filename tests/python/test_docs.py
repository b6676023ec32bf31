"""docs/python.md's ```python blocks run as written (in a scratch folder holding scenes/ and out/),
and the type stubs name every public function with the keywords it takes."""
import ast
import inspect
import os
import re
import subprocess
import sys

import pytest

import rt
from conftest import ROOT

DOC = ROOT / "docs/python.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", DOC.read_text(), re.S | re.M)


def test_the_page_has_examples():
    assert len(BLOCKS) >= 5


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_example_runs(tmp_path, index):
    (tmp_path / "scenes").symlink_to(ROOT / "scenes")
    (tmp_path / "out").mkdir()
    p = subprocess.run([sys.executable, "-c", BLOCKS[index]], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, f"block {index}:\n{BLOCKS[index]}\n{p.stderr}"


def stub_functions():
    tree = ast.parse((ROOT / "python/rt/__init__.pyi").read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            found[node.name] = node
        elif isinstance(node, ast.ClassDef):
            found[node.name] = node
    return found


def keywords(node):
    a = node.args
    return [x.arg for x in a.args + a.kwonlyargs]


def test_stubs_cover_the_public_names():
    stubs = stub_functions()
    for name in rt.__all__:
        assert name in stubs, name


@pytest.mark.parametrize("name", ["load", "render", "trace_pixel", "save", "compare", "read_exr"])
def test_stub_signatures_are_the_functions(name):
    actual = [p for p in inspect.signature(getattr(rt, name)).parameters
              if inspect.signature(getattr(rt, name)).parameters[p].kind != inspect.Parameter.VAR_KEYWORD]
    assert keywords(stub_functions()[name]) == actual


def test_intersector_stub_takes_the_runtime_keywords():
    init = next(n for n in stub_functions()["Intersector"].body
                if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    names = set(keywords(init)) - {"self", "scene", "backend"}
    # every backend keyword rt.render takes, and nothing it does not
    render = set(inspect.signature(rt.render).parameters)
    assert names <= render
    assert {"tri_test", "precision", "packets", "embree_robust", "threads"} <= names


def test_docstrings():
    for name in ("load", "render", "trace_pixel", "save", "compare", "read_exr", "to_srgb8"):
        assert getattr(rt, name).__doc__, name
    assert rt.Intersector.__doc__ and rt.Scene.__doc__ and rt.__doc__


def test_the_example_runs(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "examples/naive_vs_embree.py"), "--quick",
                        "--no-plot"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "watertight" in p.stdout and "triangles: Embree" in p.stdout
