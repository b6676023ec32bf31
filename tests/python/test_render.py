"""rt.render against `rt render`: every scene of scenes/ bit for bit, and each keyword that shapes
the image against the CLI option of the same name; the arrays are views, the stats the CLI's."""
import json
import os
import struct

import numpy as np
import pytest

import rt
from conftest import ROOT, run_cli, scene_files

W, H = 96, 72  # small renders: every scene in a few seconds


def cli_image(tmp_path, scene, *options):
    out = tmp_path / "cli.exr"
    run_cli(scene, "-q", "-o", out, *options)
    return rt.read_exr(out)


def same_bits(a, b):
    return a.shape == b.shape and np.array_equal(a.view(np.uint32), b.view(np.uint32))


@pytest.mark.parametrize("scene", scene_files(), ids=str)
def test_every_scene_matches_the_cli_bit_for_bit(tmp_path, scene):
    expected = cli_image(tmp_path, scene, "--width", W, "--height", H)
    with _quiet():
        result = rt.render(rt.load(scene), width=W, height=H)
    assert result.image.shape == (H, W, 3) and result.image.dtype == np.float32
    assert same_bits(result.image, expected)
    assert result.stats["rays"]["camera"] == W * H


class _quiet:
    """Loader warnings are checked in test_scene; here they are only let through."""

    def __enter__(self):
        import warnings
        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", rt.SceneWarning)

    def __exit__(self, *exc):
        return self._w.__exit__(*exc)


# (rt.render keywords, the CLI's options for the same image)
KEYWORDS = [
    (dict(spp=4), ["--spp", "4"]),
    (dict(aa="adaptive", aa_threshold=0.1, aa_depth=2), ["--aa", "adaptive", "--aa-threshold", "0.1",
                                                          "--aa-depth", "2"]),
    (dict(crop=(10, 8, 50, 40)), ["--crop", "10,8,50,40"]),
    (dict(max_depth=1, min_weight=0.2), ["--max-depth", "1", "--min-weight", "0.2"]),
    (dict(ray_budget=3), ["--ray-budget", "3"]),
    (dict(exposure=1.5), ["--exposure", "1.5"]),
    (dict(texture_filter="off"), ["--texture-filter", "off"]),
    (dict(ray_offset="epsilon", ray_epsilon=0.01), ["--ray-offset", "epsilon", "--ray-epsilon", "0.01"]),
    (dict(eye_light=True), ["--eye-light"]),
    (dict(backend="naive", tri_test="moller-trumbore", precision="double"),
     ["--backend", "naive", "--tri-test", "moller-trumbore", "--precision", "double"]),
    (dict(embree_robust=False, packets=False, embree_quality="high"),
     ["--embree-fast", "--packets", "off", "--embree-quality", "high"]),
    (dict(sphere_test="naive"), ["--sphere-test", "naive"]),
    (dict(threads=1), ["--threads", "1"]),
]


@pytest.mark.parametrize("keywords,options", KEYWORDS, ids=lambda v: str(v))
def test_keywords_match_the_cli_options(tmp_path, keywords, options):
    scene = "scenes/whitted.json"
    expected = cli_image(tmp_path, scene, "--width", W, "--height", H, *options)
    result = rt.render(rt.load(scene), width=W, height=H, **keywords)
    assert expected.any(), "a black image would match a black image"
    assert same_bits(result.image, expected)


def test_stats_count_the_rays_the_cli_counts(tmp_path):
    stats_file = tmp_path / "stats.json"
    run_cli("scenes/whitted.json", "-q", "--width", W, "--height", H, "-o", tmp_path / "a.png",
            "--stats", stats_file)
    cli = json.loads(stats_file.read_text())
    stats = rt.render(rt.load("scenes/whitted.json"), width=W, height=H).stats
    for kind in ("camera", "shadow", "reflection", "refraction"):
        assert stats["rays"][kind] == cli["rays"][kind], kind
    assert stats["rays"]["camera"] == W * H
    assert stats["backend"] == "embree" and stats["render_seconds"] > 0


def test_keywords_leave_the_scene_as_it_was():
    scene = rt.load("scenes/whitted.json")
    before = (scene.image, scene.render_settings, scene.camera, scene.lights, scene.materials)
    rt.render(scene, width=W, height=H, exposure=2, max_depth=1, spp=2)
    assert (scene.image, scene.render_settings, scene.camera, scene.lights, scene.materials) == before
    full = rt.render(scene, width=W, height=H)
    again = rt.render(scene, width=W, height=H)
    assert same_bits(full.image, again.image)


def test_image_and_aovs_are_views_of_the_render():
    result = rt.render(rt.load("scenes/whitted.json"), width=W, height=H, aov=["z", "n", "albedo", "id"])
    image = result.image
    assert not image.flags["OWNDATA"] and image.flags["C_CONTIGUOUS"]
    z, n, albedo, ids = (result.aovs[k] for k in ("z", "n", "albedo", "id"))
    assert z.shape == (H, W) and n.shape == (H, W, 3) and ids.dtype == np.uint32
    # one interleaved record per pixel: every channel has the record's stride
    assert z.strides[1] == n.strides[1] == albedo.strides[1] == ids.strides[1] == 32
    hit = ids != 0xFFFFFFFF
    assert hit.any() and (~hit).any()
    assert np.isfinite(z[hit]).all() and np.isinf(z[~hit]).all()
    assert np.allclose(np.linalg.norm(n[hit], axis=-1), 1.0, atol=1e-5)
    del result  # the arrays keep the render's buffers alive
    assert np.isfinite(image).all() and z[hit].min() > 0


def test_save_writes_what_the_cli_writes(tmp_path):
    scene = rt.load("scenes/whitted.json")
    result = rt.render(scene, width=W, height=H)
    rt.save(result, tmp_path / "py.exr")
    run_cli("scenes/whitted.json", "-q", "--width", W, "--height", H, "-o", tmp_path / "cli.exr",
            "-o", tmp_path / "cli.png")
    assert same_bits(rt.read_exr(tmp_path / "py.exr"), rt.read_exr(tmp_path / "cli.exr"))
    rt.save(result, tmp_path / "py.png")
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    rt.save(result.image, tmp_path / "array.png")
    assert (tmp_path / "array.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


def test_save_never_replaces_a_file_the_scene_read(tmp_path):
    scene_file = tmp_path / "scene.json"
    scene_file.write_text('{"lights": [{"type": "point", "position": [0, 0, 5]}]}')
    os.link(scene_file, tmp_path / "out.png")  # one file under two names
    result = rt.render(rt.load(scene_file), width=8, height=6)
    with pytest.raises(rt.SceneError, match="out.png"):
        rt.save(result, tmp_path / "out.png")
    assert scene_file.read_text().startswith('{"lights"')
    with pytest.raises(rt.SceneError, match="image.jpg"):
        rt.save(result, tmp_path / "image.jpg")
    assert not (tmp_path / "image.jpg").exists()


def srgb8_reference(x):
    """The sRGB curve in double, rounded to 8 bits (IEC 61966-2-1)."""
    x = np.clip(np.nan_to_num(x.astype(np.float64), nan=0.0), 0.0, 1.0)
    v = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return v * 255.0


def test_to_srgb8_is_the_srgb_curve():
    values = np.linspace(-0.1, 1.2, 3 * 4096, dtype=np.float32).reshape(64, 64, 3)
    got = rt.to_srgb8(values).astype(np.float64)
    scaled = srgb8_reference(values)
    near_tie = np.abs(scaled - np.floor(scaled) - 0.5) < 1e-4
    assert np.array_equal(got[~near_tie], np.round(scaled[~near_tie]))
    assert np.array_equal(rt.to_srgb8(values, exposure=1), rt.to_srgb8(values * 2))


def test_repr_png_is_the_image(tmp_path):
    result = rt.render(rt.load("scenes/whitted.json"), width=W, height=H)
    png = result._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert (width, height) == (W, H)
    rt.save(result, tmp_path / "a.png")
    assert png == (tmp_path / "a.png").read_bytes()


def test_compare_is_the_cli_compare(tmp_path):
    scene = rt.load("scenes/whitted.json")
    reference = tmp_path / "ref.exr"
    run_cli("scenes/whitted.json", "-q", "--width", W, "--height", H, "-o", reference)
    brighter = rt.render(scene, width=W, height=H, exposure=0.1)
    p = run_cli("scenes/whitted.json", "-q", "--width", W, "--height", H, "--exposure", "0.1",
                "-o", tmp_path / "b.png", "--compare", reference, "--tolerance", "0.01", check=False)
    assert p.returncode == 3
    c = rt.compare(brighter, reference, tolerance=0.01)
    assert c["line"] == p.stdout.strip().splitlines()[-1].replace(str(reference), str(reference))
    assert c["pixels_over"] > 0 and c["max_abs"] > 0.01
    same = rt.compare(rt.read_exr(reference), reference)
    assert same["rmse"] == 0 and same["pixels_over"] == 0 and same["worst"] is None


def test_trace_pixel_is_the_cli_ray_tree():
    p = run_cli("scenes/whitted.json", "--width", W, "--height", H, "--pixel", "48,40")
    tree = rt.trace_pixel(rt.load("scenes/whitted.json"), 48, 40, width=W, height=H)
    first = p.stdout.splitlines()[0]  # "pixel (48, 40) = (r, g, b) from N rays"
    assert f"from {len(tree['rays'])} rays" in first
    value = "(" + ", ".join(f"{v:.6g}" for v in tree["value"]) + ")"
    assert value in first
    assert tree["rays"][0]["kind"] == "camera"


WEBP_2X2 = bytes([0x52, 0x49, 0x46, 0x46, 0x1e, 0x00, 0x00, 0x00, 0x57, 0x45, 0x42, 0x50, 0x56,
                  0x50, 0x38, 0x4c, 0x11, 0x00, 0x00, 0x00, 0x2f, 0x01, 0x40, 0x00, 0x00, 0x07,
                  0x50, 0xb2, 0x22, 0x57, 0xa6, 0xff, 0x81, 0x88, 0xe8, 0x7f, 0x00, 0x00])


def webp_quad(tmp_path):
    """A textured quad whose texture is WebP (EXT_texture_webp), which only the image module
    decodes, with a PNG fallback written by rt.save."""
    import base64
    rt.save(np.full((2, 2, 3), 0.5, dtype=np.float32), tmp_path / "fallback.png")
    png = (tmp_path / "fallback.png").read_bytes()
    positions = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float32)
    uvs = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], dtype=np.float32)
    indices = np.array([0, 1, 2, 0, 2, 3], dtype=np.uint16)
    blob = positions.tobytes() + uvs.tobytes() + indices.tobytes()
    blob += b"\0" * (-len(blob) % 4)
    views = [(0, 48), (48, 32), (80, 12), (len(blob), len(WEBP_2X2))]
    blob += WEBP_2X2 + b"\0" * (-len(WEBP_2X2) % 4)
    png_at = len(blob)
    blob += png
    views.append((png_at, len(png)))
    gltf = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_texture_webp"],
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                     + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "images": [{"bufferView": 4, "mimeType": "image/png"},
                   {"bufferView": 3, "mimeType": "image/webp"}],
        "textures": [{"source": 0, "extensions": {"EXT_texture_webp": {"source": 1}}}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                "metallicFactor": 0}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "indices": 2, "material": 0}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    path = tmp_path / "webp-quad.gltf"
    path.write_text(json.dumps(gltf))
    return path


def test_the_image_module_is_found_beside_the_extension(tmp_path):
    path = webp_quad(tmp_path)
    expected = cli_image(tmp_path, path, "--width", 32, "--height", 32)
    with _quiet():
        result = rt.render(rt.load(path), width=32, height=32)
    assert same_bits(result.image, expected)
    package = os.path.dirname(rt.__file__)
    maps = open("/proc/self/maps").read()
    assert os.path.join(package, "lib", "rt", "librt_oiio.so") in maps
    # the WebP texels, not the grey fallback: the quad's centre is coloured
    centre = result.image[16, 16]
    assert not np.allclose(centre, centre[0])
