"""Type stubs of the package rt (docs/python.md)."""
import os
from typing import Any, Literal, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str
_Path = str | os.PathLike[str]
_Vec3 = list[float]
_Rays = npt.NDArray[np.float32] | npt.NDArray[np.float64]
_Floats = npt.NDArray[np.float32] | npt.NDArray[np.float64] | float | None

class SceneError(ValueError):
    """Bad input: the command line's message, one located error per line."""

class SceneWarning(UserWarning):
    """A loader's non-fatal finding."""

class Scene:
    """A loaded scene: rt.load(path) or rt.Scene.from_dict(d)."""

    @staticmethod
    def from_dict(description: dict[str, Any], base_dir: _Path = ".", *,
                  allow_outside_paths: bool = False, max_texels: int | None = None) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def origin(self) -> _Vec3: ...
    @property
    def camera(self) -> dict[str, Any]: ...
    @camera.setter
    def camera(self, changes: dict[str, Any]) -> None: ...
    @property
    def image(self) -> dict[str, Any]: ...
    @image.setter
    def image(self, changes: dict[str, Any]) -> None: ...
    @property
    def render_settings(self) -> dict[str, Any]: ...
    @render_settings.setter
    def render_settings(self, changes: dict[str, Any]) -> None: ...
    @property
    def lights(self) -> list[dict[str, Any]]: ...
    @property
    def materials(self) -> list[dict[str, Any]]: ...
    @property
    def counts(self) -> dict[str, int]: ...

class RenderStats(TypedDict):
    width: int
    height: int
    rays: dict[str, int]
    cut: dict[str, int]
    build_seconds: float
    render_seconds: float
    mrays_per_second: float
    backend: str
    acceleration_bytes: int
    primitive_tests: int
    threads: int

class RenderResult:
    @property
    def image(self) -> npt.NDArray[np.float32]: ...
    @property
    def aovs(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def stats(self) -> RenderStats: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def _repr_png_(self) -> bytes: ...

def load(path: _Path, *, scene: int | None = None, camera: str | int | None = None,
         allow_outside_paths: bool = False, max_texels: int | None = None) -> Scene: ...

def render(scene: Scene, *, width: int | None = None, height: int | None = None,
           spp: int | None = None, aa: Literal["stratified", "adaptive"] | None = None,
           aa_threshold: float | None = None, aa_depth: int | None = None,
           max_depth: int | None = None, min_weight: float | None = None,
           ray_budget: int | None = None, exposure: float | None = None,
           texture_filter: Literal["sampler", "mipmap", "off"] | None = None,
           ray_offset: Literal["error-bound", "epsilon", "ulp256"] | None = None,
           ray_epsilon: float | None = None, eye_light: bool = False,
           aov: Sequence[Literal["z", "n", "albedo", "id"]] | str | None = None,
           crop: tuple[int, int, int, int] | None = None,
           backend: Literal["embree", "naive"] = "embree",
           sphere_test: Literal["stable", "naive"] | None = None,
           cylinder_test: Literal["stable", "naive"] | None = None,
           tri_test: str | None = None, precision: Literal["float", "double"] | None = None,
           embree_quality: Literal["low", "medium", "high"] | None = None,
           embree_robust: bool | None = None, packets: bool | None = None,
           threads: int | None = None) -> RenderResult: ...

def trace_pixel(scene: Scene, x: int, y: int, *, eye_light: bool = False,
                backend: Literal["embree", "naive"] = "embree", threads: int | None = None,
                **options: Any) -> dict[str, Any]: ...

def save(image: RenderResult | npt.NDArray[np.float32], path: _Path, *,
         exr_half: bool = False) -> None: ...

def compare(image: RenderResult | npt.NDArray[np.float32],
            reference: _Path | npt.NDArray[np.float32], *,
            tolerance: float = 0.0) -> dict[str, Any]: ...

def read_exr(path: _Path) -> npt.NDArray[np.float32]: ...

def to_srgb8(image: npt.NDArray[np.float32], exposure: float = 0.0) -> npt.NDArray[np.uint8]: ...

class Hits(TypedDict):
    t_hit: npt.NDArray[np.float32]
    geometry_ids: npt.NDArray[np.uint32]
    primitive_ids: npt.NDArray[np.uint32]
    primitive_uvs: npt.NDArray[np.float32]
    primitive_normals: npt.NDArray[np.float32]

class Intersector:
    def __init__(self, scene: Scene, *, backend: Literal["embree", "naive"] = "embree",
                 tri_test: str | None = None, precision: Literal["float", "double"] | None = None,
                 sphere_test: Literal["stable", "naive"] | None = None,
                 cylinder_test: Literal["stable", "naive"] | None = None,
                 embree_quality: Literal["low", "medium", "high"] | None = None,
                 embree_robust: bool | None = None, packets: bool | None = None,
                 threads: int | None = None) -> None: ...
    def intersect(self, origins: _Rays, directions: _Rays, tnear: _Floats = None,
                  tfar: _Floats = None, *, coherent: bool = False) -> Hits: ...
    def occluded(self, origins: _Rays, directions: _Rays, tnear: _Floats = None,
                 tfar: _Floats = None) -> npt.NDArray[np.bool_]: ...
    def transmittance(self, origins: _Rays, directions: _Rays, tnear: _Floats = None,
                      tfar: _Floats = None) -> npt.NDArray[np.float32]: ...
    @property
    def stats(self) -> dict[str, Any]: ...
