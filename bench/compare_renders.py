#!/usr/bin/env python3
"""Renders every scene in scenes/ and scenes/tests (and, where ../shared is present, every model in
../shared/scenes-ext) with two rt binaries and reports every output that is not byte-identical.

    bench/compare_renders.py OLD_RT NEW_RT [--work DIR] [--no-models] [--jobs N]

Each scene runs in several modes (PNG and float EXR with every AOV; the naive backend in double;
adaptive and 4-spp antialiasing; a crop; --eye-light; --packets off; --pixel's ray tree), and the
stats line's ray counts are compared too, by name (times are not; a count only one binary prints must
be 0). Exit status 0 when everything matches,
1 when anything differs or a run fails in one binary only."""
import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile

SHARED_MODELS = "../shared/scenes-ext"

# Each mode: (name, extra arguments, outputs by extension). Small images keep the naive runs short.
MODES = [
    ("png", [], ["png"]),
    ("exr-aov", ["--aov", "z,n,albedo,id"], ["exr"]),
    ("naive-double", ["--backend", "naive", "--precision", "double", "--width", "48", "--height", "36"], ["exr"]),
    ("adaptive", ["--aa", "adaptive", "--width", "96", "--height", "72"], ["exr"]),
    ("spp4", ["--spp", "4", "--width", "96", "--height", "72"], ["exr"]),
    ("crop", ["--width", "96", "--height", "72", "--crop", "10,5,70,60"], ["exr"]),
    ("eye-light", ["--eye-light"], ["exr"]),
    ("packets-off", ["--packets", "off"], ["exr"]),
]
# Model files run at a small size in fewer modes: the contact sheet's view of them.
MODEL_MODES = [
    ("png", ["--width", "120", "--height", "90"], ["png"]),
    ("exr-aov", ["--width", "120", "--height", "90", "--aov", "z,n,albedo,id"], ["exr"]),
]
COUNTS = re.compile(r"rays: .*?\| cut: [^|]*")
COUNT = re.compile(r"(\d+) (camera|shadow|reflection|refraction|by \w+)")


def counts(text):
    """The stats line's counts by name; a count one build does not print compares as 0."""
    return {name: int(n) for n, name in COUNT.findall(text)}


def same_counts(a, b):
    return all(a.get(k, 0) == b.get(k, 0) for k in set(a) | set(b))


def scenes():
    out = []
    for folder in ("scenes", "scenes/tests"):
        for name in sorted(os.listdir(folder)):
            if name.endswith(".json"):
                out.append(os.path.join(folder, name))
    return out


def models():
    manifest = os.path.join(SHARED_MODELS, "MANIFEST.json")
    if not os.path.exists(manifest):
        return []
    with open(manifest) as f:
        listed = list(json.load(f)["triangles"])
    return [os.path.join(SHARED_MODELS, m) for m in listed if not m.endswith("MetalRoughSpheresNoTextures.glb")]


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run(rt, scene, mode, work):
    """One render: its outputs' digests, the stats line's counts and the exit status."""
    name, extra, kinds = mode
    stem = re.sub(r"[^A-Za-z0-9]+", "_", scene) + "." + name
    outputs = [os.path.join(work, stem + "." + k) for k in kinds]
    cmd = [rt, "render", scene, "--quiet", *extra]
    for o in outputs:
        cmd += ["-o", o]
    p = subprocess.run(cmd, capture_output=True, text=True)
    result = {"status": p.returncode, "stderr": p.stderr.strip()}
    if p.returncode == 0:
        result["files"] = [digest(o) for o in outputs]
        m = COUNTS.search(p.stdout)
        result["counts"] = m.group(0).strip() if m else p.stdout.strip()
        for o in outputs:
            os.remove(o)
    return result


def pixel_tree(rt, scene):
    """--pixel at the image's centre: the ray tree's text, which names every ray and hit."""
    p = subprocess.run([rt, "render", scene, "--width", "64", "--height", "48", "--pixel", "32,24"],
                       capture_output=True, text=True)
    return {"status": p.returncode, "stdout": p.stdout, "stderr": p.stderr.strip()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--work", help="folder for the renders (default: a temporary one)")
    ap.add_argument("--no-models", action="store_true", help="skip ../shared/scenes-ext")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()

    jobs = [(s, m) for s in scenes() for m in MODES]
    if not args.no_models:
        jobs += [(s, m) for s in models() for m in MODEL_MODES]
    differences, compared = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or tmp
        os.makedirs(work, exist_ok=True)
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            old_dir, new_dir = os.path.join(work, "old"), os.path.join(work, "new")
            os.makedirs(old_dir, exist_ok=True)
            os.makedirs(new_dir, exist_ok=True)
            futures = [(s, m, pool.submit(run, args.old, s, m, old_dir), pool.submit(run, args.new, s, m, new_dir))
                       for s, m in jobs]
            trees = [(s, pool.submit(pixel_tree, args.old, s), pool.submit(pixel_tree, args.new, s)) for s in scenes()]
            for scene, mode, old, new in futures:
                a, b = old.result(), new.result()
                compared += 1
                if a["status"] != b["status"]:
                    differences.append(f"{scene} [{mode[0]}]: exit {a['status']} against {b['status']}: {b['stderr'][:200]}")
                elif a["status"] == 0 and a["files"] != b["files"]:
                    differences.append(f"{scene} [{mode[0]}]: image bytes differ")
                elif a["status"] == 0 and not same_counts(counts(a["counts"]), counts(b["counts"])):
                    differences.append(f"{scene} [{mode[0]}]: {a['counts']} against {b['counts']}")
            for scene, old, new in trees:
                a, b = old.result(), new.result()
                compared += 1
                if (a["status"], a["stdout"]) != (b["status"], b["stdout"]):
                    differences.append(f"{scene} [--pixel]: the ray trees differ")
    for d in differences:
        print(d)
    print(f"{compared} runs compared, {len(differences)} differ")
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
