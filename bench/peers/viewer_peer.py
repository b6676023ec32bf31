#!/usr/bin/python3
"""Embree's own viewer tutorial (Debian's embree-tools) against rt on the same work: the
million-triangle OBJ that rt_gen_mesh writes, 640x480, the same camera, one camera ray per pixel
shaded k_d·|N·D| (no shadow or secondary rays), on 1 and 2 threads.

    viewer_peer.py RT_BINARY MESH_DIR OUT_DIR [OVERHEAD_BENCH]

MESH_DIR holds mesh1m.obj and mesh1m.json (the rt scene naming it: image size and camera are read
from it and passed to the viewer as --size, --vp, --vi, --vu, --fov). Writes OUT_DIR/peers_viewer.csv
(every run) and OUT_DIR/peers_viewer.md (medians and the ratio).

The viewer: `viewer -i mesh1m.obj --size W H --vp … --vi … --vu … --fov F --threads N --benchmark 4 20
--legacy` renders 4 untimed frames (the first builds the BVH), then times 20 and prints
BENCHMARK_RENDER_MRAYPS_AVG, its mean over those frames. rt: `rt render mesh1m.json --eye-light
--threads N --stats FILE`, one frame per process; Mrays/s = rays traced / render seconds from the
stats. With OVERHEAD_BENCH (rt_overhead_bench), a third run in each round times bare
rtcIntersect16 on the same camera rays of mesh1m.json (`--only rtcIntersect16`: 4×4-pixel packets,
coherent, warm, no shading): Embree's packet kernel alone, the ceiling of any renderer that calls
it, so bare / viewer bounds rt / viewer. Runs alternate (viewer, rt, bare, then bare, rt, viewer,
...), each thread count in turn, REPS rounds (default 7, environment variable VIEWER_PEER_REPS).
Standard library only.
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

MESH = "mesh1m"
WARMUP_FRAMES, TIMED_FRAMES = 4, 20
THREADS = (1, 2)


def fail(message):
    print(f"viewer_peer.py: {message}", file=sys.stderr)
    sys.exit(2)


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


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


def run_bare(bench, scene, threads, tmp):
    out = os.path.join(tmp, "bare.csv")
    cmd = [bench, "--scene", scene, "--only", "rtcIntersect16", "--threads", str(threads), "--reps", "1",
           "--min-seconds", "0.3", "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        fail(f"rt_overhead_bench failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    with open(out, newline="") as f:
        rows = [r for r in csv.DictReader(f)
                if r["kind"] == "camera" and r["side"] == "bare" and r["query"] == "rtcIntersect16"]
    if len(rows) != 1:
        fail(f"rt_overhead_bench wrote {len(rows)} rows of bare camera rtcIntersect16, not 1")
    rays = int(rows[0]["rays"])
    return {"mrays_per_s": float(rows[0]["mrays_median"]), "frame_s": rays / float(rows[0]["mrays_median"]) * 1e-6,
            "rays_per_frame": rays, "source": "rt_overhead_bench bare camera rtcIntersect16"}


def main():
    if len(sys.argv) not in (4, 5):
        fail("usage: viewer_peer.py RT_BINARY MESH_DIR OUT_DIR [OVERHEAD_BENCH]")
    rt, mesh_dir, out_dir = sys.argv[1:4]
    bench = sys.argv[4] if len(sys.argv) == 5 else None
    if bench and not os.access(bench, os.X_OK):
        fail(f"{bench} is not an executable")
    reps = int(os.environ.get("VIEWER_PEER_REPS", "7"))
    if reps < 1:
        fail("VIEWER_PEER_REPS must be at least 1")
    obj = os.path.join(mesh_dir, MESH + ".obj")
    scene = os.path.join(mesh_dir, MESH + ".json")
    for path in (obj, scene):
        if not os.path.isfile(path):
            fail(f"{path} is missing (run rt_gen_mesh {mesh_dir} first)")
    if not os.access(rt, os.X_OK):
        fail(f"{rt} is not an executable")
    help_text = subprocess.run([rt, "render", "--help"], capture_output=True, text=True).stdout
    if "--eye-light" not in help_text:
        fail(f"{rt} has no --eye-light flag yet (camera rays only, k_d·|N·D| shading): build a version that has it")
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
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(reps):
            for threads in THREADS:
                order = ("viewer", "rt", "bare") if bench else ("viewer", "rt")
                if (rep + threads) % 2: order = order[::-1]
                for tool in order:
                    r = (run_viewer(viewer, obj, size, cam, threads) if tool == "viewer"
                         else run_rt(rt, scene, threads, tmp) if tool == "rt" else run_bare(bench, scene, threads, tmp))
                    r.update(tool=tool, threads=threads, rep=rep)
                    runs.append(r)
                    print(f"  round {rep + 1}/{reps}, {threads} thread{'s' if threads > 1 else ''}: "
                          f"{tool:6s} {r['mrays_per_s']:.3f} Mrays/s", flush=True)
    total = time.time() - start

    csv_path = os.path.join(out_dir, "peers_viewer.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["tool", "threads", "round", "mrays_per_s", "frame_s", "rays_per_frame", "source"])
        for r in runs:
            w.writerow([r["tool"], r["threads"], r["rep"], f"{r['mrays_per_s']:.4f}", f"{r['frame_s']:.5f}",
                        r["rays_per_frame"], r["source"]])

    def figures(tool, threads):
        return [r["mrays_per_s"] for r in runs if r["tool"] == tool and r["threads"] == threads]

    def cell(values):
        return f"{statistics.median(values):.2f} ({min(values):.2f}–{max(values):.2f})"

    rt_rays = {r["rays_per_frame"] for r in runs if r["tool"] == "rt"}
    lines = [
        "# Embree's viewer as a peer",
        "",
        f"Written by bench/peers/viewer_peer.py. The work: `{MESH}.obj` from `rt_gen_mesh` "
        f"(1,002,252 triangles), {size[0]}×{size[1]}, camera from {cam['from']} to {cam['to']}, up {cam['up']}, "
        f"vertical field of view {cam['fov_y']}°; one camera ray per pixel, shaded k_d·|N·D|, nothing else. "
        f"Mrays/s, median (minimum–maximum) of {reps} alternating runs per cell; load average {load_before} before "
        f"and {load_average()} after ({total:.0f} s in all).",
        "",
    ]
    if bench:
        lines += ["| threads | Embree viewer | rt `--eye-light` | bare rtcIntersect16 | rt / viewer (goal ≥ 2) "
                  "| bare / viewer (rt's ceiling) | rt / bare |", "|---|---|---|---|---|---|---|"]
    else:
        lines += ["| threads | Embree viewer | rt `--eye-light` | rt / viewer (goal ≥ 2) |", "|---|---|---|---|"]
    for threads in THREADS:
        v, r = figures("viewer", threads), figures("rt", threads)
        ratio = statistics.median(r) / statistics.median(v)
        verdict = f"{ratio:.2f}{'' if ratio >= 2 else ' (**missed**)'}"
        if bench:
            b = figures("bare", threads)
            bm = statistics.median(b)
            lines.append(f"| {threads} | {cell(v)} | {cell(r)} | {cell(b)} | {verdict} | "
                         f"{bm / statistics.median(v):.2f} | {statistics.median(r) / bm:.0%} |")
        else:
            lines.append(f"| {threads} | {cell(v)} | {cell(r)} | {verdict} |")
    v1, v2 = statistics.median(figures("viewer", 1)), statistics.median(figures("viewer", 2))
    r1, r2 = statistics.median(figures("rt", 1)), statistics.median(figures("rt", 2))
    lines += [
        "",
        f"1 → 2 threads: viewer {v2 / v1:.2f}×, rt {r2 / r1:.2f}×.",
        "",
        "What each counts. The viewer (embree-tools 3.13, its default shader, built without ISPC: it calls "
        "`rtcIntersect1`) traces one ray per pixel through the pixel's corner in 8×8 tiles with the coherent "
        "context flag, counts every such ray, hit or miss (RayStats_addRay), and shades a hit "
        "k_d·dot(−D, N) with N the geometric normal turned toward the ray (k_d = 1: the OBJ names no material); "
        f"its Mrays/s is the mean over {TIMED_FRAMES} timed frames after {WARMUP_FRAMES} untimed ones (the first "
        "builds the BVH), each frame timed around the render call alone. rt: one frame per process, "
        f"{', '.join(str(n) for n in sorted(rt_rays))} camera rays through pixel centres (hit or miss), "
        "`--eye-light` shading (k_d·|N·D|, k_d = 1, no shadow or secondary rays), Mrays/s = the stats' rays "
        "traced / render seconds (the render alone, not the load or the BVH build); rt's single frame includes "
        "its first touch of the BVH, the viewer's timed frames do not.",
        "",
    ]
    if bench:
        lines += [
            "Bare rtcIntersect16: rt_overhead_bench (`--only rtcIntersect16`, one repetition of at least 0.3 s "
            "per run) on the camera rays of the same scene, recorded through rt (pixel centres, 16×16 tiles, "
            "4×4-pixel packets), traced on rt's own RTCScene with the coherent flag, repeated passes (warm, as the "
            "viewer's timed frames), converted from rt's rays in the timed loop and nothing else: no shading, no "
            "image. That is Embree's packet kernel alone, so bare / viewer is the most any renderer calling "
            "rtcIntersect16 on these rays can reach against the viewer.",
            "",
        ]
    md_path = os.path.join(out_dir, "peers_viewer.md")
    with open(md_path, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {csv_path} and {md_path}")


if __name__ == "__main__":
    main()
