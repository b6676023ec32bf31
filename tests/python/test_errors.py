"""Every error path raises: bad scene files (rt.SceneError carrying the CLI's located message,
line for line), bad keywords (TypeError or ValueError naming the keyword), and nothing printed."""
import json

import pytest

import rt
from conftest import ROOT, run_cli

GLTF_BAD_INDEX = {
    "asset": {"version": "2.0"},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," + "A" * 48}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}],
    "nodes": [{"mesh": 0}],
    "scenes": [{"nodes": [0]}],
}

BAD_FILES = {
    "syntax.json": '{"camera": {"fov_y": 40,, }}',
    "values.json": json.dumps({"camera": {"fov_y": 200}, "image": {"width": 0},
                               "objects": [{"type": "sphere", "radius": -1}]}),
    "unknown.json": json.dumps({"camera": {"lens": 50}}),
    "missing-mesh.json": json.dumps({"objects": [{"type": "mesh", "file": "nowhere.obj"}]}),
    "index.gltf": json.dumps(GLTF_BAD_INDEX),
    "face.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
}


def cli_errors(path):
    """The located lines `rt render` prints for a bad file (its warnings left out)."""
    p = run_cli(path, "-q", "-o", path.parent / "never.png", check=False)
    assert p.returncode == 2, p.stderr
    assert not (path.parent / "never.png").exists()
    return [line[len("rt: "):] for line in p.stderr.splitlines()
            if line.startswith("rt: ") and not line.startswith("rt: warning: ")]


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_files_raise_the_cli_message(tmp_path, name, capfd):
    path = tmp_path / name
    path.write_text(BAD_FILES[name])
    expected = cli_errors(path)
    assert expected and all(str(path) in line or line.startswith(str(path.parent)) for line in expected)
    capfd.readouterr()
    with pytest.raises(rt.SceneError) as e:
        rt.load(path)
    assert isinstance(e.value, ValueError)
    assert str(e.value).splitlines() == expected
    assert capfd.readouterr().err == ""  # the module prints nothing


def test_several_mistakes_give_one_line_each(tmp_path):
    path = tmp_path / "values.json"
    path.write_text(BAD_FILES["values.json"])
    with pytest.raises(rt.SceneError) as e:
        rt.load(path)
    lines = str(e.value).splitlines()
    assert len(lines) == 3
    assert any("/camera/fov_y" in line for line in lines)
    assert any("/image/width" in line for line in lines)
    assert any("/objects/0/radius" in line for line in lines)


def test_a_missing_file():
    with pytest.raises(rt.SceneError, match="nowhere.json: cannot open"):
        rt.load(ROOT / "nowhere.json")
    with pytest.raises(rt.SceneError, match="cannot open|extension"):
        rt.load(ROOT / "README.md")


def test_from_dict_errors_are_located_in_the_dict():
    with pytest.raises(rt.SceneError) as e:
        rt.Scene.from_dict({"camera": {"fov_y": 200}, "lights": [{"type": "lamp"}]})
    lines = str(e.value).splitlines()
    assert lines[0] == "<dict>: /camera/fov_y: must be in (0, 180) degrees, got 200"
    assert lines[1].startswith("<dict>: /lights/0/type: ")
    with pytest.raises(rt.SceneError, match="finite numbers"):
        rt.Scene.from_dict({"camera": {"fov_y": float("nan")}})
    with pytest.raises(TypeError, match="set"):
        rt.Scene.from_dict({"camera": {"from": {1, 2, 3}}})


@pytest.mark.parametrize("keywords,error,message", [
    (dict(widht=10), TypeError, "widht"),
    (dict(width=0), ValueError, "width: expected an integer in 1-32768, got 0"),
    (dict(width=True), TypeError, "width"),
    (dict(spp=5000), ValueError, "spp"),
    (dict(max_depth=-1), ValueError, "max_depth"),
    (dict(min_weight=float("nan")), ValueError, "min_weight"),
    (dict(exposure=65), ValueError, "exposure"),
    (dict(aa="super"), ValueError, "aa: expected 'stratified' or 'adaptive', got 'super'"),
    (dict(aov=["z", "depth"]), ValueError, "aov: unknown channel 'depth'"),
    (dict(tri_test="watertight"), ValueError, "tri_test applies to backend='naive'"),
    (dict(backend="naive", packets=False), ValueError, "packets applies to backend='embree'"),
    (dict(backend="optix"), ValueError, "backend"),
    (dict(threads=0), ValueError, "threads"),
    (dict(crop=(0, 0, 100, 10), width=50), rt.SceneError, "crop: the window 0,0,100,10"),
])
def test_bad_keywords_name_themselves(keywords, error, message):
    scene = rt.load("scenes/whitted.json")
    with pytest.raises(error, match=message):
        rt.render(scene, **keywords)


def test_trace_pixel_outside_the_image():
    with pytest.raises(rt.SceneError, match=r"pixel: \(100,5\) is outside the 64x48 image"):
        rt.trace_pixel(rt.load("scenes/whitted.json"), 100, 5, width=64, height=48)


def test_unreadable_reference():
    result = rt.render(rt.load("scenes/whitted.json"), width=8, height=6)
    with pytest.raises(rt.SceneError, match="nowhere.exr"):
        rt.compare(result, ROOT / "nowhere.exr")
    with pytest.raises(ValueError):
        rt.compare(result, result.image, tolerance=-1)
