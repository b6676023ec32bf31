#!/usr/bin/python3
"""Embree's own viewer tutorial (Debian's embree-tools) against rt on the same work: the
million-triangle OBJ that rt_gen_mesh writes, 640x480, the same camera, one camera ray per pixel
shaded k_d·|N·D| (no shadow or secondary rays), on 1 and 2 threads.

    viewer_peer.py RT_BINARY RT_PYTHON MESH_DIR OUT_DIR [OVERHEAD_BENCH]

MESH_DIR holds mesh1m.obj and mesh1m.json (the rt scene naming it: image size and camera are read
from it and passed to the viewer as --size, --vp, --vi, --vu, --fov). Writes OUT_DIR/peers_viewer.csv
(every run) and OUT_DIR/peers_viewer.md (medians, paired ratios with bootstrap 95% intervals).

The viewer: `viewer -i mesh1m.obj --size W H --vp … --vi … --vu … --fov F --threads N --benchmark 4 20
--legacy` renders 4 untimed frames (the first builds the BVH), then times 20, one rtcIntersect1 per
pixel, and prints BENCHMARK_RENDER_MRAYPS_AVG: its FilteredStatistics(0.5, 0), the mean of the
frames' Mrays/s once the slowest quarter (floor(0.25·20) = 5 frames) is dropped. rt is timed the
same way, warm, over the same frames and with the same statistic: RT_PYTHON (the Python with the rt
module) runs bench/peers/rt_warm_child.py, which loads the scene once, renders 4 untimed and 20
timed frames with --eye-light (Mrays/s of a frame: its rays over rt's render_seconds, the frame
without the BVH build), once with packets off (rtcIntersect1 per ray, as the viewer) and once with
packets on (4×4-pixel rtcIntersect16 packets, rt's default); the packet gain is their ratio. A cold
run of the command line (`rt render mesh1m.json --eye-light --stats`, one frame per process) is
reported beside them. With OVERHEAD_BENCH (rt_overhead_bench), each round also times bare
rtcIntersect16 on the same camera rays (`--only rtcIntersect16`: 4×4-pixel packets, coherent,
warm, no shading): Embree's packet kernel alone. Runs alternate (the order reverses every round and
thread count), REPS rounds (default 10, environment variable VIEWER_PEER_REPS). Standard library only.
"""
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_common import bare_camera_rate, bootstrap_median, load_average  # noqa: E402  (beside this file)

MESH = "mesh1m"
WARMUP_FRAMES, TIMED_FRAMES = 4, 20
HERE = os.path.dirname(os.path.abspath(__file__))
THREADS = (1, 2)


def fail(message):
    print(f"viewer_peer.py: {message}", file=sys.stderr)
    sys.exit(2)


def viewer_binary():
    path = shutil.which("viewer") or ("/usr/bin/viewer" if os.path.exists("/usr/bin/viewer") else None)
    if not path:
        fail("Embree's viewer is missing: apt-get install embree-tools (dpkg -L embree-tools lists /usr/bin/viewer)")
    return path


def run_viewer(viewer, obj, size, cam, threads):
    cmd = [viewer, "-i", obj, "--size", str(size[0]), str(size[1]),
           "--vp", *map(str, cam["from"]), "--vi", *map(str, cam["to"]), "--vu", *map(str, cam["up"]),
           "--fov", str(cam["fov_y"]), "--threads", str(threads),
           "--benchmark", str(WARMUP_FRAMES), str(TIMED_FRAMES), "--legacy"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        fail(f"viewer failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    fps = re.search(r"^BENCHMARK_RENDER_AVG ([0-9.eE+-]+)", p.stdout, re.M)
    mrays = re.search(r"^BENCHMARK_RENDER_MRAYPS_AVG ([0-9.eE+-]+)", p.stdout, re.M)
    if not fps:
        fail(f"no BENCHMARK_RENDER_AVG in the viewer's output:\n{p.stdout[-2000:]}")
    fps = float(fps.group(1))
    pixels = size[0] * size[1]
    # Without RAY_STATS the viewer prints no Mrays/s; it counts one ray per pixel, so fps × pixels.
    value = float(mrays.group(1)) if mrays else fps * pixels * 1e-6
    return {"mrays_per_s": value, "frame_s": 1.0 / fps, "rays_per_frame": pixels,
            "source": "BENCHMARK_RENDER_MRAYPS_AVG" if mrays else "fps x pixels"}


def run_rt(rt, scene, threads, tmp):
    stats_path = os.path.join(tmp, "stats.json")
    cmd = [rt, "render", scene, "--eye-light", "--threads", str(threads), "--stats", stats_path,
           "-o", os.path.join(tmp, "rt.png"), "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        fail(f"rt failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    with open(stats_path) as f:
        s = json.load(f)
    rays = s["rays"]
    if rays["total"] != rays["camera"]:
        fail(f"rt --eye-light traced rays other than camera rays: {rays}")
    seconds = s["seconds"]["render"]
    return {"mrays_per_s": rays["total"] / seconds * 1e-6, "frame_s": seconds, "rays_per_frame": rays["total"],
            "source": "--stats rays.total / seconds.render", "build_s": s["seconds"]["bvh_build"],
            "load_s": s["seconds"]["load"]}


def embree_statistic(values):
    """The viewer's FilteredStatistics(0.5, 0).getAvg(): the mean once the smallest floor(0.25 n)
    values are dropped."""
    v = sorted(values)
    return statistics.fmean(v[len(v) // 4:])


def run_rt_warm(rt_python, scene, size, threads, packets):
    cmd = [rt_python, os.path.join(HERE, "rt_warm_child.py"), scene, str(size[0]), str(size[1]), str(threads),
           str(WARMUP_FRAMES), str(TIMED_FRAMES), "eye-light", "packets" if packets else "single"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        fail(f"rt failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    r = json.loads(p.stdout.strip().splitlines()[-1])
    rays = r["rays"][0]["total"]
    if any(x["total"] != x["camera"] for x in r["rays"]):
        fail("rt --eye-light traced rays other than camera rays")
    frames = [rays / s * 1e-6 for s in r["seconds"]]
    return {"mrays_per_s": embree_statistic(frames), "frame_s": statistics.median(r["seconds"]),
            "rays_per_frame": rays, "source": "rt.render render_seconds, the viewer's statistic"}


def run_bare(bench, scene, threads, tmp):
    try:
        mrays, rays = bare_camera_rate(bench, scene, threads, tmp)
    except RuntimeError as e:
        fail(str(e))
    return {"mrays_per_s": mrays, "frame_s": rays / mrays * 1e-6, "rays_per_frame": rays,
            "source": "rt_overhead_bench bare camera rtcIntersect16"}


TOOLS = ("viewer", "rt single", "rt packets", "rt cold", "bare")


def main():
    if len(sys.argv) not in (5, 6):
        fail("usage: viewer_peer.py RT_BINARY RT_PYTHON MESH_DIR OUT_DIR [OVERHEAD_BENCH]")
    rt, rt_python, mesh_dir, out_dir = sys.argv[1:5]
    bench = sys.argv[5] if len(sys.argv) == 6 else None
    if bench and not os.access(bench, os.X_OK):
        fail(f"{bench} is not an executable")
    reps = int(os.environ.get("VIEWER_PEER_REPS", "10"))
    if reps < 1:
        fail("VIEWER_PEER_REPS must be at least 1")
    obj = os.path.join(mesh_dir, MESH + ".obj")
    scene = os.path.join(mesh_dir, MESH + ".json")
    for path in (obj, scene):
        if not os.path.isfile(path):
            fail(f"{path} is missing (run rt_gen_mesh {mesh_dir} first)")
    if not os.access(rt, os.X_OK):
        fail(f"{rt} is not an executable")
    viewer = viewer_binary()
    with open(scene) as f:
        desc = json.load(f)
    cam = desc["camera"]
    size = (desc.get("image", {}).get("width", 640), desc.get("image", {}).get("height", 480))
    for key, default in (("up", [0, 1, 0]), ("fov_y", 45)):
        cam.setdefault(key, default)

    os.makedirs(out_dir, exist_ok=True)
    load_before = load_average()
    start = time.time()
    runs = []
    tools = [t for t in TOOLS if t != "bare" or bench]
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(reps):
            for threads in THREADS:
                order = tools if (rep + threads) % 2 == 0 else tools[::-1]
                for tool in order:
                    r = (run_viewer(viewer, obj, size, cam, threads) if tool == "viewer"
                         else run_rt_warm(rt_python, scene, size, threads, tool == "rt packets")
                         if tool in ("rt single", "rt packets")
                         else run_rt(rt, scene, threads, tmp) if tool == "rt cold"
                         else run_bare(bench, scene, threads, tmp))
                    r.update(tool=tool, threads=threads, rep=rep)
                    runs.append(r)
                    print(f"  round {rep + 1}/{reps}, {threads} thread{'s' if threads > 1 else ''}: "
                          f"{tool:10s} {r['mrays_per_s']:.3f} Mrays/s", flush=True)
    write(out_dir, runs, reps, tools, size, cam, load_before, time.time() - start)


def write(out_dir, runs, reps, tools, size, cam, load_before, total):
    csv_path = os.path.join(out_dir, "peers_viewer.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["tool", "threads", "round", "mrays_per_s", "frame_s", "rays_per_frame", "source"])
        for r in runs:
            w.writerow([r["tool"], r["threads"], r["rep"], f"{r['mrays_per_s']:.4f}", f"{r['frame_s']:.5f}",
                        r["rays_per_frame"], r["source"]])

    def figures(tool, threads):
        return [r["mrays_per_s"] for r in sorted(runs, key=lambda r: r["rep"])
                if r["tool"] == tool and r["threads"] == threads]

    def cell(values):
        return f"{statistics.median(values):.2f} ({min(values):.2f}–{max(values):.2f})"

    def ratio(a, b, goal=None):
        q = [x / y for x, y in zip(figures(a[0], a[1]), figures(b[0], b[1]))]
        lo, hi = bootstrap_median(q)
        m = statistics.median(q)
        mark = "" if goal is None else (" ✓" if m >= goal else " ✗")
        return f"{m:.2f} ({lo:.2f}–{hi:.2f}){mark}"

    bench = "bare" in tools
    rt_rays = sorted({r["rays_per_frame"] for r in runs if r["tool"].startswith("rt")})
    lines = [
        "# Embree's viewer as a peer",
        "",
        f"Written by bench/peers/viewer_peer.py (its header says how each figure is taken). The work: "
        f"`{MESH}.obj` from `rt_gen_mesh` (1,002,252 triangles), {size[0]}×{size[1]}, camera from {cam['from']} "
        f"to {cam['to']}, up {cam['up']}, vertical field of view {cam['fov_y']}°; one camera ray per pixel "
        f"({', '.join(str(n) for n in rt_rays)} rays a frame), shaded k_d·|N·D|, nothing else. Mrays/s, median "
        f"(minimum–maximum) of {reps} alternating rounds; ratios paired per round, median (bootstrap 95% "
        f"interval). Load average {load_before} before and {load_average()} after ({total:.0f} s in all).",
        "",
        "Warm columns: {w} untimed frames, then {t} timed; Mrays/s by the viewer's own statistic (the mean of "
        "the frames' Mrays/s without the slowest quarter). rt single: packets off, one rtcIntersect1 per ray "
        "as the viewer; rt packets: rt's default, 4×4-pixel rtcIntersect16 packets. rt cold: `rt render` "
        "from the command line, one frame per process (render seconds, not the load or the BVH build), its "
        "first touch of the BVH included.".format(w=WARMUP_FRAMES, t=TIMED_FRAMES),
        "",
    ]
    head = "| threads | Embree viewer | rt single, warm | rt packets, warm | rt cold frame |"
    rule = "|---|---|---|---|---|"
    if bench:
        head += " bare rtcIntersect16 |"
        rule += "---|"
    lines += [head + " rt single / viewer | rt packets / viewer (goal ≥ 2) |", rule + "---|---|"]
    for t in THREADS:
        row = f"| {t} | {cell(figures('viewer', t))} | {cell(figures('rt single', t))} | " \
              f"{cell(figures('rt packets', t))} | {cell(figures('rt cold', t))} |"
        if bench:
            row += f" {cell(figures('bare', t))} |"
        row += f" {ratio(('rt single', t), ('viewer', t))} | {ratio(('rt packets', t), ('viewer', t), 2.0)} |"
        lines.append(row)
    lines.append("")
    lines.append("Packet gain (rt packets / rt single, warm): " + "; ".join(
        f"{t} thread{'s' if t > 1 else ''} {ratio(('rt packets', t), ('rt single', t))}" for t in THREADS) + ".")
    if bench:
        lines.append("")
        lines.append("rt packets against bare rtcIntersect16 on the same rays: " + "; ".join(
            f"{t} thread{'s' if t > 1 else ''} {ratio(('rt packets', t), ('bare', t))}" for t in THREADS) +
            "; bare / viewer (what any renderer calling rtcIntersect16 can reach): " + "; ".join(
            f"{t}t {ratio(('bare', t), ('viewer', t))}" for t in THREADS) + ".")
    lines += [
        "",
        "1 → 2 threads: viewer " + f"{statistics.median(figures('viewer', 2)) / statistics.median(figures('viewer', 1)):.2f}×, "
        f"rt packets {statistics.median(figures('rt packets', 2)) / statistics.median(figures('rt packets', 1)):.2f}×.",
        "",
        "What each counts. The viewer (embree-tools 3.13, its default shader, built without ISPC: it calls "
        "`rtcIntersect1`) traces one ray per pixel through the pixel's corner in 8×8 tiles with the coherent "
        "context flag, counts every such ray, hit or miss (RayStats_addRay), and shades a hit "
        "k_d·dot(−D, N) with N the geometric normal turned toward the ray (k_d = 1: the OBJ names no material). "
        "rt traces pixel centres in 16×16 tiles (4×4-pixel blocks), hit or miss, with `--eye-light` shading "
        "(k_d·|N·D|, k_d = 1). Bare rtcIntersect16: rt_overhead_bench `--only rtcIntersect16` on the camera rays "
        "of the same scene, recorded through rt, traced on rt's own RTCScene with the coherent flag in repeated "
        "passes (warm), converted from rt's rays in the timed loop and nothing else: no shading, no image.",
        "",
    ]
    md_path = os.path.join(out_dir, "peers_viewer.md")
    with open(md_path, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {csv_path} and {md_path}")


if __name__ == "__main__":
    main()
