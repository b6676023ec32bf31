"""rt.Intersector on ray batches: closed forms (a sphere's t and normal, a triangle's barycentrics,
a plane's distance), the backends against the naive double-precision judge, tnear and tfar,
occlusion, and the validation of every input."""
import numpy as np
import pytest

import rt
from conftest import ROOT

MISS = 0xFFFFFFFF
BACKENDS = [dict(backend="embree"), dict(backend="embree", packets=False),
            dict(backend="naive"), dict(backend="naive", precision="double"),
            dict(backend="naive", tri_test="moller-trumbore")]


def shapes():
    """A sphere of radius 2 at (0, 0, -10) (object 0), a triangle in z = -3 (object 1) and the
    plane y = -5 (object 2)."""
    return rt.Scene.from_dict({
        "lights": [{"type": "point", "position": [0, 10, 0]}],
        "objects": [
            {"type": "sphere", "center": [0, 0, -10], "radius": 2},
            {"type": "triangles", "vertices": [[4, 0, -3], [6, 0, -3], [4, 2, -3]],
             "indices": [[0, 1, 2]]},
            {"type": "plane", "point": [0, -5, 0], "normal": [0, 1, 0]},
        ]})


@pytest.mark.parametrize("options", BACKENDS, ids=str)
def test_closed_forms(options):
    hits = rt.Intersector(shapes(), **options).intersect(
        np.array([[0, 0, 0], [0, 1, 0], [4.5, 0.5, 0], [0, 0, 0], [0, 0, 0]], dtype=np.float64),
        np.array([[0, 0, -1], [0, 0, -1], [0, 0, -1], [0, -1, 0], [0, 1, 0]], dtype=np.float64))
    t = hits["t_hit"]
    # sphere: t = 10 - 2 on the axis; off axis by 1, t = 10 - sqrt(4 - 1)
    assert t[0] == pytest.approx(8.0, rel=1e-6)
    assert t[1] == pytest.approx(10 - np.sqrt(3.0), rel=1e-6)
    assert hits["primitive_normals"][0] == pytest.approx([0, 0, 1], abs=1e-6)
    assert hits["primitive_normals"][1] == pytest.approx([0, 0.5, np.sqrt(3) / 2], abs=1e-6)
    # triangle: barycentrics of vertices 1 and 2 at (4.5, 0.5) are (0.25, 0.25)
    assert t[2] == pytest.approx(3.0, rel=1e-6)
    assert hits["primitive_uvs"][2] == pytest.approx([0.25, 0.25], abs=1e-6)
    assert abs(hits["primitive_normals"][2][2]) == pytest.approx(1.0, abs=1e-6)
    assert t[3] == pytest.approx(5.0, rel=1e-6)  # the plane
    assert np.isinf(t[4])  # nothing above
    assert hits["geometry_ids"].tolist() == [0, 0, 1, 2, MISS]
    assert hits["primitive_ids"][4] == MISS
    assert hits["t_hit"].dtype == np.float32 and hits["geometry_ids"].dtype == np.uint32


def test_tnear_and_tfar():
    scene_rays = rt.Intersector(shapes())
    o = np.zeros((3, 3))
    d = np.tile([0.0, 0.0, -1.0], (3, 1))
    hits = scene_rays.intersect(o, d, tnear=np.array([0.0, 9.0, 0.0]), tfar=np.array([np.inf, np.inf, 7.0]))
    t = hits["t_hit"]
    assert t[0] == pytest.approx(8.0)
    assert t[1] == pytest.approx(12.0, rel=1e-6)  # from inside the sphere: its far side
    assert np.isinf(t[2])  # the sphere lies beyond tfar
    assert scene_rays.occluded(o, d, tfar=7.0).tolist() == [False] * 3
    assert scene_rays.occluded(o, d, tfar=8.5).tolist() == [True] * 3


def test_float32_and_float64_rays_agree():
    i = rt.Intersector(shapes())
    rng = np.random.default_rng(1)
    o = rng.uniform(-1, 1, (1000, 3))
    d = rng.normal(size=(1000, 3))
    a = i.intersect(o.astype(np.float32), d.astype(np.float32))
    b = i.intersect(o, d)
    assert np.array_equal(a["t_hit"], b["t_hit"])  # both round to the float rays the backend takes
    assert np.array_equal(a["geometry_ids"], b["geometry_ids"])
    strided = np.asfortranarray(o)  # any strides
    assert np.array_equal(i.intersect(strided, d)["t_hit"], b["t_hit"])


def random_rays(n, seed):
    rng = np.random.default_rng(seed)
    origins = rng.uniform(-3, 3, (n, 3))
    targets = rng.uniform(-1, 1, (n, 3))
    return origins, targets - origins


def test_backends_agree_with_the_double_precision_judge():
    scene = rt.load(ROOT / "scenes/models/spot/spot_triangulated.obj")
    o, d = random_rays(20000, 2)
    judge = rt.Intersector(scene, backend="naive", precision="double").intersect(o, d)
    hit = judge["geometry_ids"] != MISS
    assert 0.2 < hit.mean() < 0.95, "the rays must both hit and miss the model"
    for options in ({"backend": "embree"}, {"backend": "naive"}, {"backend": "embree", "threads": 1}):
        got = rt.Intersector(scene, **options).intersect(o, d)
        same = got["geometry_ids"] == judge["geometry_ids"]
        # Ties at shared edges aside, both find the same surfaces at the same t (float rounding).
        assert same.mean() > 0.999, options
        both = same & hit
        assert np.allclose(got["t_hit"][both], judge["t_hit"][both], rtol=1e-5, atol=1e-6), options
        agree = got["primitive_ids"][both] == judge["primitive_ids"][both]
        assert agree.mean() > 0.999, options


def test_occluded_is_a_hit_before_tfar():
    scene = rt.load(ROOT / "scenes/models/spot/spot_triangulated.obj")
    o, d = random_rays(5000, 3)
    i = rt.Intersector(scene)
    t = i.intersect(o, d)["t_hit"]
    blocked = i.occluded(o, d, tfar=1.0)
    clear = np.abs(t - 1.0) > 1e-4  # not at the segment's end
    assert np.array_equal(blocked[clear], (t < 1.0)[clear])
    trans = i.transmittance(o, d, tfar=1.0)
    assert trans.shape == (5000, 3) and np.array_equal(trans[blocked], np.zeros((blocked.sum(), 3)))


def test_translucent_surfaces_pass_light():
    scene = rt.load(ROOT / "scenes/tests/translucent-quad.json")
    i = rt.Intersector(scene)
    o = np.array([[0.0, 5.0, 0.0]])
    d = np.array([[0.0, -1.0, 0.0]])
    t = i.transmittance(o, d, tfar=4.0)  # through the glass quad at y = 2, not to the floor
    glass = next(m for m in scene.materials if m["name"] == "glass")
    assert t[0] == pytest.approx(glass["transmit"])
    assert i.occluded(o, d, tfar=4.0).tolist() == [False]
    assert i.occluded(o, d).tolist() == [True]  # the opaque floor


@pytest.mark.parametrize("origins,directions,error,message", [
    ([[0, 0, np.nan]], [[0, 0, -1]], ValueError, "origins: row 0 is not finite"),
    ([[0, 0, 0], [0, 0, 0]], [[0, 0, -1], [0, 0, 0]], ValueError, "directions: row 1 is zero"),
    ([[0, 0, 0], [0, 0, 1e19]], [[0, 0, -1]] * 2, ValueError, "row 1 .*range"),
    ([[0, 0, 0, 0]], [[0, 0, -1]], ValueError, r"origins: expected shape \(N, 3\)"),
    ([[0, 0, 0]], [[0, 0, -1], [0, 0, -1]], ValueError, r"directions: expected shape \(1, 3\)"),
    (np.zeros((1, 3), dtype=np.int64), [[0, 0, -1]], TypeError, "float32 or float64"),
])
def test_bad_rays_name_the_first_bad_row(origins, directions, error, message):
    i = rt.Intersector(shapes())
    with pytest.raises(error, match=message):
        i.intersect(np.asarray(origins, dtype=getattr(origins, "dtype", np.float64)),
                    np.asarray(directions, dtype=np.float64))


def test_bad_segments():
    i = rt.Intersector(shapes())
    o, d = np.zeros((2, 3)), np.tile([0.0, 0.0, -1.0], (2, 1))
    with pytest.raises(ValueError, match="tnear: row 1"):
        i.intersect(o, d, tnear=np.array([0.0, -1.0]))
    with pytest.raises(ValueError, match="tfar: row 0"):
        i.intersect(o, d, tfar=np.array([0.0, 1.0]))


def test_intersector_keywords():
    with pytest.raises(ValueError, match="tri_test applies to backend='naive'"):
        rt.Intersector(shapes(), tri_test="watertight")
    with pytest.raises(TypeError, match="'speed'"):
        rt.Intersector(shapes(), speed=3)
    assert rt.Intersector(shapes(), backend="naive").stats["backend"] == "naive"


def test_an_intersector_needs_a_scene():
    for not_a_scene in (None, "scenes/whitted.json", 3):
        with pytest.raises(TypeError, match="rt.Scene"):
            rt.Intersector(not_a_scene)


def test_the_callers_floating_point_modes_are_kept():
    import sys
    i = rt.Intersector(shapes(), threads=1)
    i.intersect(np.zeros((3, 3)), np.tile([0.0, 0.0, -1.0], (3, 1)))
    i.occluded(np.zeros((3, 3)), np.tile([0.0, 0.0, -1.0], (3, 1)))
    # flush-to-zero left on would make the smallest normal double's half 0
    assert sys.float_info.min / 2 > 0.0
    assert np.float32(1e-38) / np.float32(10) > 0


def test_directions_too_small_for_float_and_far_tnear():
    i = rt.Intersector(shapes())
    # a denormal float direction (zero to the traversal's denormals-are-zero mode)
    with pytest.raises(ValueError, match="directions: row 0 is zero"):
        i.intersect(np.zeros((1, 3), dtype=np.float32), np.array([[0, 0, -1e-40]], dtype=np.float32))
    with pytest.raises(ValueError, match="directions: row 0 is zero once rounded to float"):
        i.intersect(np.zeros((1, 3)), np.array([[0, 0, -1e-50]]))
    with pytest.raises(ValueError, match="tnear: row 0 is beyond float's range"):
        i.intersect(np.zeros((1, 3)), np.array([[0, 0, -1e-30]]), tnear=np.array([1e39]))


def test_a_large_batch_is_split_into_blocks_alike_on_any_thread_count():
    scene = rt.load(ROOT / "scenes/models/spot/spot_triangulated.obj")
    o, d = random_rays(20000, 4)
    one = rt.Intersector(scene, threads=1).intersect(o, d, coherent=True)
    two = rt.Intersector(scene, threads=2).intersect(o, d, coherent=True)
    for key in one:
        assert np.array_equal(one[key], two[key]), key
