#!/usr/bin/env python3
"""Placements of one 100k-triangle mesh: what rt spends per placement to load, build and render,
beside bare Embree's own instances and a bare user-geometry array. Writes OUT_DIR/instancing.csv
and instancing.md.

usage: instancing.py RT_BINARY BARE_BINARY GEN_MESH_BINARY OUT_DIR [--runs N] [--quick]

The mesh: rt_gen_mesh's cube-sphere of 99,372 triangles (GLB). The files (a temporary folder,
never kept), each placing it on a cubic grid of spacing 3:
  nodes  N glTF nodes naming the mesh, N = 1,000, 8,000, 27,000, 64,000, 100,000
  gpu    one node with EXT_mesh_gpu_instancing and N translations, N = 10^4, 10^5, 10^6
  one    the mesh alone (one node): the baseline subtracted from both
Each is rendered at 64x48 (`--width 64 --height 48 -q --stats`, no camera: the default framing
of the whole grid) at 1 and 2 threads; the stats give seconds.load, seconds.bvh_build,
seconds.render and memory.peak_rss_bytes. Bare Embree (rt_instancing_bare) places a 100,352-
triangle grid mesh N times as RTC_GEOMETRY_TYPE_INSTANCE geometries ("native") and as one user
geometry ("array"), each create + commit timed, VmRSS and VmHWM above the process before it.
Runs are interleaved (each round runs every configuration once, the starting one rotating);
medians with minima and maxima; every ratio is paired per round, with a bootstrap 95% interval
of its median (2,000 resamples of the rounds).

The goals: 64,000 nodes load in at most 0.5 s, and load linear in N (log-log slope near 1);
10^6 GPU placements load + build in at most 1 s at peak RSS at most 300 MB; rt's bytes per
placement no more than Embree's own instance's.
"""
import argparse
import csv
import json
import math
import os
import random
import statistics
import struct
import subprocess
import sys
import tempfile

NODES = [1000, 8000, 27000, 64000, 100000]
GPU = [10**4, 10**5, 10**6]
THREADS = [1, 2]
GOAL_NODES_LOAD = (64000, 0.5)
GOAL_GPU = (10**6, 1.0, 300e6)


def read_glb(path):
    data = open(path, "rb").read()
    json_len = struct.unpack("<I", data[12:16])[0]
    doc = json.loads(data[20:20 + json_len])
    bin_at = 20 + json_len
    bin_len = struct.unpack("<I", data[bin_at:bin_at + 4])[0]
    return doc, bytearray(data[bin_at + 8:bin_at + 8 + bin_len])


def write_glb(path, doc, binary):
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    binary = binary + b"\0" * (-len(binary) % 4)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(binary)))
        f.write(struct.pack("<I4s", len(text), b"JSON") + text)
        f.write(struct.pack("<I4s", len(binary), b"BIN\0") + bytes(binary))


def grid(n):
    k = math.ceil(round(n ** (1 / 3), 9))
    return [(3.0 * (i % k), 3.0 * ((i // k) % k), 3.0 * (i // (k * k))) for i in range(n)]


def placements_file(mesh_glb, kind, n, path):
    doc, binary = read_glb(mesh_glb)
    if kind == "nodes":
        doc["nodes"] = [{"mesh": 0, "translation": list(p)} for p in grid(n)]
        doc["scenes"] = [{"nodes": list(range(n))}]
    else:
        binary += b"\0" * (-len(binary) % 4)
        offset = len(binary)
        binary += b"".join(struct.pack("<3f", *p) for p in grid(n))
        doc["bufferViews"].append({"buffer": 0, "byteOffset": offset, "byteLength": 12 * n})
        doc["accessors"].append({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                                 "count": n, "type": "VEC3"})
        doc["nodes"] = [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {
            "attributes": {"TRANSLATION": len(doc["accessors"]) - 1}}}}]
        doc["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    doc["buffers"][0]["byteLength"] = len(binary)
    write_glb(path, doc, binary)


def run_rt(rt, glb, threads, work):
    stats, image = os.path.join(work, "stats.json"), os.path.join(work, "image.png")
    for f in (stats, image):
        if os.path.exists(f):
            os.remove(f)
    subprocess.run([rt, "render", glb, "-o", image, "--width", "64", "--height", "48", "-q",
                    "--threads", str(threads), "--stats", stats],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    s = json.load(open(stats))
    return {"load": s["seconds"]["load"], "build": s["seconds"]["bvh_build"],
            "render": s["seconds"]["render"], "peak": s["memory"]["peak_rss_bytes"]}


def run_bare(bare, n, mode, threads):
    out = subprocess.run([bare, str(n), mode, "--threads", str(threads)], check=True,
                         capture_output=True, text=True).stdout
    v = dict(line.split() for line in out.splitlines())
    return {"create": float(v["create"]), "commit": float(v["commit"]),
            "held": float(v["held_bytes"]), "peak": float(v["peak_bytes"])}


def bootstrap_median(values, seed=1):
    rng = random.Random(seed)
    meds = sorted(statistics.median(rng.choices(values, k=len(values))) for _ in range(2000))
    return meds[49], meds[1949]


def spread(values, fmt):
    return f"{fmt(statistics.median(values))} ({fmt(min(values))}–{fmt(max(values))})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for name in ("rt", "bare", "gen_mesh", "out_dir"):
        ap.add_argument(name)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--quick", action="store_true", help="the three smallest node counts, two GPU")
    a = ap.parse_args()
    rt, bare, gen_mesh, out_dir, runs = a.rt, a.bare, a.gen_mesh, a.out_dir, a.runs
    nodes, gpu = (NODES[:3], GPU[:2]) if a.quick else (NODES, GPU)
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([gen_mesh, work, "--triangles", "100000", "--name", "mesh100k"], check=True,
                       stdout=subprocess.DEVNULL)
        mesh = os.path.join(work, "mesh100k.glb")
        files = {("one", 1): mesh}
        for kind, sizes in (("nodes", nodes), ("gpu", gpu)):
            for n in sizes:
                files[(kind, n)] = os.path.join(work, f"{kind}{n}.glb")
                placements_file(mesh, kind, n, files[(kind, n)])
        configs = [("rt", key, t) for key in files for t in THREADS]
        configs += [(mode, ("bare", n), t) for n in sorted(set(nodes + gpu)) for mode in
                    ("native", "array") for t in THREADS]
        results = {c: [] for c in configs}
        for r in range(runs + 1):  # round 0 warms the caches and is dropped
            order = configs[r % len(configs):] + configs[:r % len(configs)]
            for c in order:
                what, key, t = c
                v = run_rt(rt, files[key], t, work) if what == "rt" else run_bare(bare, key[1], what, t)
                if r > 0:
                    results[c].append(v)
    write(out_dir, results, nodes, gpu, runs)


def per_round(results, key, t, f):
    return [f(v) for v in results[("rt", key, t)]]


def write(out_dir, results, nodes, gpu, runs):
    rows = []
    for (what, key, t), vs in results.items():
        for i, v in enumerate(vs):
            rows.append({"what": what, "kind": key[0], "n": key[1], "threads": t, "round": i, **v})
    with open(os.path.join(out_dir, "instancing.csv"), "w", newline="") as f:
        fields = ["what", "kind", "n", "threads", "round", "load", "build", "render", "create",
                  "commit", "held", "peak"]
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for row in rows:
            w.writerow({k: row.get(k, "") for k in fields})
    ms = lambda x: f"{1e3 * x:.1f}"
    s3 = lambda x: f"{x:.3f}"
    mb = lambda x: f"{x / 1e6:.0f}"
    md = ["# Placements of one 100k-triangle mesh", "",
          f"Written by `bench/instancing.py` (`make bench`). rt renders each file at 64×48 with "
          f"`--stats`; bare Embree is `rt_instancing_bare`. {runs} interleaved rounds after a "
          "discarded warm-up; medians (minimum–maximum); ratios paired per round with a bootstrap "
          "95% interval of their median. Per placement: the figure minus the one-node file's, over "
          "N. The mesh: 99,372 triangles; bare Embree's: 100,352.", ""]
    for t in THREADS:
        base = results[("rt", ("one", 1), t)]
        base_lb = statistics.median([v["load"] + v["build"] for v in base])
        base_peak = statistics.median([v["peak"] for v in base])
        md += [f"## rt, {t} thread{'s' if t > 1 else ''}", "",
               "| placements | load s | build s | render s | peak RSS MB | µs per placement "
               "(load + build) | bytes per placement (peak) |", "|---|---|---|---|---|---|---|"]
        for kind, sizes in (("nodes", nodes), ("gpu", gpu)):
            for n in sizes:
                vs = results[("rt", (kind, n), t)]
                lb = statistics.median([v["load"] + v["build"] for v in vs])
                peak = statistics.median([v["peak"] for v in vs])
                label = f"{n:,} {'nodes' if kind == 'nodes' else 'GPU instances'}"
                md.append(f"| {label} | {spread([v['load'] for v in vs], s3)} | "
                          f"{spread([v['build'] for v in vs], s3)} | "
                          f"{spread([v['render'] for v in vs], s3)} | "
                          f"{spread([v['peak'] for v in vs], mb)} | "
                          f"{1e6 * (lb - base_lb) / n:.2f} | {(peak - base_peak) / n:.0f} |")
        md.append("")
        # linearity of the nodes' load: slope of log(load) against log(N) over the sizes
        xs = [math.log(n) for n in nodes]
        ys = [math.log(statistics.median([v["load"] for v in results[("rt", ("nodes", n), t)]]))
              for n in nodes]
        mx, my = statistics.mean(xs), statistics.mean(ys)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        md.append(f"Load against nodes, log-log slope over {nodes[0]:,}–{nodes[-1]:,}: "
                  f"**{slope:.2f}** (1 is linear).")
        md.append("")
        md += ["| bare Embree, N placements | create + commit s | held bytes per placement | "
               "peak bytes per placement |", "|---|---|---|---|"]
        for n in sorted(set(nodes + gpu)):
            for mode in ("native", "array"):
                vs = results[(mode, ("bare", n), t)]
                md.append(f"| {n:,} as {'Embree instances' if mode == 'native' else 'one user geometry'}"
                          f" | {spread([v['create'] + v['commit'] for v in vs], s3)} | "
                          f"{statistics.median([v['held'] for v in vs]) / n:.0f} | "
                          f"{statistics.median([v['peak'] for v in vs]) / n:.0f} |")
        md.append("")
        md += ["| rt ÷ bare, paired per round | median | 95% interval |", "|---|---|---|"]
        for kind, n, mode in (("nodes", nodes[-1], "native"), ("gpu", gpu[-1], "native"),
                              ("gpu", gpu[-1], "array")):
            rtv = results[("rt", (kind, n), t)]
            bv = results[(mode, ("bare", n), t)]
            ratios = [(a["load"] + a["build"]) / (b["create"] + b["commit"]) for a, b in zip(rtv, bv)]
            lo, hi = bootstrap_median(ratios)
            md.append(f"| {n:,} {kind}: rt load + build ÷ bare {mode} create + commit | "
                      f"{statistics.median(ratios):.2f} | {lo:.2f}–{hi:.2f} |")
        md.append("")
        n, goal_s, goal_peak = GOAL_GPU
        vs = results[("rt", ("gpu", n), t)] if n in gpu else []
        nv = results[("rt", ("nodes", GOAL_NODES_LOAD[0]), t)] if GOAL_NODES_LOAD[0] in nodes else []
        md.append("Goals: " + (f"64,000 nodes load {statistics.median([v['load'] for v in nv]):.3f} s "
                               f"(≤ {GOAL_NODES_LOAD[1]}); " if nv else "") +
                  (f"10^6 GPU instances load + build "
                   f"{statistics.median([v['load'] + v['build'] for v in vs]):.3f} s (≤ {goal_s}), "
                   f"peak {statistics.median([v['peak'] for v in vs]) / 1e6:.0f} MB "
                   f"(≤ {goal_peak / 1e6:.0f})." if vs else ""))
        md.append("")
    md += ["Past 2^14 placements rt places them as one user geometry (src/accel/detail/"
           "embree_instance_array.h): its own record is 56 bytes (`MeshInstance`) plus a 48-byte "
           "float transform, beside Embree's BVH over the boxes (built by its Morton builder; "
           "the bare array's, by SAH); below it, Embree's own instances.", ""]
    open(os.path.join(out_dir, "instancing.md"), "w").write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
