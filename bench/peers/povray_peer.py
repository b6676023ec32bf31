#!/usr/bin/python3
"""rt against POV-Ray 3.7 on the classic Whitted scene, side by side.

usage: povray_peer.py RT_BINARY OUT_DIR [--runs N] [--sizes 640x480,1024x768] [--povray PATH]

Renders scenes/whitted.json with rt and its hand-written equivalent bench/peers/whitted.pov with
POV-Ray, on 1 and 2 threads, at each size, alternating the four configurations run by run (the
order reversed every other run). Each configuration gets one untimed warm-up run first.
Measured per run: the wall time of the process (time.perf_counter around subprocess.run) and the
renderer's own time: rt's `seconds.render` from its --stats JSON (the BVH build and the scene
load are kept apart), POV-Ray's "Trace Time" from its statistics on stderr (parse, bounding,
photon and radiosity times are kept apart; this scene has neither photons nor radiosity).

Also per run: the rays each renderer reports (rt's --stats counts; POV-Ray's Render Statistics:
Rays, Saved, Shadow Ray Tests, Reflected and Refracted Rays) and the child's CPU time.

Writes OUT_DIR/peers_povray.csv (one row per timed run), OUT_DIR/peers_povray.md (the trace-time
and CPU ratios rt/POV-Ray paired per run, with bootstrap 95% intervals of their medians, per image
and per ray; the ray counts side by side; whole-process wall times; the command lines, the POV-Ray
version, the image comparison and where the two scenes differ) and OUT_DIR/peers_povray.png (rt
left, POV-Ray right, at 640x480).
"""
import argparse
import csv
import hashlib
import json
import os
import random
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = "scenes/whitted.json"
POV_SCENE = "bench/peers/whitted.pov"
SCENE_SIZE = (640, 480)  # scenes/whitted.json's image size
THREADS = (1, 2)
RENDERERS = ("rt", "povray")

# Where the two scenes still differ; kept beside the comments in whitted.pov.
DIFFERENCES = [
    "Checker filtering: rt renders with `--texture-filter off`, the checker sampled at the hit "
    "point as POV-Ray samples its pigment; rt's default box-filters it over the pixel's ray "
    "footprint (a different image on the far floor, and more work per floor hit).",
    "Light attenuation: rt's f(d) = min(1, 1/(1 + 0.04d + 0.008d^2)) has no POV-Ray equivalent; "
    "POV-Ray's 2/(1 + (d/fade_distance)^fade_power) is fitted with a scale k folded into the light's "
    "colour (bench/peers/fit_attenuation.py: k 0.4584, fade_distance 9.900, fade_power 1.821): within "
    "0.5% for d in [5, 20] (every object and the near floor), -1.9% at d = 3, +3% at 40, +14% at 100.",
    "Total internal reflection in the glass: rt gives the reflected ray k_r + k_t = 0.96; POV-Ray "
    "drops the reflected term and traces one reflected ray at weight 1.0.",
    "Ray cut-off: rt's min_weight 0.001 applies to the per-channel path weight; POV-Ray's "
    "adc_bailout 0.001 to its scalar ray weight. Depth: rt max_depth 8 = POV-Ray max_trace_level 9 "
    "(POV-Ray counts the camera ray as level 1).",
    "Lights behind a surface: POV-Ray skips a light when N.L < 1e-10, rt when N.L <= 0.",
    "Transparency: POV-Ray scales diffuse and ambient by the pigment's opacity (1 - transmit), rt "
    "does not; the glass is the only transparent surface and its k_d is 0, so no pixel changes.",
    "Checker: the same cells and phase (the checker colour where floor(x) + floor(z) is even, rt's "
    "u = x, v = -z on this plane); each renderer rounds a hit point to its cell its own way (rt in "
    "double in the plane's frame), which shows only where cells are far below a pixel: at the "
    "horizon and where spheres reflect or refract it.",
    "Specular colour: rt's k_s is an RGB colour, POV-Ray's phong a scalar; every k_s in this scene "
    "is grey, so they agree. Both tint highlights by the light colour only.",
]


def povray_version(povray):
    out = subprocess.run([povray, "--version"], capture_output=True, text=True)
    for line in (out.stderr + out.stdout).splitlines():
        if line.startswith("POV-Ray"):
            return line.strip()
    return "unknown"


def rt_command(rt, size, threads, png, stats, scene=SCENE):
    # POV-Ray samples the checker at the hit point; rt's default filters it over the pixel's
    # footprint, which is more work and another image: off here, as POV-Ray does it.
    cmd = [rt, "render", scene, "--threads", str(threads), "-q", "-o", png, "--stats", stats,
           "--texture-filter", "off"]
    if size != SCENE_SIZE:
        cmd += ["--width", str(size[0]), "--height", str(size[1])]
    return cmd


def povray_command(povray, size, threads, png, pov_scene=POV_SCENE):
    return [povray, "+I" + pov_scene, f"+W{size[0]}", f"+H{size[1]}", "-A", f"+WT{threads}", "-D", "+FN",
            "File_Gamma=sRGB", "+O" + png]


POV_TIME = re.compile(r"^\s*(Parse|Bounding|Photon|Radiosity|Trace) Time:\s*(.*)$")
POV_SECONDS = re.compile(r"\(([0-9.]+) seconds\)")
POV_THREADS = re.compile(r"using (\d+) thread\(s\) with ([0-9.]+) CPU-seconds total")
POV_COUNTS = {
    "pov_rays": re.compile(r"^Rays:\s+(\d+)", re.M),
    "pov_saved": re.compile(r"Saved:\s+(\d+)"),
    "pov_shadow_tests": re.compile(r"^Shadow Ray Tests:\s+(\d+)", re.M),
    "pov_shadow_blocked": re.compile(r"^Shadow Ray Tests:\s+\d+\s+Succeeded:\s+(\d+)", re.M),
    "pov_reflected": re.compile(r"^Reflected Rays:\s+(\d+)", re.M),
    "pov_refracted": re.compile(r"^Refracted Rays:\s+(\d+)", re.M),
}


def parse_povray_counts(stderr):
    """The Render Statistics block's ray counts (0 for a line POV-Ray leaves out)."""
    out = {}
    for key, pattern in POV_COUNTS.items():
        m = pattern.search(stderr)
        out[key] = int(m.group(1)) if m else 0
    return out


def parse_povray_times(stderr):
    """The Parser Time and Render Time blocks: seconds per phase ('No photons' counts 0), and the
    trace phase's thread count and CPU seconds."""
    times = {}
    lines = stderr.splitlines()
    for i, line in enumerate(lines):
        m = POV_TIME.match(line)
        if not m:
            continue
        phase = m.group(1).lower()
        s = POV_SECONDS.search(m.group(2))
        times[phase] = float(s.group(1)) if s else 0.0
        if phase == "trace" and i + 1 < len(lines):
            t = POV_THREADS.search(lines[i + 1])
            if t:
                times["trace_threads"] = int(t.group(1))
                times["trace_cpu"] = float(t.group(2))
    if "trace" not in times:
        raise RuntimeError("no 'Trace Time' in POV-Ray's output:\n" + stderr[-2000:])
    return times


def run_once(renderer, size, threads, tmp, tag, args, scenes=(SCENE, POV_SCENE)):
    """One run; `scenes` are the rt scene and the POV-Ray scene (defaults: the Whitted twins)."""
    png = os.path.join(tmp, f"{renderer}_{size[0]}x{size[1]}_t{threads}_{tag}.png")
    row = {"renderer": renderer, "width": size[0], "height": size[1], "threads": threads}
    if renderer == "rt":
        stats = png[:-4] + ".json"
        cmd = rt_command(args.rt, size, threads, png, stats, scenes[0])
    else:
        cmd = povray_command(args.povray, size, threads, png, scenes[1])
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    row["cpu_s"] = (after.ru_utime - usage.ru_utime) + (after.ru_stime - usage.ru_stime)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited with {proc.returncode}:\n{proc.stderr[-2000:]}")
    row["wall_s"] = wall
    if renderer == "rt":
        with open(stats) as f:
            st = json.load(f)
        s = st["seconds"]
        row.update(render_s=s["render"], rt_load_s=s["load"], rt_bvh_build_s=s["bvh_build"],
                   rt_camera=st["rays"]["camera"], rt_shadow=st["rays"]["shadow"],
                   rt_reflection=st["rays"]["reflection"], rt_refraction=st["rays"]["refraction"],
                   rt_cut_weight=st["cut"]["min_weight"], rt_cut_depth=st["cut"]["max_depth"])
    else:
        t = parse_povray_times(proc.stderr)
        if t.get("trace_threads", threads) != threads:
            raise RuntimeError(f"POV-Ray traced on {t.get('trace_threads')} threads, asked for {threads}")
        row.update(render_s=t["trace"], pov_parse_s=t.get("parse", 0.0), pov_bounding_s=t.get("bounding", 0.0),
                   pov_photon_s=t.get("photon", 0.0), pov_radiosity_s=t.get("radiosity", 0.0),
                   pov_trace_cpu_s=t.get("trace_cpu", ""), **parse_povray_counts(proc.stderr))
    return row, png


def load_rgb(path):
    return np.asarray(Image.open(path).convert("RGB")).astype(np.int16)


def horizon_row(height):
    """The image row where the floor meets the sky, from scenes/whitted.json's camera."""
    eye, target, fov_y = np.array([0.0, 1.2, 7.0]), np.array([0.0, 0.1, 0.0]), 40.0
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    sy = -f[1] / (np.tan(np.radians(fov_y / 2)) * u[1])  # where the ray's y component is 0
    return (1.0 - sy) * height / 2.0


def compare(rt_png, pov_png):
    a, b = load_rgb(rt_png), load_rgb(pov_png)
    d = np.abs(a - b).max(axis=2)
    n = d.size
    h = horizon_row(d.shape[0])
    rows = np.arange(d.shape[0])[:, None]
    near = np.abs(rows + 0.5 - h) <= 3
    return {"horizon_row": h, "over2_near_horizon": int(((d > 2) & near).sum()), "pixels": n, "identical": int((d == 0).sum()), "over1": int((d > 1).sum()),
            "over2": int((d > 2).sum()), "over8": int((d > 8).sum()), "max": int(d.max()),
            "mean": float(np.abs(a - b).mean()), "mean_signed": (a - b).reshape(-1, 3).mean(axis=0).tolist()}


def font(size):
    import matplotlib
    for path in ("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                 os.path.join(matplotlib.get_data_path(), "fonts", "ttf", "DejaVuSans.ttf")):
        if os.path.exists(path):
            return ImageFont.truetype(path, size)
    return ImageFont.load_default()


def side_by_side(rt_png, pov_png, labels, out):
    a, b = Image.open(rt_png).convert("RGB"), Image.open(pov_png).convert("RGB")
    gap, band = 8, 34
    w, h = a.size
    canvas = Image.new("RGB", (2 * w + gap, h + band), "white")
    canvas.paste(a, (0, band))
    canvas.paste(b, (w + gap, band))
    draw = ImageDraw.Draw(canvas)
    f = font(18)
    for i, text in enumerate(labels):
        draw.text((i * (w + gap) + 8, 7), text, fill="black", font=f)
    canvas.save(out)


def median(rows, key):
    return statistics.median(r[key] for r in rows)


def fmt(x):
    return f"{x:.3f}"


def bootstrap(values, seed=1):
    """A bootstrap 95% interval of the median of `values` (2,000 resamples)."""
    rng = random.Random(seed)
    meds = sorted(statistics.median(rng.choices(values, k=len(values))) for _ in range(2000))
    return meds[49], meds[1949]


def paired(results, size, threads, key):
    """rt's figure over POV-Ray's, per run (the two ran in the same round)."""
    rt_rows = {r["run"]: r for r in results[(size, "rt", threads)]}
    pov_rows = {r["run"]: r for r in results[(size, "povray", threads)]}
    return [rt_rows[k][key] / pov_rows[k][key] for k in sorted(rt_rows) if k in pov_rows]


def rt_rays(r):
    return r["rt_camera"] + r["rt_reflection"] + r["rt_refraction"] + r["rt_shadow"]


def pov_rays(r):
    return r["pov_rays"] - r["pov_saved"] + r["pov_shadow_tests"]


def ray_table(lines, results, sizes):
    lines += ["## Rays traced", "",
              "rt's counts from `--stats`; POV-Ray's from its Render Statistics. POV-Ray's \"Rays\" "
              "are its camera, reflected and refracted rays, of which it reports as \"Saved\" those "
              "its adc_bailout then skipped: traced = Rays − Saved. Its \"Shadow Ray Tests\" are one "
              "per light and shading point, as rt's shadow rays are.", "",
              "| size | rt camera | rt reflected | rt refracted | rt cut by weight | rt shadow | "
              "POV-Ray rays − saved | POV-Ray saved | POV-Ray reflected | POV-Ray refracted | "
              "POV-Ray shadow tests |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for size in sizes:
        r = results[(size, "rt", 1)][0]
        p = results[(size, "povray", 1)][0]
        lines.append(f"| {size[0]}×{size[1]} | {r['rt_camera']:,} | {r['rt_reflection']:,} | "
                     f"{r['rt_refraction']:,} | {r['rt_cut_weight']:,} | {r['rt_shadow']:,} | "
                     f"{p['pov_rays'] - p['pov_saved']:,} | {p['pov_saved']:,} | {p['pov_reflected']:,} | "
                     f"{p['pov_refracted']:,} | {p['pov_shadow_tests']:,} |")
    lines.append("")
    r = results[(SCENE_SIZE, "rt", 1)][0]
    p = results[(SCENE_SIZE, "povray", 1)][0]
    lines.append(
        f"At {SCENE_SIZE[0]}×{SCENE_SIZE[1]}: POV-Ray's reflected rays less those it saved, "
        f"{p['pov_reflected'] - p['pov_saved']:,}, are rt's {r['rt_reflection']:,} "
        f"(rt cuts {r['rt_cut_weight']:,} children by weight where POV-Ray saves {p['pov_saved']:,}); "
        f"refracted {p['pov_refracted']:,} against {r['rt_refraction']:,}. The shadow tests differ by "
        f"{p['pov_shadow_tests'] - r['rt_shadow']:+,} ({p['pov_shadow_tests'] / r['rt_shadow']:.2f}×): "
        "rt traces no shadow ray to a light behind the surface (N·L ≤ 0) and none past a weight cut, "
        "and counts a shadow ray through the glass once, where POV-Ray counts each test it makes "
        "(this file measures the counts, not which of those accounts for how much). The per-ray "
        "ratios below divide each renderer's time by the rays it reports.")
    lines.append("")


def write_markdown(path, args, version, results, sizes, cmp640, load_before, load_after, identical):
    lines = ["# rt against POV-Ray 3.7", ""]
    lines += [f"The classic Whitted scene, `{SCENE}` in rt and its hand-written equivalent `{POV_SCENE}` in "
              f"{version}, no antialiasing, {args.runs} timed runs per configuration (after one untimed "
              "warm-up each), the four configurations of a size alternating run by run. Render: rt's "
              "`seconds.render` from `--stats` (no scene load, no BVH build); POV-Ray's \"Trace Time\" "
              "(no parse, no bounding; no photons or radiosity here). Ratios are paired per run (rt's "
              "run over POV-Ray's of the same round), with the median and a bootstrap 95% interval of "
              "it; below 1 means rt took less time.", ""]
    lines += [f"Load average (1 min) before / after: {load_before:.2f} / {load_after:.2f} on "
              f"{os.cpu_count()} logical cores.", ""]
    lines += ["| size | threads | rt render s | POV-Ray trace s | render rt/POV-Ray | 95% interval | "
              "per ray rt/POV-Ray | rt CPU s | POV-Ray CPU s | CPU rt/POV-Ray | 95% interval |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for size in sizes:
        for threads in THREADS:
            rt_rows = results[(size, "rt", threads)]
            pov_rows = results[(size, "povray", threads)]

            def cell(rows, key):
                v = [r[key] for r in rows]
                return f"{fmt(statistics.median(v))} ({fmt(min(v))}–{fmt(max(v))})"
            render = paired(results, size, threads, "render_s")
            cpu = paired(results, size, threads, "cpu_s")
            per_ray = statistics.median(render) * (pov_rays(pov_rows[0]) / rt_rays(rt_rows[0]))
            lo, hi = bootstrap(render)
            clo, chi = bootstrap(cpu)
            lines.append(f"| {size[0]}×{size[1]} | {threads} | {cell(rt_rows, 'render_s')} | "
                         f"{cell(pov_rows, 'render_s')} | **{statistics.median(render):.2f}** | "
                         f"{lo:.2f}–{hi:.2f} | {per_ray:.2f} | {fmt(median(rt_rows, 'cpu_s'))} | "
                         f"{fmt(median(pov_rows, 'cpu_s'))} | {statistics.median(cpu):.2f} | "
                         f"{clo:.2f}–{chi:.2f} |")
    lines.append("")
    lines.append("CPU: user + sys of the whole child process (getrusage), start-up, load and output "
                 "included, every thread's time counted. Per ray: the render ratio times POV-Ray's "
                 "rays over rt's (rays and shadow tests, next section).")
    lines.append("")
    ray_table(lines, results, sizes)
    lines += ["## Whole processes", "",
              "Wall time around `subprocess.run`. POV-Ray's process lasts far longer than its trace: "
              "most of it is start-up and shut-down with its CPU idle, so the wall ratio says more "
              "about that than about tracing.", "",
              "| size | threads | rt wall s | POV-Ray wall s | wall rt/POV-Ray |", "|---|---|---|---|---|"]
    for size in sizes:
        for threads in THREADS:
            w = paired(results, size, threads, "wall_s")
            lines.append(f"| {size[0]}×{size[1]} | {threads} | {fmt(median(results[(size, 'rt', threads)], 'wall_s'))} | "
                         f"{fmt(median(results[(size, 'povray', threads)], 'wall_s'))} | {statistics.median(w):.2f} |")
    lines.append("")
    pov_overhead = []
    for size in sizes:
        for threads in THREADS:
            rows = results[(size, "povray", threads)]
            pov_overhead.append(statistics.median(r["wall_s"] - r["render_s"] - r["pov_parse_s"] - r["pov_bounding_s"]
                                                  for r in rows))
    rt_overhead = []
    for size in sizes:
        for threads in THREADS:
            rows = results[(size, "rt", threads)]
            rt_overhead.append(statistics.median(r["wall_s"] - r["render_s"] for r in rows))
    lines.append(f"Wall time outside the render: POV-Ray {min(pov_overhead):.2f}–{max(pov_overhead):.2f} s per "
                 f"process (start-up, output, shut-down; parse and bounding are a few ms), rt "
                 f"{min(rt_overhead):.3f}–{max(rt_overhead):.3f} s (load, BVH build, PNG, start-up).")
    lines.append("")
    lines += ["## Command lines", "", "Run from the repository root (`<tmp>` is a temporary directory under /tmp, "
              "which POV-Ray's default `povray.conf` lets it write):", "", "```"]
    for size in sizes:
        lines.append(" ".join(rt_command(os.path.relpath(args.rt, ROOT) if os.path.isabs(args.rt) else args.rt,
                                         size, 1, "<tmp>.png", "<tmp>.json")) + "    # and --threads 2")
        lines.append(" ".join(povray_command("povray", size, 1, "<tmp>.png")) + "    # and +WT2")
    lines += ["```", ""]
    lines += ["## Images", "", "![rt left, POV-Ray right](peers_povray.png)", ""]
    c = cmp640
    lines.append(f"At {SCENE_SIZE[0]}×{SCENE_SIZE[1]}, over {c['pixels']:,} pixels (8-bit sRGB, largest channel "
                 f"difference): {c['identical']:,} identical, {c['over1']:,} differ by more than 1/255, "
                 f"{c['over2']:,} by more than 2/255, {c['over8']:,} by more than 8/255; largest {c['max']}/255, "
                 f"mean absolute {c['mean']:.4f}/255. Of the pixels over 2/255, {c['over2_near_horizon']:,} lie within 3 rows "
                 f"of the horizon (row {c['horizon_row']:.1f}), where checker cells are far smaller than a pixel "
                 "and each renderer's rounding picks the colour.")
    lines.append("")
    lines.append("Every run of a renderer at one size gave the same pixels on 1 and 2 threads: "
                 + ("yes." if identical else "no (see the CSV)."))
    lines += ["", "## Where the two scenes differ", ""]
    lines += [f"- {d}" for d in DIFFERENCES]
    lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rt", help="the rt binary")
    p.add_argument("out_dir", help="where peers_povray.{csv,md,png} go")
    p.add_argument("--runs", type=int, default=10, help="timed runs per configuration (default 10)")
    p.add_argument("--sizes", default="640x480,1024x768", help="comma-separated WxH (default 640x480,1024x768)")
    p.add_argument("--povray", default=shutil.which("povray") or "povray", help="the povray binary")
    args = p.parse_args()
    if args.runs < 1:
        p.error("--runs must be at least 1")
    args.rt = os.path.abspath(args.rt)
    if not os.access(args.rt, os.X_OK):
        p.error(f"{args.rt} is not an executable")
    if not shutil.which(args.povray):
        p.error(f"{args.povray} not found (Debian: apt-get install povray)")
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    if SCENE_SIZE not in sizes:
        p.error(f"--sizes must include {SCENE_SIZE[0]}x{SCENE_SIZE[1]} (the side-by-side image)")
    os.makedirs(args.out_dir, exist_ok=True)

    version = povray_version(args.povray)
    load_before = os.getloadavg()[0]
    configs = [(r, t) for t in THREADS for r in RENDERERS]  # rt 1, POV 1, rt 2, POV 2
    results = {}
    rows = []
    images = {}
    with tempfile.TemporaryDirectory(prefix="povray_peer_", dir="/tmp") as tmp:
        for size in sizes:
            for renderer, threads in configs:  # warm-up, untimed
                run_once(renderer, size, threads, tmp, "warmup", args)
            for run in range(args.runs):
                order = configs if run % 2 == 0 else configs[::-1]
                for position, (renderer, threads) in enumerate(order):
                    row, png = run_once(renderer, size, threads, tmp, f"r{run}", args)
                    # POV-Ray's PNG carries its render time in text chunks: hash the pixels.
                    digest = hashlib.sha256(load_rgb(png).tobytes()).hexdigest()
                    row.update(run=run, order=position, pixels_sha256=digest[:16])
                    rows.append(row)
                    results.setdefault((size, renderer, threads), []).append(row)
                    images[(size, renderer, threads)] = png
                    print(f"{size[0]}x{size[1]} {renderer:6s} {threads} thread(s) run {run}: wall {row['wall_s']:.3f} s, "
                          f"render {row['render_s']:.3f} s", flush=True)
        rt_png = images[(SCENE_SIZE, "rt", 2)]
        pov_png = images[(SCENE_SIZE, "povray", 2)]
        cmp640 = compare(rt_png, pov_png)
        side_by_side(rt_png, pov_png, ["rt (scenes/whitted.json)", "POV-Ray 3.7 (bench/peers/whitted.pov)"],
                     os.path.join(args.out_dir, "peers_povray.png"))
    load_after = os.getloadavg()[0]
    identical = all(len({r["pixels_sha256"] for r in rows if r["renderer"] == ren and (r["width"], r["height"]) == s}) == 1
                    for ren in RENDERERS for s in sizes)

    fields = ["width", "height", "renderer", "threads", "run", "order", "wall_s", "render_s", "rt_load_s",
              "rt_bvh_build_s", "pov_parse_s", "pov_bounding_s", "pov_photon_s", "pov_radiosity_s",
              "pov_trace_cpu_s", "cpu_s", "rt_camera", "rt_shadow", "rt_reflection", "rt_refraction",
              "rt_cut_weight", "rt_cut_depth", "pov_rays", "pov_saved", "pov_shadow_tests",
              "pov_shadow_blocked", "pov_reflected", "pov_refracted", "pixels_sha256"]
    with open(os.path.join(args.out_dir, "peers_povray.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in r.items()})
    write_markdown(os.path.join(args.out_dir, "peers_povray.md"), args, version, results, sizes, cmp640,
                   load_before, load_after, identical)
    print(f"wrote {os.path.join(args.out_dir, 'peers_povray.csv')}, .md, .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
