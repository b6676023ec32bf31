"""Texture filtering: the 1-spp error of unfiltered and footprint-filtered lookups against a
1024-spp box-filtered reference, and what each costs. Writes OUT_DIR/texture_filtering.md and
OUT_DIR/texture_filtering.csv,
and OUT_DIR/texture_filtering.png (each mode's render beside the reference).

usage: texture_filtering.py RT_BINARY OUT_DIR [--runs N] [--size WxH]

Scenes:
- plane: a textured ground plane seen to the horizon (an OBJ quad 400 units wide whose texture
  coordinates repeat a 64 x 64 two-colour checker image 200 times, through its mtllib's map_Kd),
  written to a temporary folder;
- checker: the same view of a plane with the procedural checker (1-unit cells);
- TextureLinearInterpolationTest (../shared/scenes-ext/khronos), whose sampler asks for LINEAR
  without mipmaps: `sampler` honours it, `mipmap` forces footprint filtering.

The reference is `rt render --spp 1024 --texture-filter off`: 32 x 32 stratified samples per pixel,
each a point lookup, averaged with equal weights (a box filter over the pixel). Each 1-spp render
is compared with it by `rt render --compare` (RMSE over every channel of the float image). Render
times are rt's own (--stats "render" seconds) at twice the size on one thread (larger renders on
one core vary less on a shared machine), the median of N runs interleaved across the modes of a
scene, and the time ratio is taken per run against the same run's unfiltered render.
"""
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

from PIL import Image

SHARED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "scenes-ext")
GOAL_ERROR_RATIO = 3.0  # at least 3x lower RMSE
GOAL_TIME_RATIO = 1.2   # for at most 20% more time

CAMERA = {"from": [0, 1.5, 6], "to": [0, 0.6, -20], "fov_y": 50}


def write_plane_scene(folder):
    tile = Image.new("RGB", (64, 64))
    for y in range(64):
        for x in range(64):
            tile.putpixel((x, y), (230, 200, 40) if ((x // 8) + (y // 8)) % 2 else (40, 60, 200))
    tile.save(os.path.join(folder, "checker.png"))
    with open(os.path.join(folder, "ground.mtl"), "w") as f:
        f.write("newmtl ground\nKd 1 1 1\nKs 0 0 0\nmap_Kd checker.png\n")
    with open(os.path.join(folder, "ground.obj"), "w") as f:
        f.write("mtllib ground.mtl\nusemtl ground\n")
        f.write("v -200 0 -200\nv 200 0 -200\nv 200 0 200\nv -200 0 200\n")
        f.write("vt 0 0\nvt 200 0\nvt 200 200\nvt 0 200\nvn 0 1 0\n")
        f.write("f 1/1/1 4/4/1 3/3/1 2/2/1\n")
    lights = [{"type": "directional", "direction": [0.3, -1, -0.4], "color": [1, 1, 1]}]
    scenes = {}
    for name, objects in [("plane", [{"type": "mesh", "file": "ground.obj"}]),
                          ("checker", [{"type": "plane", "material": "checker"}])]:
        scene = {"image": {"width": 320, "height": 240}, "camera": CAMERA, "lights": lights,
                 "render": {"background": [0.6, 0.7, 0.9], "ambient": [0.1, 0.1, 0.1]},
                 "materials": {"checker": {"diffuse": [0.9, 0.8, 0.15],
                                           "checker": {"color": [0.15, 0.25, 0.8], "size": 1}}},
                 "objects": objects}
        path = os.path.join(folder, name + ".json")
        with open(path, "w") as f:
            json.dump(scene, f)
        scenes[name] = path
    return scenes


def render(rt, scene, out, size, extra, compare=None):
    stats = out + ".json"
    cmd = [rt, "render", scene, "-q", "--width", str(size[0]), "--height", str(size[1]),
           "-o", out, "--stats", stats] + extra
    if compare:
        cmd += ["--compare", compare, "--tolerance", "1e9"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"texture_filtering.py: {' '.join(cmd)} failed:\n{done.stderr}")
    with open(stats) as f:
        seconds = json.load(f)["seconds"]["render"]
    rmse = None
    if compare:
        match = re.search(r"RMSE ([0-9.eE+-]+)", done.stdout + done.stderr)
        rmse = float(match.group(1))
    return seconds, rmse


def write_sheet(pngs, rows, out):
    """One row per scene: each mode's 1-spp render, then the reference, at half size."""
    images = [Image.open(p).convert("RGB") for p in pngs]
    w, h = images[0].width // 2, images[0].height // 2
    columns = max(n for _, n in rows)
    sheet = Image.new("RGB", (w * columns, h * len(rows)), (255, 255, 255))
    k = 0
    for r, (_, n) in enumerate(rows):
        for c in range(n):
            sheet.paste(images[k].resize((w, h), Image.BOX), (c * w, r * h))
            k += 1
    sheet.save(out)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    rt, out_dir = args[0], args[1]
    runs, size = 11, (640, 480)
    if "--runs" in args:
        runs = int(args[args.index("--runs") + 1])
    if "--size" in args:
        size = tuple(int(v) for v in args[args.index("--size") + 1].split("x"))
    tmp = tempfile.mkdtemp(prefix="rt-texture-filtering-")
    scenes = write_plane_scene(tmp)
    cases = [("plane to the horizon (image texture)", scenes["plane"], ["off", "sampler"]),
             ("checker plane (procedural)", scenes["checker"], ["off", "sampler"])]
    sample = os.path.join(SHARED, "khronos", "TextureLinearInterpolationTest", "glTF-Binary",
                          "TextureLinearInterpolationTest.glb")
    if os.path.exists(sample):
        cases.append(("TextureLinearInterpolationTest", sample, ["off", "sampler", "mipmap"]))
    else:
        print(f"texture_filtering.py: {sample} absent; that case skipped")
    rows, sheet, sheet_rows = [], [], []
    for label, scene, modes in cases:
        ref = os.path.join(tmp, "ref.exr")
        ref_seconds, _ = render(rt, scene, ref, size, ["--spp", "1024", "--texture-filter", "off"])
        rmse = {}
        for m in modes:  # deterministic: one render per mode
            _, rmse[m] = render(rt, scene, os.path.join(tmp, f"{m}.exr"), size,
                                ["--texture-filter", m], compare=ref)
            png = os.path.join(tmp, f"{len(sheet)}-{m}.png")
            render(rt, scene, png, size, ["--texture-filter", m])
            sheet.append(png)
        png = os.path.join(tmp, f"{len(sheet)}-reference.png")
        render(rt, scene, png, size, ["--spp", "1024", "--texture-filter", "off"])
        sheet.append(png)
        sheet_rows.append((label, len(modes) + 1))
        times = {m: [] for m in modes}
        timed = (2 * size[0], 2 * size[1])
        for _ in range(runs):
            for m in modes:
                out = os.path.join(tmp, f"timed-{m}.png")
                if os.path.exists(out):
                    os.remove(out)
                seconds, _ = render(rt, scene, out, timed, ["--texture-filter", m, "--threads", "1"])
                times[m].append(seconds)
        for m in modes:
            ratios = [t / u for t, u in zip(times[m], times["off"])]
            rows.append({"scene": label, "mode": m, "rmse": rmse[m],
                         "error_ratio": rmse["off"] / rmse[m] if rmse[m] > 0 else float("inf"),
                         "seconds": statistics.median(times[m]),
                         "time_ratio": statistics.median(ratios),
                         "time_ratio_lo": min(ratios), "time_ratio_hi": max(ratios),
                         "reference_seconds": ref_seconds})
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "texture_filtering.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["# Texture filtering: error against a box-filtered reference, and cost", "",
             f"Generated by `bench/texture_filtering.py`. Errors at {size[0]}×{size[1]}, 1 sample per "
             f"pixel, against `--spp 1024 --texture-filter off` (32×32 point samples per pixel, box "
             f"filter). Times: rt's render seconds at {2 * size[0]}×{2 * size[1]} on one thread, "
             f"median of {runs} interleaved runs; the time ratio is the median of per-run ratios to "
             "that run's unfiltered render (min–max beside it). "
             f"Goal: at least {GOAL_ERROR_RATIO:g}× lower RMSE for at most "
             f"{(GOAL_TIME_RATIO - 1) * 100:.0f}% more time.", "",
             "| scene | --texture-filter | RMSE | error ÷ unfiltered's | render s | time ratio (min–max) | goal |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        goal = ""
        if r["mode"] != "off":
            met = r["error_ratio"] >= GOAL_ERROR_RATIO and r["time_ratio"] <= GOAL_TIME_RATIO
            goal = "met" if met else "missed"
        lines.append(f"| {r['scene']} | `{r['mode']}` | {r['rmse']:.4g} | "
                     f"{1 / r['error_ratio']:.3f} ({r['error_ratio']:.2f}× lower) | "
                     f"{r['seconds']:.4f} | {r['time_ratio']:.3f} ({r['time_ratio_lo']:.2f}–"
                     f"{r['time_ratio_hi']:.2f}) | {goal} |")
    lines += ["", "`texture_filtering.png`: one row per scene, each mode's 1-spp render in the order "
              "above, then the reference (half size).", "",
              "`off` is the unfiltered lookup (bilinear on the full-size image, the checker "
              "point-sampled); `sampler` follows each texture's sampler (TextureLinearInterpolationTest "
              "asks for LINEAR without mipmaps, so `sampler` leaves it as written there); `mipmap` "
              "forces footprint filtering on every texture."]
    write_sheet(sheet, sheet_rows, os.path.join(out_dir, "texture_filtering.png"))
    with open(os.path.join(out_dir, "texture_filtering.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
