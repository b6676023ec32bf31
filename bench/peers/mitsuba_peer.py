#!/usr/bin/python3
"""Mitsuba 3 (pip mitsuba 3.9.1, variant llvm_ad_rgb) against rt on the same work: the
million-triangle OBJ that rt_gen_mesh writes, at 1024x768, one sample per pixel, rt's camera and
point light from mesh1m.json, on 1 and 2 threads.

    mitsuba_peer.py RT_BINARY RT_PYTHON MITSUBA_PYTHON MESH_DIR OUT_DIR [OVERHEAD_BENCH]

Three comparisons:
- camera rays: Mitsuba's `depth` integrator against rt --eye-light (k_d·|N·D|, no other ray);
- direct lighting: Mitsuba's `direct` (emitter_samples 1, bsdf_samples 0: one shadow ray per hit)
  against rt with max_depth 0 and the scene's one point light (camera rays and their shadow rays);
- camera rays on a scanned model: the same as the first on the Stanford Armadillo (99,976
  triangles, ../shared/scenes-ext/classic/armadillo/armadillo.obj: concave, uneven triangles), seen
  as rt frames a model without a camera (fov 30°, from the front, raised by atan(1/4)) but from 0.6
  of that distance; left out, and said so, where ../shared is absent.
Each is timed two ways, in alternating runs (the tool that goes first swaps every round):
- warm, in process: each tool loads the scene once, renders WARM untimed frames (Mitsuba's first
  compiles its kernels), then FRAMES timed ones; a run's figure is the median of its frames (rt:
  rt.render's render_seconds, bench/peers/rt_warm_child.py; Mitsuba: mi.render through dr.eval and
  dr.sync_thread, bench/peers/mitsuba_child.py);
- whole process: one frame, from exec to exit, wall and CPU time (rt: `rt render`; Mitsuba: the
  child loading the scene, rendering once and saving the image as a .npy file).
Each round also times rt's warm frames with the Embree settings Mitsuba builds its scene with
(src/render/scene_embree.inl in Mitsuba 3: build quality high, that is spatial splits, and no
scene flags, so not robust; rt's defaults are medium and robust), MITSUBA_WARM untimed and
MITSUBA_FRAMES timed (rt.render rebuilds the BVH per frame, and a high-quality build takes 1.5 s).
With OVERHEAD_BENCH (rt_overhead_bench), each round also times bare rtcIntersect16 on the same
camera rays (4×4-pixel packets, coherent, warm, no shading; `--only rtcIntersect16`): the ceiling
of any renderer that calls Embree's packet kernel, against which rt's camera-ray rate is set.
REPS rounds (default 10, environment variable MITSUBA_PEER_REPS); every ratio is paired per round,
with a bootstrap 95% interval of its median. The first round also checks that both tools see the
mesh at the same pixels (the hit masks of the whole-process images).
DRJIT_LIBLLVM_PATH must name the LLVM shared library (Debian's libllvm19). Writes
OUT_DIR/peers_mitsuba.csv (every run) and OUT_DIR/peers_mitsuba.md.
"""
import csv
import json
import math
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_common import bare_camera_rate, bootstrap_median, load_average  # noqa: E402  (beside this file)

MESH = "mesh1m"
WIDTH, HEIGHT = 1024, 768
THREADS = (1, 2)
WARM, FRAMES = 2, 5
MITSUBA_WARM, MITSUBA_FRAMES = 1, 3  # rt with Mitsuba's Embree settings
HERE = os.path.dirname(os.path.abspath(__file__))
SCANNED = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "scenes-ext", "classic",
                                       "armadillo", "armadillo.obj"))
ALL_MODES = {  # comparison -> (work, rt_warm_child's mode, mitsuba_child's mode)
    "camera": (MESH, "eye-light", "depth"),
    "direct": (MESH, "direct", "direct"),
    "camera, scanned": ("armadillo", "eye-light", "depth"),
}
MODES = {c: m for c, m in ALL_MODES.items() if m[0] == MESH or os.path.isfile(SCANNED)}


def fail(message):
    print(f"mitsuba_peer.py: {message}", file=sys.stderr)
    sys.exit(2)


def timed(cmd, env=None):
    """Runs cmd; returns (stdout, wall seconds, CPU seconds of the child)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=1800, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        fail(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return p.stdout, wall, cpu


def last_json(text):
    return json.loads(text.strip().splitlines()[-1])


class Peer:
    def __init__(self, args, tmp):
        self.rt, self.rt_python, self.mts_python, mesh_dir, self.out_dir = args[:5]
        self.bench = args[5] if len(args) == 6 else None
        self.tmp = tmp
        obj, scene = os.path.join(mesh_dir, MESH + ".obj"), os.path.join(mesh_dir, MESH + ".json")
        for path in (obj, scene):
            if not os.path.isfile(path):
                fail(f"{path} is missing (run rt_gen_mesh {mesh_dir} first)")
        with open(scene) as f:
            desc = json.load(f)
        # The same scene at the peers' size, for the bare camera rays (beside the OBJ it names).
        big_scene = os.path.join(mesh_dir, MESH + f"-{WIDTH}x{HEIGHT}.json")
        self.works = {MESH: self.work(obj, scene, big_scene, desc)}
        if os.path.isfile(SCANNED):
            self.works["armadillo"] = self.scanned_work()
        if not os.environ.get("DRJIT_LIBLLVM_PATH"):
            fail("DRJIT_LIBLLVM_PATH is not set (Debian's libllvm19: /usr/lib/x86_64-linux-gnu/libLLVM-19.so)")

    @staticmethod
    def work(obj, scene, big_scene, desc):
        cam = dict(desc["camera"])
        cam.setdefault("up", [0, 1, 0])
        cam.setdefault("fov_y", 45)
        cam["light"] = desc["lights"][0]["position"]
        big = dict(desc, image={"width": WIDTH, "height": HEIGHT})
        with open(big_scene, "w") as f:
            json.dump(big, f)
        return {"obj": obj, "scene": scene, "big_scene": big_scene, "cam": cam, "camera": json.dumps(cam)}

    def scanned_work(self):
        """The Armadillo seen as rt frames a model file without a camera (model_framing.cpp: from the
        front, raised by atan(1/4), fov 30°), from 0.6 of that distance; its point light above and to
        the right of the eye."""
        lo, hi = [math.inf] * 3, [-math.inf] * 3
        with open(SCANNED) as f:
            for line in f:
                if line.startswith("v "):
                    p = [float(x) for x in line.split()[1:4]]
                    lo, hi = [min(a, b) for a, b in zip(lo, p)], [max(a, b) for a, b in zip(hi, p)]
        center = [(a + b) / 2 for a, b in zip(lo, hi)]
        radius = math.dist(lo, hi) / 2
        distance = 0.6 * radius / math.sin(math.radians(15))  # closer, so that it fills more pixels
        up = 1 / math.hypot(0.25, 1)
        eye = [center[0], center[1] + distance * 0.25 * up, center[2] + distance * up]
        light = [eye[0] + 2 * radius, eye[1] + 3 * radius, eye[2]]
        desc = {"image": {"width": WIDTH, "height": HEIGHT},
                "camera": {"from": eye, "to": center, "up": [0, 1, 0], "fov_y": 30},
                "materials": {"default": {"diffuse": [1, 1, 1]}},
                "lights": [{"type": "point", "position": light}],
                "objects": [{"type": "mesh", "file": "armadillo.obj"}]}
        # A copy beside the scene: a scene file names only files in its own folder.
        obj, scene = os.path.join(self.tmp, "armadillo.obj"), os.path.join(self.tmp, "armadillo.json")
        shutil.copyfile(SCANNED, obj)
        with open(scene, "w") as f:
            json.dump(desc, f)
        return self.work(obj, scene, scene, desc)

    def rt_warm(self, comparison, threads, warm=WARM, frames=FRAMES, tracing="packets"):
        w = self.works[MODES[comparison][0]]
        out, _, _ = timed([self.rt_python, os.path.join(HERE, "rt_warm_child.py"), w["scene"], str(WIDTH),
                           str(HEIGHT), str(threads), str(warm), str(frames), MODES[comparison][1], tracing])
        r = last_json(out)
        return {"seconds": statistics.median(r["seconds"]), "rays": r["rays"][-1]["total"],
                "load": r["load"], "build": r["build"][0]}

    def rt_mitsuba_embree_warm(self, comparison, threads):
        r = self.rt_warm(comparison, threads, MITSUBA_WARM, MITSUBA_FRAMES, "mitsuba-embree")
        return {"seconds": r["seconds"], "build": r["build"]}

    def mitsuba_warm(self, comparison, threads):
        w = self.works[MODES[comparison][0]]
        out, _, _ = timed([self.mts_python, os.path.join(HERE, "mitsuba_child.py"), w["obj"], w["camera"],
                           str(WIDTH), str(HEIGHT), str(threads), str(WARM), str(FRAMES), MODES[comparison][2]])
        r = last_json(out)
        return {"seconds": statistics.median(r["seconds"]), "load": r["load"]}

    def rt_process(self, comparison, threads):
        w = self.works[MODES[comparison][0]]
        image = os.path.join(self.tmp, f"rt-{comparison.replace(', ', '-')}.exr")
        flag = ["--eye-light"] if MODES[comparison][1] == "eye-light" else ["--max-depth", "0"]
        _, wall, cpu = timed([self.rt, "render", w["scene"], "--width", str(WIDTH), "--height", str(HEIGHT),
                              *flag, "--threads", str(threads), "-o", image, "--quiet"])
        return {"seconds": wall, "cpu": cpu, "image": image}

    def mitsuba_process(self, comparison, threads):
        w = self.works[MODES[comparison][0]]
        image = os.path.join(self.tmp, f"mitsuba-{comparison.replace(', ', '-')}.npy")
        _, wall, cpu = timed([self.mts_python, os.path.join(HERE, "mitsuba_child.py"), w["obj"], w["camera"],
                              str(WIDTH), str(HEIGHT), str(threads), "0", "1", MODES[comparison][2], image])
        return {"seconds": wall, "cpu": cpu, "image": image}

    def bare(self, comparison, threads):
        try:
            mrays, rays = bare_camera_rate(self.bench, self.works[MODES[comparison][0]]["big_scene"], threads,
                                           self.tmp)
        except RuntimeError as e:
            fail(str(e))
        return {"seconds": rays / mrays * 1e-6, "rays": rays}

    def coverage(self, rt_image, mitsuba_image):
        """Pixels where each image is non-zero, and where the two disagree."""
        code = ("import sys, json, numpy as np, rt\n"
                "a = rt.read_exr(sys.argv[1]); b = np.load(sys.argv[2])[:, :, :3]\n"
                "ha = (a.max(axis=2) > 0); hb = (b.max(axis=2) > 0)\n"
                "print(json.dumps([int(ha.sum()), int(hb.sum()), int((ha != hb).sum())]))\n")
        out, _, _ = timed([self.rt_python, "-c", code, rt_image, mitsuba_image])
        return last_json(out)


def main():
    if len(sys.argv) not in (6, 7):
        fail("usage: mitsuba_peer.py RT_BINARY RT_PYTHON MITSUBA_PYTHON MESH_DIR OUT_DIR [OVERHEAD_BENCH]")
    reps = int(os.environ.get("MITSUBA_PEER_REPS", "10"))
    if reps < 1:
        fail("MITSUBA_PEER_REPS must be at least 1")
    runs, coverage = [], {}
    load_before, start = load_average(), time.time()
    with tempfile.TemporaryDirectory() as tmp:
        peer = Peer(sys.argv[1:], tmp)
        for rep in range(reps):
            for threads in THREADS:
                for comparison in MODES:
                    order = [("rt", "warm"), ("mitsuba", "warm"), ("rt", "process"), ("mitsuba", "process"),
                             ("rt_mitsuba_embree", "warm")]
                    if MODES[comparison][1] == "eye-light" and peer.bench:
                        order.append(("bare", "warm"))
                    if (rep + threads) % 2:
                        order.reverse()
                    images = {}
                    for tool, how in order:
                        r = (peer.bare(comparison, threads) if tool == "bare" else
                             getattr(peer, f"{tool}_{how}")(comparison, threads))
                        r.update(tool=tool, how=how, threads=threads, rep=rep, comparison=comparison)
                        runs.append(r)
                        if how == "process":
                            images[tool] = r["image"]
                        print(f"  round {rep + 1}/{reps}, {threads}t, {comparison}: {tool} {how} "
                              f"{r['seconds']:.4f} s", flush=True)
                    if rep == 0 and threads == 1:
                        coverage[comparison] = peer.coverage(images["rt"], images["mitsuba"])
        write(peer, runs, coverage, reps, load_before, time.time() - start)


def write(peer, runs, coverage, reps, load_before, total):
    out_dir = peer.out_dir
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "peers_mitsuba.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["comparison", "tool", "how", "threads", "round", "seconds", "cpu_seconds"])
        for r in runs:
            w.writerow([r["comparison"], r["tool"], r["how"], r["threads"], r["rep"], f"{r['seconds']:.5f}",
                        f"{r['cpu']:.4f}" if "cpu" in r else ""])

    def pick(comparison, tool, how, threads, key="seconds"):
        return [r[key] for r in sorted(runs, key=lambda r: r["rep"])
                if r["comparison"] == comparison and r["tool"] == tool and r["how"] == how
                and r["threads"] == threads]

    def ratio_cell(num, den, goal=None):
        q = [a / b for a, b in zip(num, den)]
        lo, hi = bootstrap_median(q)
        m = statistics.median(q)
        mark = "" if goal is None else (" ✓" if m >= goal else " ✗")
        return f"{m:.2f} ({lo:.2f}–{hi:.2f}){mark}"

    def sec(values):
        return f"{statistics.median(values):.3f}"

    rays = {c: {r["rays"] for r in runs if r["comparison"] == c and r["tool"] == "rt" and r["how"] == "warm"}
            for c in MODES}
    cam = peer.works[MESH]["cam"]
    lines = [
        "# Mitsuba 3 as a peer",
        "",
        f"Written by bench/peers/mitsuba_peer.py (its header says how every figure is taken). The work: "
        f"`{MESH}.obj` from `rt_gen_mesh` (1,002,252 triangles), {WIDTH}×{HEIGHT}, one sample per pixel, "
        f"camera from {cam['from']} to {cam['to']}, vertical field of view {cam['fov_y']}°, "
        f"one point light at {cam['light']}. Mitsuba 3.9.1, variant llvm_ad_rgb "
        f"(DRJIT_LIBLLVM_PATH={os.environ.get('DRJIT_LIBLLVM_PATH')}). {reps} rounds; seconds are medians; "
        f"speed-ups are Mitsuba's time over rt's, paired per round, median (bootstrap 95% interval). "
        f"Load average {load_before} before and {load_average()} after ({total:.0f} s in all).",
        "",
        "- camera rays: Mitsuba `depth` against rt `--eye-light`; rt traced "
        f"{', '.join(str(x) for x in sorted(rays['camera']))} rays a frame.",
        "- direct lighting: Mitsuba `direct` (emitter_samples 1, bsdf_samples 0) against rt with max_depth 0; "
        f"rt traced {', '.join(str(x) for x in sorted(rays['direct']))} rays a frame (camera and shadow; "
        "rt traces none from a hit facing away from the light, N·L ≤ 0; Mitsuba reports no ray counts, "
        "so its shadow rays are not counted here).",
    ]
    if "camera, scanned" in MODES:
        scanned = peer.works["armadillo"]["cam"]
        lines.append("- camera rays, scanned: the same as camera rays, on the Stanford Armadillo (99,976 triangles, "
                     "../shared/scenes-ext/classic/armadillo/armadillo.obj), camera from "
                     f"[{', '.join(f'{x:.4g}' for x in scanned['from'])}] to "
                     f"[{', '.join(f'{x:.4g}' for x in scanned['to'])}], vertical field of view 30° (0.6 of rt's "
                     f"default framing distance); rt traced "
                     f"{', '.join(str(x) for x in sorted(rays['camera, scanned']))} rays a frame.")
    else:
        lines.append("- camera rays, scanned: not run (../shared/scenes-ext/classic/armadillo/armadillo.obj is absent).")
    for c, (n_rt, n_mts, differ) in coverage.items():
        lines.append(f"- hit masks of the whole-process images, {c}: the mesh covers {n_rt} pixels in rt's, "
                     f"{n_mts} in Mitsuba's; they differ at {differ} pixels (Mitsuba samples a random "
                     "point in each pixel, rt its centre).")
    lines += ["", "## Warm frames, in process", "",
              "| comparison | threads | rt s | Mitsuba s | speed-up | goal |", "|---|---|---|---|---|---|"]
    for c in MODES:
        for t in THREADS:
            rt_s, mts_s = pick(c, "rt", "warm", t), pick(c, "mitsuba", "warm", t)
            goal = 4.0 if c == "direct" else None  # the camera goal is against bare Embree
            lines.append(f"| {c} | {t} | {sec(rt_s)} | {sec(mts_s)} | {ratio_cell(mts_s, rt_s, goal)} | "
                         f"{'≥ 4' if goal else 'rt ≥ 95% of bare, below'} |")
    lines += ["", "## rt with Mitsuba's Embree settings", "",
              "Mitsuba builds its Embree scene at high quality (spatial splits) with no scene flags (not "
              "robust); rt's defaults are medium quality and robust. rt's warm frames with Mitsuba's settings "
              "(`embree_quality=\"high\", embree_robust=False`), beside its default ones; ratios paired per "
              "round.", "",
              "| comparison | threads | rt default s | rt, Mitsuba's settings s | default / Mitsuba's settings "
              "| speed-up over Mitsuba, Mitsuba's settings | rt build s, Mitsuba's settings |",
              "|---|---|---|---|---|---|---|"]
    for c in MODES:
        for t in THREADS:
            rt_s, alike = pick(c, "rt", "warm", t), pick(c, "rt_mitsuba_embree", "warm", t)
            mts_s, build = pick(c, "mitsuba", "warm", t), pick(c, "rt_mitsuba_embree", "warm", t, "build")
            lines.append(f"| {c} | {t} | {sec(rt_s)} | {sec(alike)} | {ratio_cell(rt_s, alike)} | "
                         f"{ratio_cell(mts_s, alike)} | {sec(build)} |")
    if peer.bench:
        lines += ["", "## Camera rays against bare Embree", "",
                  "rt's warm `--eye-light` frame against bare rtcIntersect16 on the same camera rays "
                  f"({WIDTH}×{HEIGHT}, 4×4-pixel packets, no shading), paired per round. Goal ≥ 95%.", "",
                  "| comparison | threads | bare s | rt s | rt / bare | Mitsuba / bare |", "|---|---|---|---|---|---|"]
        for c in (c for c in MODES if MODES[c][1] == "eye-light"):
            for t in THREADS:
                bare_s, rt_s = pick(c, "bare", "warm", t), pick(c, "rt", "warm", t)
                mts_s = pick(c, "mitsuba", "warm", t)
                lines.append(f"| {c} | {t} | {sec(bare_s)} | {sec(rt_s)} | {ratio_cell(bare_s, rt_s, 0.95)} | "
                             f"{ratio_cell(bare_s, mts_s)} |")
    lines += ["", "## Loading and building", "",
              "In the warm runs' processes: rt's `rt.load` (its OBJ loader) and the BVH build of its first "
              "render (`build_seconds`: Embree, medium quality, robust); Mitsuba's `mi.load_dict` (its OBJ "
              "plug-in, Embree's build inside). Medians over the rounds and the two comparisons on the million-"
              "triangle mesh.", "",
              "| threads | rt load s | rt build s | rt load + build s | Mitsuba load_dict s | Mitsuba / rt |",
              "|---|---|---|---|---|---|"]
    for t in THREADS:
        of = [r for r in runs if r["how"] == "warm" and r["threads"] == t and MODES[r["comparison"]][0] == MESH]
        rl = [r["load"] for r in of if r["tool"] == "rt"]
        rb = [r["build"] for r in of if r["tool"] == "rt"]
        ml = [r["load"] for r in of if r["tool"] == "mitsuba"]
        both = [a + b for a, b in zip(rl, rb)]
        lines.append(f"| {t} | {sec(rl)} | {sec(rb)} | {sec(both)} | {sec(ml)} | "
                     f"{statistics.median(ml) / statistics.median(both):.2f} |")
    lines += ["", "## Whole process, one frame", "",
              "From exec to exit: start-up, loading the OBJ (rt: its own loader; Mitsuba: its OBJ plug-in), "
              "building, one frame, writing the image (rt: an EXR; Mitsuba: a .npy file).", "",
              "| comparison | threads | rt wall s | Mitsuba wall s | speed-up, wall | rt CPU s | Mitsuba CPU s "
              "| speed-up, CPU |", "|---|---|---|---|---|---|---|---|"]
    for c in MODES:
        for t in THREADS:
            rw, mw = pick(c, "rt", "process", t), pick(c, "mitsuba", "process", t)
            rc, mc = pick(c, "rt", "process", t, "cpu"), pick(c, "mitsuba", "process", t, "cpu")
            lines.append(f"| {c} | {t} | {sec(rw)} | {sec(mw)} | {ratio_cell(mw, rw)} | {sec(rc)} | {sec(mc)} | "
                         f"{ratio_cell(mc, rc)} |")
    lines += ["", "Raw figures: peers_mitsuba.csv.", ""]
    with open(os.path.join(out_dir, "peers_mitsuba.md"), "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {os.path.join(out_dir, 'peers_mitsuba.md')}")


if __name__ == "__main__":
    main()
