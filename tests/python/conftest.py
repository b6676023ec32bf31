"""What the pytest suites share: the project's root, the CLI binary ctest names (RT_CLI), and
running it."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("RT_ROOT", pathlib.Path(__file__).resolve().parents[2]))
SHARED = ROOT.parent / "shared"


def cli_binary():
    path = os.environ.get("RT_CLI", str(ROOT / "build" / "rt"))
    if not os.access(path, os.X_OK):
        pytest.skip(f"no rt binary at {path} (ctest sets RT_CLI)")
    return path


def run_cli(*args, check=True):
    """`rt render ARGS...` from the project's root; the completed process."""
    p = subprocess.run([cli_binary(), "render", *map(str, args)], cwd=ROOT, capture_output=True,
                       text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"rt render {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def scene_files():
    """Every scene in scenes/: JSON scenes, OBJ meshes and glTF models (a model's .bin is none)."""
    found = []
    for path in sorted((ROOT / "scenes").rglob("*")):
        if path.suffix.lower() in (".json", ".obj", ".gltf", ".glb"):
            found.append(path.relative_to(ROOT))
    return found


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)
