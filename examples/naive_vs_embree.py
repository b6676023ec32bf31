"""Naive against Embree, from Python: a notebook-style script, one cell per step.

    .venv/bin/python examples/naive_vs_embree.py [--quick] [--no-plot] [--out FILE.png]

It renders scenes/whitted.json, casts one camera's rays at tessellated spheres of 80 to 20,480
triangles through Embree and through the naive intersector (every ray against every triangle),
and measures the time per ray of each; then it casts the same rays through every triangle test of
the naive backend and counts how often each disagrees with the double-precision watertight test
(the judge). The chart (examples/naive_vs_embree.png, needs matplotlib) shows the render, time
against triangle count, and error against method."""
import argparse
import time

import numpy as np

import rt

# %% The render, through the Python API: a numpy array of linear radiance.
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="smaller images and meshes (a test)")
parser.add_argument("--no-plot", action="store_true", help="figures only, no chart")
parser.add_argument("--out", default="examples/naive_vs_embree.png")
args = parser.parse_args()
width, height = (64, 48) if args.quick else (320, 240)
whitted = rt.render(rt.load("scenes/whitted.json"), width=width, height=height, spp=4)
print(f"whitted.json: {whitted.stats['rays']['total']} rays in {whitted.stats['render_seconds']:.3f} s")


# %% The camera's rays: a pinhole through each pixel's centre, as rt's camera makes them.
def camera_rays(camera, w, h):
    eye, target, up = (np.array(camera[k], dtype=np.float64) for k in ("from", "to", "up"))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    half = np.tan(np.radians(camera["fov_y"]) / 2)
    x = (2 * (np.arange(w) + 0.5) / w - 1) * half * w / h
    y = (1 - 2 * (np.arange(h) + 0.5) / h) * half
    xx, yy = np.meshgrid(x, y)
    d = forward + xx[..., None] * right + yy[..., None] * true_up
    return np.broadcast_to(eye, d.shape).reshape(-1, 3), d.reshape(-1, 3)


# %% Spheres of more and more triangles (an icosahedron, each face split in four per level).
def icosphere(level):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    vertices = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in v]
    for _ in range(level):
        middle, faces = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                middle[key] = len(vertices) - 1
            return middle[key]
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = faces
    return np.array(vertices), np.array(f)


def sphere_scene(level):
    vertices, faces = icosphere(level)
    return rt.Scene.from_dict({
        "camera": {"from": [0, 0, 3], "to": [0, 0, 0]},
        "lights": [{"type": "point", "position": [2, 2, 3]}],
        "objects": [{"type": "triangles", "vertices": vertices, "indices": faces}]})


def seconds_per_ray(intersector, origins, directions, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        intersector.intersect(origins, directions)
        times.append(time.perf_counter() - start)
    return float(np.median(times)) / len(origins)


# %% Time per ray against triangle count: Embree's BVH against every ray tested with every triangle.
levels = range(1, 4) if args.quick else range(1, 6)
camera = {"from": [0, 0, 3], "to": [0, 0, 0], "up": [0, 1, 0], "fov_y": 45}
origins, directions = camera_rays(camera, 48 if args.quick else 160, 36 if args.quick else 120)
triangles, embree_ns, naive_ns = [], [], []
for level in levels:
    scene = sphere_scene(level)
    triangles.append(scene.counts["triangles"])
    embree_ns.append(1e9 * seconds_per_ray(rt.Intersector(scene, threads=1), origins, directions, 5))
    naive_ns.append(1e9 * seconds_per_ray(rt.Intersector(scene, backend="naive", threads=1),
                                          origins, directions, 1 if level > 3 else 3))
    print(f"{triangles[-1]:6d} triangles: Embree {embree_ns[-1]:8.1f} ns/ray, naive {naive_ns[-1]:10.1f} ns/ray")

# %% Error against method: each triangle test against the double-precision watertight judge, on
# rays aimed at the mesh's shared edges, with the mesh 4,000 units from the origin so that float
# rounding is coarse there: how often a test misses a closed mesh the judge hits (a leak through
# an edge), and how far its t lies from the judge's.
vertices, faces = icosphere(3)
offset = np.array([4000.0, 0.0, 0.0])
far = rt.Scene.from_dict({"objects": [{"type": "triangles", "vertices": vertices + offset,
                                        "indices": faces}],
                          "lights": [{"type": "point", "position": [4000, 5, 5]}]})
rng = np.random.default_rng(5)
n = 5000 if args.quick else 40000
edge = faces[rng.integers(len(faces), size=n)]
s = rng.uniform(0, 1, (n, 1))
points = s * vertices[edge[:, 0]] + (1 - s) * vertices[edge[:, 1]]  # on an edge, to rounding
# eyes in front of each edge (no grazing silhouette rays, whose answer is a matter of rounding)
eye = points / np.linalg.norm(points, axis=1, keepdims=True) + 0.1 * rng.normal(size=(n, 3))
eye = 3 * eye / np.linalg.norm(eye, axis=1, keepdims=True)
origins, directions = eye + offset, points - eye
judge = rt.Intersector(far, backend="naive", precision="double").intersect(origins, directions)
hit = np.isfinite(judge["t_hit"])
tests = ["inside-outside", "barycentric", "projection", "moller-trumbore", "moller-trumbore-eps",
         "watertight"]
leak, t_error = {}, {}
for name in tests + ["embree"]:
    options = {"backend": "embree"} if name == "embree" else {"backend": "naive", "tri_test": name}
    got = rt.Intersector(far, **options).intersect(origins, directions)
    leak[name] = float((np.isinf(got["t_hit"]) & hit).mean())
    both = hit & np.isfinite(got["t_hit"])
    t_error[name] = float(np.percentile(np.abs(got["t_hit"][both] - judge["t_hit"][both])
                                        / judge["t_hit"][both], 99))
    print(f"{name:20s} leaks {leak[name] * 100:7.3f}% of the edge rays, "
          f"99th percentile |t - t_judge| / t {t_error[name]:.1e}")

# %% The chart.
if not args.no_plot:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    axes[0].imshow(rt.to_srgb8(whitted.image))
    axes[0].set_title(f"whitted.json, rt.render {width}x{height}, 4 spp")
    axes[0].axis("off")
    axes[1].loglog(triangles, naive_ns, "o-", label="naive (every triangle)")
    axes[1].loglog(triangles, embree_ns, "s-", label="Embree BVH")
    axes[1].set_xlabel("triangles")
    axes[1].set_ylabel("ns per camera ray (1 thread, median)")
    axes[1].set_title("time against triangle count")
    axes[1].legend()
    axes[1].grid(True, which="both", alpha=0.3)
    names = list(leak)
    axes[2].barh(names, [100 * leak[k] for k in names])
    for row, k in enumerate(names):
        axes[2].text(0, row, f"  99th percentile t error {t_error[k]:.0e}", va="center")
    axes[2].set_xlabel("% of edge rays that leak (the double judge hits)")
    axes[2].set_title(f"error against method: {n:,} edge rays, 4,000 out", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
