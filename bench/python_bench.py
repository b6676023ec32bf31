#!/usr/bin/env python3
"""The Python module's overhead and its peers (make bench): writes bench/results/python.md and
python.json.

    bench/python_bench.py RT VENV_PYTHON PEER_PYTHON INTERSECT_BENCH MESH_JSON RESULTS [--rounds 5]

- rt.render against `rt render` (the CLI's build and render seconds from --stats; loading is not
  counted on either side), warm, on whitted.json and the 1M-triangle mesh: medians of interleaved
  rounds, goal at most 3% slower.
- Intersector.intersect on 1M random rays against the same rays through intersectBatch from C++
  in one call (rt_intersect_bench), one thread: goal at least 90% of its throughput.
- The Python peers on the same mesh and rays, one thread: Open3D's RaycastingScene (open3d-cpu)
  and embreex (trimesh's Embree backend), in PEER_PYTHON's environment (make bench makes it);
  1024x768 coherent camera rays (goal: rt at least 2x both) and the random rays (faster than both).
- What position-independent stages cost the CLI (--pic-rt: rt built as the module's stages are,
  -fPIC, hidden symbols, -fno-semantic-interposition), render seconds on one thread, interleaved:
  the CLI keeps its own non-PIC build when that is above 1%.
- Zero copy: peak RSS of a 3840x2160 render from Python against the CLI's (goal: at most one
  framebuffer, 3840*2160*12 bytes, above it). The CLI also writes the EXR, as a user would.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RANDOM_RAYS = 1_000_000
CAMERA = (1024, 768)


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))}: exit {p.returncode}\n{p.stderr}")
    return p.stdout


def cli_seconds(rt, scene, tmp):
    stats = os.path.join(tmp, "stats.json")
    run([rt, "render", scene, "-q", "-o", os.path.join(tmp, "cli.png"), "--stats", stats])
    s = json.load(open(stats))
    return s["seconds"]["bvh_build"] + s["seconds"]["render"]


# A Python process kept warm: it loads each scene once and then answers "render NAME" lines with
# the seconds rt.render took.
WARM = textwrap.dedent("""
    import sys, time, warnings
    import rt
    warnings.simplefilter("ignore")
    scenes = {}
    for line in sys.stdin:
        name = line.strip()
        if name not in scenes:
            scenes[name] = rt.load(name)
        start = time.perf_counter()
        rt.render(scenes[name])
        print(time.perf_counter() - start, flush=True)
""")


def render_overhead(rt, venv_python, scenes, rounds):
    rows = []
    warm = subprocess.Popen([venv_python, "-c", WARM], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True)
    with tempfile.TemporaryDirectory() as tmp:
        for scene in scenes:
            warm.stdin.write(scene + "\n")  # a first, unmeasured render of each: loading, caches
            warm.stdin.flush()
            warm.stdout.readline()
            cli_seconds(rt, scene, tmp)
            py, cli = [], []
            for _ in range(rounds):
                cli.append(cli_seconds(rt, scene, tmp))
                warm.stdin.write(scene + "\n")
                warm.stdin.flush()
                py.append(float(warm.stdout.readline()))
            ratios = sorted(p / c for p, c in zip(py, cli))
            rows.append({"scene": scene, "cli_s": statistics.median(cli), "python_s": statistics.median(py),
                         "ratio_median": statistics.median(ratios), "ratio_min": ratios[0],
                         "ratio_max": ratios[-1]})
    warm.stdin.close()
    warm.wait()
    return rows


def pic_cost(rt, pic_rt, mesh_json, rounds, tmp):
    rows = []
    for scene, extra in [(os.path.join(ROOT, "scenes", "whitted.json"), []),
                         (os.path.join(ROOT, "scenes", "shapes.json"), []),
                         (mesh_json, ["--width", "1024", "--height", "768"])]:
        def seconds(binary):
            stats = os.path.join(tmp, "pic.json")
            run([binary, "render", scene, "-q", "--threads", "1", "-o", os.path.join(tmp, "pic.png"),
                 "--stats", stats, *extra])
            return json.load(open(stats))["seconds"]["render"]
        ratios = sorted(seconds(pic_rt) / seconds(rt) for _ in range(rounds))
        rows.append({"scene": os.path.basename(scene), "median": statistics.median(ratios),
                     "min": ratios[0], "max": ratios[-1]})
    return rows


def read_obj(path):
    import numpy as np
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vertices.append(line[2:])
            elif line.startswith("f "):
                faces.append(line[2:])
    v = np.array(" ".join(vertices).split(), dtype=np.float32).reshape(-1, 3)
    t = np.array(" ".join(faces).split(), dtype=np.int64).reshape(-1, 3) - 1
    return v, t.astype(np.uint32)


def camera_rays(camera, w, h, blocks):
    """Pixel-centre rays of a pinhole camera, row by row or (blocks) in the renderer's order of
    4x4 pixel blocks within 16x16 tiles."""
    import numpy as np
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
    if blocks:  # (tile row, tile col, block row, block col, y, x) for 16x16 tiles of 4x4 blocks
        d = d.reshape(h // 16, 4, 4, w // 16, 4, 4, 3).transpose(0, 3, 1, 4, 2, 5, 6)
    d = d.reshape(-1, 3)
    return np.broadcast_to(eye, d.shape).copy(), d


RT_RAYS = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    import rt
    scene_path, rays_path, coherent = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
    rays = np.fromfile(rays_path, dtype=np.float32).reshape(-1, 6)
    o, d = rays[:, :3], rays[:, 3:]
    robust = sys.argv[5] == "1"
    i = rt.Intersector(rt.load(scene_path), threads=1, embree_robust=robust)
    i.intersect(o[:1000], d[:1000])
    times = []
    for _ in range(int(sys.argv[4])):
        start = time.perf_counter()
        hits = i.intersect(o, d, coherent=coherent)
        times.append(time.perf_counter() - start)
    print(json.dumps({"median": sorted(times)[len(times) // 2], "seconds": times,
                      "hits": int(np.isfinite(hits["t_hit"]).sum())}))
""")

PEERS = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    obj, rays_path, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
    sys.path.insert(0, sys.argv[4])
    from python_bench import read_obj
    v, t = read_obj(obj)
    rays = np.fromfile(rays_path, dtype=np.float32).reshape(-1, 6)
    out = {}
    import open3d as o3d
    scene = o3d.t.geometry.RaycastingScene(nthreads=1)
    scene.add_triangles(o3d.core.Tensor(v), o3d.core.Tensor(t))
    tensor = o3d.core.Tensor(rays)
    scene.cast_rays(tensor[:1000], nthreads=1)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        r = scene.cast_rays(tensor, nthreads=1)
        times.append(time.perf_counter() - start)
    out["open3d"] = {"median": sorted(times)[len(times) // 2], "seconds": times,
                     "hits": int(np.isfinite(r["t_hit"].numpy()).sum()),
                     "version": o3d.__version__}
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh
    import embreex
    es = rtcs.EmbreeScene()
    TriangleMesh(es, v[t])
    o, d = rays[:, :3].copy(), rays[:, 3:].copy()
    es.run(o[:1000], d[:1000], output=1)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        r = es.run(o, d, output=1)
        times.append(time.perf_counter() - start)
    out["embreex"] = {"median": sorted(times)[len(times) // 2], "seconds": times,
                      "hits": int((r["geomID"] >= 0).sum()),
                      "version": getattr(embreex, "__version__", "?")}
    print(json.dumps(out))
""")


def ray_throughput(venv_python, peer_python, intersect_bench, mesh_json, rounds, tmp):
    """Each round runs the C++ call, rt.Intersector and the peers in turn (three calls each, their
    median), so that the machine's drift falls on all alike; the figures are medians over rounds
    and the ratios medians of each round's pair."""
    import numpy as np
    mesh_obj = os.path.join(os.path.dirname(mesh_json), "mesh1m.obj")
    camera = json.load(open(mesh_json))["camera"]
    rng = np.random.default_rng(11)
    sets = {"random": (rng.uniform(-1.5, 1.5, (RANDOM_RAYS, 3)), rng.normal(size=(RANDOM_RAYS, 3)),
                       False),
            "camera": camera_rays(camera, *CAMERA, blocks=True) + (True,)}
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    for name, (o, d, coherent) in sets.items():
        path = os.path.join(tmp, f"{name}.f32")
        np.hstack([o, d]).astype(np.float32).tofile(path)
        n = len(o)
        flag = ["--coherent"] if coherent else []
        per_round = []
        for _ in range(rounds):
            cpp = json.loads(run([intersect_bench, "--scene", mesh_json, "--rays", path, "--repeats",
                                  "3", *flag]))
            py = json.loads(run([venv_python, "-c", RT_RAYS, mesh_json, path,
                                 "1" if coherent else "0", "3", "1"]))
            fast = json.loads(run([venv_python, "-c", RT_RAYS, mesh_json, path,
                                   "1" if coherent else "0", "3", "0"]))
            peers = json.loads(run([peer_python, "-c", PEERS, mesh_obj, path, "3", here]))
            per_round.append({"cpp": n / cpp["median"] / 1e6, "python": n / py["median"] / 1e6,
                              "fast": n / fast["median"] / 1e6,
                              "open3d": n / peers["open3d"]["median"] / 1e6,
                              "embreex": n / peers["embreex"]["median"] / 1e6,
                              "hits": (py["hits"], cpp["hits"], peers["open3d"]["hits"],
                                       peers["embreex"]["hits"]),
                              "versions": (peers["open3d"]["version"], peers["embreex"]["version"])})
        med = lambda key: statistics.median(r[key] for r in per_round)
        ratio = lambda a, b: statistics.median(r[a] / r[b] for r in per_round)
        hits = per_round[0]["hits"]
        rows.append({"rays": name, "n": n, "rounds": rounds,
                     "cpp_mrays": med("cpp"), "python_mrays": med("python"),
                     "fast_mrays": med("fast"), "fast_over_open3d": ratio("fast", "open3d"),
                     "fast_over_embreex": ratio("fast", "embreex"),
                     "open3d_mrays": med("open3d"), "embreex_mrays": med("embreex"),
                     "python_over_cpp": ratio("python", "cpp"),
                     "over_open3d": ratio("python", "open3d"),
                     "over_embreex": ratio("python", "embreex"),
                     "hits": hits[0], "cpp_hits": hits[1], "open3d_hits": hits[2],
                     "embreex_hits": hits[3], "open3d_version": per_round[0]["versions"][0],
                     "embreex_version": per_round[0]["versions"][1]})
    return rows


# The peak of the Python process itself: VmHWM (this process's own high-water mark; getrusage's
# ru_maxrss would carry the launcher's over fork and exec).
PEAK = textwrap.dedent("""
    import sys, warnings
    import rt
    def hwm():
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    warnings.simplefilter("ignore")
    scene = rt.load(sys.argv[1])
    before = hwm()
    result = rt.render(scene, width=3840, height=2160)
    print(before, hwm())
""")


def peak_rss(rt, venv_python, scene, tmp):
    """Run first, while this process is small: the CLI's getrusage figure includes the launcher's
    high-water mark (inherited over fork and exec), which must stay below rt's own."""
    stats = os.path.join(tmp, "peak.json")
    run([rt, "render", scene, "-q", "--width", "3840", "--height", "2160", "-o",
         os.path.join(tmp, "peak.exr"), "--stats", stats])
    cli = json.load(open(stats))["memory"]["peak_rss_bytes"]
    before, after = map(int, run([venv_python, "-c", PEAK, scene]).split())
    return {"cli_peak": cli, "python_before_render": before, "python_peak": after,
            "framebuffer": 3840 * 2160 * 12}


def machine():
    """The CPU, its core count and whether it has AVX-512 (Embree's native 16-wide packets)."""
    model, avx512 = "?", False
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name") and model == "?":
                model = line.split(":", 1)[1].strip()
            if line.startswith("flags"):
                avx512 = avx512 or " avx512f" in line
    return f"{model}, {os.cpu_count()} logical cores, AVX-512 {'yes' if avx512 else 'no'}"


def write(results, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "python.json"), "w") as f:
        json.dump(results, f, indent=1)
    lines = ["# The Python module against the CLI and the Python peers", "",
             "Written by bench/python_bench.py (make bench); one thread for ray batches, every core",
             "for renders; medians of interleaved rounds.", "", f"Machine: {machine()}.", "",
             "## rt.render against rt render (build + render seconds, warm)", "",
             "| scene | rt render (s) | rt.render (s) | ratio median (min-max) | goal |",
             "|---|---|---|---|---|"]
    for r in results["render"]:
        lines.append(f"| {os.path.basename(r['scene'])} | {r['cli_s']:.4f} | {r['python_s']:.4f} | "
                     f"{r['ratio_median']:.3f} ({r['ratio_min']:.3f}-{r['ratio_max']:.3f}) | <= 1.03 |")
    lines += ["", "## Ray batches on the 1M-triangle mesh, one thread (Mrays/s)", "",
              "| rays | C++ intersectBatch | rt.Intersector | Python / C++ | Open3D | embreex | "
              "rt / Open3D | rt / embreex |", "|---|---|---|---|---|---|---|---|"]
    for r in results["rays"]:
        lines.append(
            f"| {r['rays']} ({r['n']:,}) | {r['cpp_mrays']:.2f} | {r['python_mrays']:.2f} | "
            f"{r['python_over_cpp']:.3f} | {r['open3d_mrays']:.2f} | "
            f"{r['embreex_mrays']:.2f} | {r['over_open3d']:.2f} | {r['over_embreex']:.2f} |")
    lines += ["", "rt's default is Embree's robust traversal (no leaks through shared edges); with "
              "embree_robust=False (as --embree-fast):", "",
              "| rays | rt.Intersector, fast (Mrays/s) | rt / Open3D | rt / embreex |",
              "|---|---|---|---|"]
    for r in results["rays"]:
        lines.append(f"| {r['rays']} | {r['fast_mrays']:.2f} | {r['fast_over_open3d']:.2f} | "
                     f"{r['fast_over_embreex']:.2f} |")
    r0 = results["rays"][0]
    lines += ["", f"Open3D {r0['open3d_version']}, embreex {r0['embreex_version']}; "
              f"{r0['rounds']} rounds of three calls each.", "", "Hits found (the same rays): " + "; ".join(
        f"{r['rays']}: rt {r['hits']:,}, C++ {r['cpp_hits']:,}, Open3D {r['open3d_hits']:,}, "
        f"embreex {r['embreex_hits']:,}" for r in results["rays"]),
        "", "Goals: Python at least 0.90 of C++; on camera rays rt at least 2x both peers, on "
        "random rays faster than both. Camera rays go to rt in the renderer's 4x4-block order "
        "with coherent=True (16-wide packets); the peers get the same rays.", ""]
    if results.get("pic"):
        lines += ["## What position-independent stages cost the CLI", "",
                  "rt built as the module's stages are (-fPIC, hidden symbols, "
                  "-fno-semantic-interposition) against rt, render seconds on one thread, "
                  "interleaved:", "", "| scene | PIC / non-PIC median (min-max) |", "|---|---|"]
        for r in results["pic"]:
            lines.append(f"| {r['scene']} | {r['median']:.3f} ({r['min']:.3f}-{r['max']:.3f}) |")
        lines += ["", "The CLI keeps its own non-PIC build (build/), the module its PIC one "
                  "(build-python/). Plain -fPIC with default visibility cost the CLI 0.8-1.8% "
                  "(measured by hand, 11 interleaved rounds); these flags bring it under 1%.", ""]
    p = results["peak"]
    mb = 1 / (1 << 20)
    lines += ["## Zero copy: peak RSS of a 3840x2160 render of whitted.json", "",
              f"- rt render: {p['cli_peak'] * mb:.1f} MiB",
              f"- Python: {p['python_peak'] * mb:.1f} MiB ({p['python_before_render'] * mb:.1f} MiB "
              f"after importing rt and loading the scene)",
              f"- difference {(p['python_peak'] - p['cli_peak']) * mb:.1f} MiB; one framebuffer is "
              f"{p['framebuffer'] * mb:.1f} MiB (the goal's bound)", ""]
    with open(os.path.join(out_dir, "python.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("rt", "venv_python", "peer_python", "intersect_bench", "mesh_json", "results"):
        a.add_argument(name)
    a.add_argument("--rounds", type=int, default=7)
    a.add_argument("--pic-rt", help="rt built position-independent, for what PIC costs the CLI")
    args = a.parse_args()
    whitted = os.path.join(ROOT, "scenes", "whitted.json")
    with tempfile.TemporaryDirectory() as tmp:
        results = {"peak": peak_rss(args.rt, args.venv_python, whitted, tmp)}  # first: see there
        results["render"] = render_overhead(args.rt, args.venv_python, [whitted, args.mesh_json],
                                            args.rounds)
        results["rays"] = ray_throughput(args.venv_python, args.peer_python, args.intersect_bench,
                                         args.mesh_json, args.rounds, tmp)
        if args.pic_rt:
            results["pic"] = pic_cost(args.rt, args.pic_rt, args.mesh_json, 11, tmp)
    write(results, args.results)


if __name__ == "__main__":
    sys.exit(main())
