"""rt, a Whitted ray tracer on Embree, from Python.

    import rt
    scene = rt.load("scenes/whitted.json")
    result = rt.render(scene, width=320, height=240)
    result.image            # H×W×3 float32 linear radiance, a view of the framebuffer
    rt.save(result, "out/whitted.exr")

Bad input raises rt.SceneError (a ValueError) carrying the command line's located message;
loader warnings are Python warnings (category rt.SceneWarning) and scene.warnings. docs/python.md
documents every function.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
import warnings as _warnings

from . import _rt
from ._rt import SceneError, to_srgb8

__version__ = _rt.__version__
SceneError.__module__ = "rt"
__all__ = ["Scene", "SceneError", "SceneWarning", "RenderResult", "Intersector", "load", "render",
           "trace_pixel", "save", "compare", "read_exr", "to_srgb8"]


class SceneWarning(UserWarning):
    """A loader's non-fatal finding (a dropped degenerate triangle, an unsupported glTF feature)."""


def _warn(scene: "Scene") -> None:
    seen: dict[str, int] = {}
    for w in scene.warnings:
        seen[w] = seen.get(w, 0) + 1
    for w, n in seen.items():
        _warnings.warn(w if n == 1 else f"{w} ({n} times)", SceneWarning, stacklevel=3)


def _jsonable(value):
    """Python objects of the scene format as JSON: numpy arrays and scalars as lists and numbers,
    paths as strings."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"{type(value).__name__} is not part of the scene format")


Scene = _rt.Scene


def _from_dict(description: dict, base_dir: str | os.PathLike = ".", *,
               allow_outside_paths: bool = False, max_texels: int | None = None) -> "Scene":
    """A scene from the JSON scene format as Python objects (docs/scene-format.md): the same
    defaults, validation and located messages ("<dict>: /camera/fov_y: ..."); relative `file`
    paths are taken from `base_dir` (the current folder by default) and must lie inside it
    unless allow_outside_paths."""
    if not isinstance(description, dict):
        raise TypeError(f"from_dict: expected a dict, got {type(description).__name__}")
    try:
        text = json.dumps(description, default=_jsonable, allow_nan=False)
    except ValueError as e:  # NaN or infinity: no JSON number spells them
        raise SceneError(f"<dict>: {e}: the scene format takes finite numbers only") from None
    folder = os.fspath(base_dir)
    scene = _rt.Scene._from_text(text, "<dict>", "" if folder == "." else folder,
                                 {"allow_outside_paths": allow_outside_paths,
                                  "max_texels": max_texels})
    _warn(scene)
    return scene


Scene.from_dict = staticmethod(_from_dict)


def load(path: str | os.PathLike, *, scene: int | None = None, camera: str | int | None = None,
         allow_outside_paths: bool = False, max_texels: int | None = None) -> Scene:
    """Loads a JSON scene, a glTF 2.0 model (.gltf, .glb) or an OBJ mesh, as `rt render` does.
    glTF only: `scene` (by index) and `camera` (by name or index). Raises SceneError."""
    s = _rt.Scene._load(os.fspath(path), {"scene": scene, "camera": camera,
                                           "allow_outside_paths": allow_outside_paths,
                                           "max_texels": max_texels})
    _warn(s)
    return s


class RenderResult:
    """A render: `image` (H×W×3 float32 linear radiance), `aovs` (name → array: "z" H×W, "n" and
    "albedo" H×W×3, "id" H×W uint32, strided views into one interleaved buffer) and `stats` (rays
    by kind, cuts, times). The arrays are views of the render's buffers: they keep it alive."""

    def __init__(self, core):
        self._core = core
        self._image = core.image
        self._aovs = core.aovs

    @property
    def image(self):
        """H×W×3 float32 linear radiance: a view of the render's framebuffer."""
        return self._image

    @property
    def aovs(self) -> dict:
        """The AOVs asked for: "z" (H×W), "n" and "albedo" (H×W×3), "id" (H×W uint32)."""
        return self._aovs

    @property
    def stats(self) -> dict:
        """Rays by kind, cuts, build and render seconds, Mrays/s, the backend's figures."""
        return self._core.stats

    @property
    def width(self) -> int:
        return self._core.width

    @property
    def height(self) -> int:
        return self._core.height

    def _repr_png_(self) -> bytes:
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "render.png")
            _rt._save_array(self.image, path, False)
            with open(path, "rb") as f:
                return f.read()

    def __repr__(self) -> str:
        rays = self.stats["rays"]["total"]
        return (f"<rt.RenderResult {self.width}x{self.height}, {rays} rays in "
                f"{self.stats['render_seconds']:.3f} s>")


def render(scene: Scene, *, width: int | None = None, height: int | None = None,
           spp: int | None = None, aa: str | None = None, aa_threshold: float | None = None,
           aa_depth: int | None = None, max_depth: int | None = None,
           min_weight: float | None = None, ray_budget: int | None = None,
           exposure: float | None = None, texture_filter: str | None = None,
           ray_offset: str | None = None,
           ray_epsilon: float | None = None, eye_light: bool = False,
           aov: list[str] | str | None = None, crop: tuple[int, int, int, int] | None = None,
           backend: str = "embree", sphere_test: str | None = None,
           cylinder_test: str | None = None, tri_test: str | None = None,
           precision: str | None = None, embree_quality: str | None = None,
           embree_robust: bool | None = None, packets: bool | None = None,
           threads: int | None = None) -> RenderResult:
    """Renders `scene` as `rt render` does; each keyword is that command's option of the same
    name (--max-depth is max_depth, --eye-light is eye_light=True, --embree-fast is
    embree_robust=False, --packets on|off is packets=True|False) and is checked the same way.
    The scene's own settings are kept for a keyword left as None, and put back afterwards.
    The GIL is released while rendering, on `threads` threads of a TBB arena of this render's
    own (every core by default); Ctrl-C raises KeyboardInterrupt within about one tile's time."""
    if not isinstance(scene, Scene):
        raise TypeError(f"render: expected an rt.Scene, got {type(scene).__name__}")
    options = {k: v for k, v in locals().items() if k != "scene" and v is not None}
    if options.get("eye_light") is False:
        del options["eye_light"]
    return RenderResult(_rt._render(scene, options))


def trace_pixel(scene: Scene, x: int, y: int, *, eye_light: bool = False,
                backend: str = "embree", threads: int | None = None, **options) -> dict:
    """Pixel (x, y)'s centre ray and every ray it spawned, as `rt render --pixel x,y` prints them:
    {"value": (r, g, b), "rays": [{"kind", "depth", "origin", "direction", "hit", "object", "t",
    "weight", "contribution", ...}, ...]} in the order they were spawned. Takes render()'s
    keywords but aov and crop."""
    options.update(eye_light=eye_light, backend=backend, threads=threads)
    if not eye_light:
        del options["eye_light"]
    return _rt._trace_pixel(scene, x, y, {k: v for k, v in options.items() if v is not None})


def save(image, path: str | os.PathLike, *, exr_half: bool = False) -> None:
    """Writes a RenderResult (with its AOVs, into an EXR) or an H×W×3 float32 array to a .png
    (8-bit sRGB) or .exr (linear float, or half with exr_half) file, as `rt render -o` does:
    atomically, never leaving a partial file, never replacing a file the scene was read from."""
    if isinstance(image, RenderResult):
        _rt._save_result(image._core, os.fspath(path), exr_half)
    else:
        _rt._save_array(image, os.fspath(path), exr_half)


def compare(image, reference, *, tolerance: float = 0.0) -> dict:
    """`rt render --compare`: an image (array or RenderResult) against a reference (an EXR path or
    an array). Returns rmse, max_abs, worst (x, y), pixels_over and fraction_over the tolerance,
    and the CLI's one-line summary as "line"."""
    if isinstance(image, RenderResult):
        image = image.image
    name = os.fspath(reference) if isinstance(reference, (str, os.PathLike)) else ""
    return _rt._compare(image, reference, float(tolerance), name)


def read_exr(path: str | os.PathLike):
    """An EXR's R, G and B channels as an H×W×3 float32 array, read as `rt render --compare`
    reads its reference."""
    return _rt.read_exr(os.fspath(path))


class Intersector(_rt.Intersector):
    """A scene's backend for ray batches of your own: rt.Intersector(scene, backend="embree" |
    "naive", tri_test=..., precision=..., threads=...). intersect(origins, directions, tnear=None,
    tfar=None) returns Open3D's cast_rays names: t_hit (inf for a miss), geometry_ids (the object's
    index in the scene file; 0xFFFFFFFF for a miss), primitive_ids, primitive_uvs (barycentrics of
    vertices 1 and 2 for triangles) and primitive_normals (unit geometric normals). occluded(...)
    is True behind an opaque surface; transmittance(...) gives the light that passes (N×3).
    Arrays are N×3 float32 or float64; a bad row raises ValueError naming it."""

    def __init__(self, scene: Scene, *, backend: str = "embree", **options):
        if not isinstance(scene, Scene):
            raise TypeError(f"Intersector: expected an rt.Scene, got {type(scene).__name__}")
        options["backend"] = backend
        super().__init__(scene, options)

    def intersect(self, origins, directions, tnear=None, tfar=None, *, coherent: bool = False):
        return super().intersect(origins, directions, _floats(tnear, origins),
                                 _floats(tfar, origins), coherent)

    def occluded(self, origins, directions, tnear=None, tfar=None):
        return super().occluded(origins, directions, _floats(tnear, origins),
                                _floats(tfar, origins))

    def transmittance(self, origins, directions, tnear=None, tfar=None):
        return super().transmittance(origins, directions, _floats(tnear, origins),
                                     _floats(tfar, origins))


def _floats(value, like):
    """A scalar tnear or tfar as one value per ray."""
    if value is None or hasattr(value, "shape"):
        return value
    import numpy
    return numpy.full(len(like), float(value))
