"""Start-up and memory of textured glTF models: time to the first tile and peak RSS of
`rt render` on Duck and CesiumMilkTruck (../shared/scenes-ext), textured and with their textures
stripped. Writes OUT_DIR/texture_startup.md and OUT_DIR/texture_startup.csv.

usage: texture_startup.py RT_BINARY OUT_DIR [--runs N] [--baseline OLD_RT_BINARY]

The goal, per model: the first tile within 0.15 s of the launch, and a peak RSS of at most twice
the untextured model's plus its decoded texels (width × height × 16 bytes per texture). The
stripped copy is the same GLB with "textures", "images" and "samplers" dropped and every texture
reference removed from the materials (written to a temporary folder). The first tile is timed as
bench/startup.py times it (the launcher's clock before the launch, rt's wall-clock time of the
first tile from --stats); peak RSS is the kernel's ru_maxrss of the finished process (os.wait4).
Whether the OpenImageIO module was loaded is read from the dynamic loader's LD_DEBUG=files log
of one more run. With --baseline, the other binary (e.g. rt before PNG and JPEG were decoded in
process) is measured the same way, in the same rounds, and reported beside it.
"""
import csv
import json
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import time

MODELS = [("Duck", "khronos/Duck/glTF-Binary/Duck.glb"),
          ("CesiumMilkTruck", "khronos/CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb")]
GOAL_FIRST_TILE = 0.15  # seconds after the launch


def read_glb(path):
    with open(path, "rb") as f:
        data = f.read()
    json_length = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + json_length])
    return data, gltf, data[20 + json_length:]  # the chunks after JSON, BIN's header included


def strip_textures(value):
    """Every texture reference (a "...Texture" object with an "index") removed, recursively."""
    if isinstance(value, dict):
        return {k: strip_textures(v) for k, v in value.items()
                if not (k.endswith("Texture") and isinstance(v, dict) and "index" in v)}
    if isinstance(value, list):
        return [strip_textures(v) for v in value]
    return value


def write_stripped(path, out_path):
    _, gltf, rest = read_glb(path)
    for key in ("textures", "images", "samplers"):
        gltf.pop(key, None)
    gltf["materials"] = strip_textures(gltf.get("materials", []))
    text = json.dumps(gltf, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    with open(out_path, "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)


def image_size(data):
    """Width and height of a PNG or JPEG from its header."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return struct.unpack(">II", data[16:24])
    at = 2
    while at + 9 < len(data) and data[at] == 0xFF:
        marker, length = data[at + 1], struct.unpack(">H", data[at + 2:at + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2, 0xC3, 0xC9, 0xCA):
            height, width = struct.unpack(">HH", data[at + 5:at + 9])
            return width, height
        at += 2 + length
    raise ValueError("no JPEG frame header")


def texel_bytes(path):
    """Bytes of the decoded texels rt keeps: base colour and emissive textures, 16 per texel."""
    _, gltf, rest = read_glb(path)
    binary = rest[8:]
    used = set()
    for m in gltf.get("materials", []):
        for ref in (m.get("pbrMetallicRoughness", {}).get("baseColorTexture"), m.get("emissiveTexture")):
            if ref is not None:
                used.add(gltf["textures"][ref["index"]]["source"])
    total = 0
    for i in sorted(used):
        view = gltf["bufferViews"][gltf["images"][i]["bufferView"]]
        start = view.get("byteOffset", 0)
        width, height = image_size(binary[start:start + view["byteLength"]])
        total += width * height * 16
    return total


def run_once(rt, model, tmp):
    png, stats = os.path.join(tmp, "out.png"), os.path.join(tmp, "stats.json")
    t0 = time.time()
    proc = subprocess.Popen([rt, "render", model, "-q", "-o", png, "--stats", stats],
                            stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"{rt} render {model} failed with status {proc.returncode}")
    with open(stats) as f:
        startup = json.load(f)["startup"]
    return startup["first_tile_unix"] - t0, usage.ru_maxrss * 1024


def module_loaded(rt, model, tmp):
    env = dict(os.environ, LD_DEBUG="files")
    log = subprocess.run([rt, "render", model, "-q", "-o", os.path.join(tmp, "out.png")],
                         env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True).stderr
    return "librt_oiio" in log


def summary(values):
    return statistics.median(values), min(values), max(values)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    rt, out_dir = args[0], args[1]
    runs = int(args[args.index("--runs") + 1]) if "--runs" in args else 11
    binaries = [("after", rt)]
    if "--baseline" in args:
        binaries.insert(0, ("before", args[args.index("--baseline") + 1]))
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    shared = os.path.join(root, "..", "shared", "scenes-ext")
    os.makedirs(out_dir, exist_ok=True)
    md_path = os.path.join(out_dir, "texture_startup.md")
    if not os.path.isdir(shared):
        with open(md_path, "w") as f:
            f.write("# Start-up of textured glTF\n\nNot measured: ../shared/scenes-ext is absent.\n")
        print(f"texture_startup: {shared} is absent; nothing measured")
        return
    load_before = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, relative in MODELS:
            textured = os.path.join(shared, relative)
            stripped = os.path.join(tmp, name + "-untextured.glb")
            write_stripped(textured, stripped)
            texels = texel_bytes(textured)
            samples = {(label, variant): ([], []) for label, _ in binaries
                       for variant in ("textured", "untextured")}
            for _ in range(runs):  # rounds: every binary and variant once per round
                for label, binary in binaries:
                    for variant, model in (("textured", textured), ("untextured", stripped)):
                        tile, rss = run_once(binary, model, tmp)
                        samples[(label, variant)][0].append(tile)
                        samples[(label, variant)][1].append(rss)
            for label, binary in binaries:
                untextured_rss = statistics.median(samples[(label, "untextured")][1])
                for variant in ("textured", "untextured"):
                    tiles, rsses = samples[(label, variant)]
                    rows.append({
                        "model": name, "binary": label, "variant": variant, "runs": runs,
                        "first_tile_s": summary(tiles), "peak_rss_bytes": summary(rsses),
                        "texel_bytes": texels if variant == "textured" else 0,
                        "rss_goal_bytes": 2 * (untextured_rss + texels) if variant == "textured" else None,
                        "module_loaded": module_loaded(binary, textured if variant == "textured" else stripped, tmp),
                    })
    load_after = os.getloadavg()

    with open(os.path.join(out_dir, "texture_startup.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "binary", "variant", "runs", "first_tile_s_median", "first_tile_s_min",
                    "first_tile_s_max", "peak_rss_mb_median", "peak_rss_mb_min", "peak_rss_mb_max",
                    "texel_mb", "rss_goal_mb", "oiio_module_loaded"])
        for r in rows:
            t, m = r["first_tile_s"], r["peak_rss_bytes"]
            w.writerow([r["model"], r["binary"], r["variant"], r["runs"], *(f"{x:.4f}" for x in t),
                        *(f"{x / 1e6:.1f}" for x in m), f"{r['texel_bytes'] / 1e6:.1f}",
                        "" if r["rss_goal_bytes"] is None else f"{r['rss_goal_bytes'] / 1e6:.1f}",
                        int(r["module_loaded"])])

    def fmt_t(t):
        return f"{t[0] * 1000:.0f} ms ({t[1] * 1000:.0f}–{t[2] * 1000:.0f})"

    def fmt_m(m):
        return f"{m[0] / 1e6:.1f} MB ({m[1] / 1e6:.1f}–{m[2] / 1e6:.1f})"

    lines = ["# Start-up of textured glTF", "",
             f"`rt render MODEL` (640×480, PNG), {runs} runs of each binary and variant, interleaved; "
             "median (min–max). First tile: seconds from the launch to the first finished tile. "
             "Peak RSS: ru_maxrss of the process. Untextured: the same GLB with its textures, "
             "images and samplers removed. Texels: the decoded textures rt keeps, width × height × "
             "16 bytes each.", "",
             f"Load average before / after: {' '.join(f'{x:.2f}' for x in load_before)} / "
             f"{' '.join(f'{x:.2f}' for x in load_after)} (2 cores shared with other work: "
             "the times are noisy; the ranges show how much).", "",
             "| model | binary | variant | first tile | peak RSS | texels | OpenImageIO module loaded |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['model']} | {r['binary']} | {r['variant']} | {fmt_t(r['first_tile_s'])} | "
                     f"{fmt_m(r['peak_rss_bytes'])} | {r['texel_bytes'] / 1e6:.1f} MB | "
                     f"{'yes' if r['module_loaded'] else 'no'} |")
    lines += ["", f"Goal (the binary measured, `{rt}`): first tile ≤ {GOAL_FIRST_TILE * 1000:.0f} ms, "
              "peak RSS ≤ 2 × (untextured peak RSS + texels), OpenImageIO not loaded.", ""]
    for r in rows:
        if r["binary"] != "after" or r["variant"] != "textured":
            continue
        tile_ok = r["first_tile_s"][0] <= GOAL_FIRST_TILE
        rss_ok = r["peak_rss_bytes"][0] <= r["rss_goal_bytes"]
        lines.append(f"- {r['model']}: first tile {r['first_tile_s'][0] * 1000:.0f} ms "
                     f"({'met' if tile_ok else 'missed'}); peak RSS {r['peak_rss_bytes'][0] / 1e6:.1f} MB "
                     f"against {r['rss_goal_bytes'] / 1e6:.1f} MB ({'met' if rss_ok else 'missed'}); "
                     f"module {'loaded (missed)' if r['module_loaded'] else 'not loaded (met)'}.")
    lines.append("")
    with open(md_path, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
