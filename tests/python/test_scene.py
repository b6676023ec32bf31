"""rt.load and rt.Scene.from_dict: a dict of the JSON format is the file, read alike; what a scene
holds, and its settings changed before rendering."""
import json
import warnings

import numpy as np
import pytest

import rt
from conftest import ROOT

W, H = 64, 48
JSON_SCENES = sorted(p.relative_to(ROOT) for p in (ROOT / "scenes").rglob("*.json"))


def same_bits(a, b):
    return np.array_equal(a.view(np.uint32), b.view(np.uint32))


def quiet_load(loader, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rt.SceneWarning)
        return loader(*args, **kwargs)


@pytest.mark.parametrize("path", JSON_SCENES, ids=str)
def test_from_dict_equals_loading_the_file(path):
    from_file = quiet_load(rt.load, path)
    description = json.loads((ROOT / path).read_text())
    from_dict = quiet_load(rt.Scene.from_dict, description, base_dir=(ROOT / path).parent)
    for what in ("camera", "image", "render_settings", "lights", "materials", "counts", "origin"):
        assert getattr(from_dict, what) == getattr(from_file, what), what
    assert [w.replace(str(path), "<dict>") for w in from_file.warnings] == from_dict.warnings
    a = rt.render(from_file, width=W, height=H)
    b = rt.render(from_dict, width=W, height=H)
    assert same_bits(a.image, b.image)


def test_from_dict_takes_numpy_values_and_paths():
    description = {
        "camera": {"from": np.array([0.0, 0.0, 5.0]), "fov_y": np.float32(40)},
        "lights": [{"type": "point", "position": [0, 3, 5]}],
        "objects": [{"type": "mesh", "file": ROOT / "scenes/tests/icosahedron.obj"}],
    }
    scene = rt.Scene.from_dict(description, base_dir=ROOT / "scenes/tests")
    assert scene.counts["triangles"] == 20
    assert scene.camera["from"] == [0.0, 0.0, 5.0] and scene.camera["fov_y"] == 40.0


def test_from_dict_files_lie_inside_base_dir(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "mesh.obj").write_bytes((ROOT / "scenes/tests/icosahedron.obj").read_bytes())
    description = {"objects": [{"type": "mesh", "file": "../mesh.obj"}]}
    with pytest.raises(rt.SceneError) as e:
        rt.Scene.from_dict(description, base_dir=tmp_path / "sub")
    assert str(e.value).startswith("<dict>: /objects/0/file: ") and "outside" in str(e.value)
    scene = quiet_load(rt.Scene.from_dict, description, base_dir=tmp_path / "sub",
                       allow_outside_paths=True)
    assert scene.counts["triangles"] == 20


def test_defaults_are_the_files_defaults():
    empty = quiet_load(rt.Scene.from_dict, {})
    assert empty.image == {"width": 640, "height": 480, "aa": "stratified", "spp": 1,
                           "aa_threshold": pytest.approx(0.3), "aa_depth": 3}
    assert empty.camera["from"] == [0.0, 0.0, 5.0] and empty.camera["fov_y"] == 45.0
    assert empty.render_settings["max_depth"] == 8


def test_loader_warnings_are_python_warnings():
    with pytest.warns(rt.SceneWarning, match="no light"):
        scene = rt.Scene.from_dict({"objects": [{"type": "sphere"}]})
    assert any("no light" in w for w in scene.warnings)


def test_what_a_scene_holds():
    scene = rt.load("scenes/whitted.json")
    assert scene.name == "whitted" and scene.source == "scenes/whitted.json"
    assert scene.counts["spheres"] == 3 and scene.counts["planes"] == 1
    assert len(scene.lights) == scene.counts["lights"] == 2
    assert all(light["type"] == "point" for light in scene.lights)
    names = [m["name"] for m in scene.materials]
    assert len(names) == len(set(names))
    description = json.loads((ROOT / "scenes/whitted.json").read_text())
    for name, m in description["materials"].items():
        got = next(x for x in scene.materials if x["name"] == name)
        for key in ("diffuse", "specular", "reflect", "transmit"):
            if isinstance(m.get(key), list):
                assert got[key] == pytest.approx(m[key]), (name, key)


def test_camera_changes_render_as_the_file_would(tmp_path):
    description = json.loads((ROOT / "scenes/whitted.json").read_text())
    description["camera"].update({"from": [1.0, 2.0, 6.0], "fov_y": 30})
    expected = rt.render(rt.Scene.from_dict(description, ROOT / "scenes"), width=W, height=H)
    scene = rt.load("scenes/whitted.json")
    scene.camera = {"from": [1.0, 2.0, 6.0], "fov_y": 30}
    assert scene.camera["fov_y"] == 30.0
    assert same_bits(rt.render(scene, width=W, height=H).image, expected.image)


def test_image_and_render_settings_change():
    scene = rt.load("scenes/whitted.json")
    scene.image = {"width": W, "height": H, "spp": 4}
    scene.render_settings = {"max_depth": 2, "background": [0.1, 0.2, 0.3]}
    a = rt.render(scene)
    b = rt.render(rt.load("scenes/whitted.json"), width=W, height=H, spp=4, max_depth=2)
    assert a.image.shape == (H, W, 3)
    miss = a.image[0, 0]
    assert miss.tolist() == pytest.approx([0.1, 0.2, 0.3]) and not same_bits(a.image, b.image)


@pytest.mark.parametrize("change,message", [
    ({"fov_y": 180}, "camera.fov_y"),
    ({"to": [0.0, 1.2000000476837158, 7.0]}, "same point"),
    ({"up": [0, 0, 0]}, "camera.up"),
    ({"from": [0, 0, 5], "to": [0, 0, 0], "up": [0, 0, 2]}, "parallel"),
    ({"lens": 3}, "unknown key 'lens'"),
    ({"from": [0, "x", 1]}, "camera.from"),
])
def test_bad_camera_changes_raise_and_change_nothing(change, message):
    scene = rt.load("scenes/whitted.json")
    before = scene.camera
    with pytest.raises((ValueError, TypeError), match=message):
        scene.camera = change
    assert scene.camera == before


def test_gltf_options(tmp_path):
    with pytest.raises(ValueError, match="camera: applies to .gltf and .glb files only"):
        rt.load("scenes/whitted.json", camera="main")
    duck = quiet_load(rt.load, "scenes/models/duck/Duck.glb", scene=0)
    assert duck.counts["triangles"] > 4000 and duck.counts["textures"] == 1
    with pytest.raises(rt.SceneError, match="Duck.glb"):
        rt.load("scenes/models/duck/Duck.glb", scene=7)


def test_bad_settings_change_nothing():
    scene = rt.load("scenes/whitted.json")
    image, render = scene.image, scene.render_settings
    with pytest.raises(ValueError, match="image.width"):
        scene.image = {"height": 100, "width": 0}
    with pytest.raises(ValueError, match="render.ambient"):
        scene.render_settings = {"max_depth": 3, "ambient": [-1, 0, 0]}
    with pytest.raises(ValueError, match="unknown key 'depth'"):
        scene.render_settings = {"depth": 3}
    assert scene.image == image and scene.render_settings == render


@pytest.mark.parametrize("attribute,change,message", [
    ("camera", {"height": 2.0}, "camera.height: applies to orthographic cameras only"),
    ("camera", {"projection": "orthographic", "fov_y": 30}, "camera.fov_y: applies to perspective"),
    ("camera", {"from": [2e18, 0, 0]}, "camera.from: coordinates must lie within"),
    ("render_settings", {"background": [1e39, 0, 0]}, "outside the float range"),
])
def test_settings_are_checked_as_the_files_are(attribute, change, message):
    scene = rt.load("scenes/whitted.json")
    before = getattr(scene, attribute)
    with pytest.raises(ValueError, match=message):
        setattr(scene, attribute, change)
    assert getattr(scene, attribute) == before


def test_an_orthographic_camera_from_python():
    scene = rt.load("scenes/whitted.json")
    scene.camera = {"projection": "orthographic", "height": 4.0}
    assert scene.camera["height"] == 4.0 and "fov_y" not in scene.camera
    assert rt.render(scene, width=32, height=24).image.any()
