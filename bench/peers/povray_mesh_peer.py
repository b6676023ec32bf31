#!/usr/bin/python3
"""rt against POV-Ray 3.7 on the mesh twin of the Whitted scene: scenes/whitted.json and
bench/peers/whitted.pov with the plastic sphere replaced by a generated closed mesh of about
100,000 triangles, written for rt as an OBJ and for POV-Ray as a `mesh2`.

usage: povray_mesh_peer.py RT_BINARY GEN_MESH OUT_DIR [--runs N] [--sizes 1024x768] [--povray PATH]

GEN_MESH is rt_gen_mesh: it writes the cube-sphere (radius 1 ± 7%, 12k² triangles, k = 91:
99,372 triangles). Its vertices are scaled by the sphere's radius 0.6 and moved to its centre
(-2.7, -0.4, -1.0) here, in double, and printed with 9 significant digits into both files, so both
renderers read the same float vertices; both shade the mesh flat (no normals in either file) with
the sphere's material. Everything else is the two Whitted twins unchanged. Runs, timing and ray
counts as bench/peers/povray_peer.py (whose functions this uses): each configuration warmed up once,
then N timed runs alternating, the order reversed every other run; rt's `seconds.render` against
POV-Ray's "Trace Time", paired per run with a bootstrap 95% interval, per image and per ray; CPU
time of the whole child. Writes OUT_DIR/peers_povray_mesh.csv, .md and .png (rt left, POV-Ray
right, at the first size).
"""
import argparse
import csv
import hashlib
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import povray_peer as pp  # noqa: E402  (beside this file)

TRIANGLES = 100000
SPHERE_JSON = {"type": "sphere", "center": [-2.7, -0.4, -1.0], "radius": 0.6, "material": "plastic"}
CENTRE, RADIUS = tuple(SPHERE_JSON["center"]), SPHERE_JSON["radius"]
SPHERE_POV = re.compile(r"sphere \{\n  <-2\.7, -0\.4, -1\.0>, 0\.6\n(.*?)\n\}\n", re.S)


def read_obj(path):
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vertices.append(tuple(float(x) for x in line.split()[1:4]))
            elif line.startswith("f "):
                faces.append(tuple(int(x.split("/")[0]) - 1 for x in line.split()[1:4]))
    return vertices, faces


def write_twins(gen_mesh, tmp):
    """The mesh twin in tmp: ball.obj, scene.json (with icosahedron.obj beside it), scene.pov."""
    subprocess.run([gen_mesh, tmp, "--triangles", str(TRIANGLES), "--name", "ball100k"], check=True,
                   capture_output=True)
    vertices, faces = read_obj(os.path.join(tmp, "ball100k.obj"))
    placed = [tuple(f"{c * RADIUS + o:.9g}" for c, o in zip(v, CENTRE)) for v in vertices]
    with open(os.path.join(tmp, "ball.obj"), "w") as f:
        f.writelines(f"v {x} {y} {z}\n" for x, y, z in placed)
        f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)
    with open(os.path.join(pp.ROOT, pp.SCENE)) as f:
        scene = json.load(f)
    objects = scene["objects"]
    if SPHERE_JSON not in objects:
        raise RuntimeError(f"{pp.SCENE} no longer holds the plastic sphere {SPHERE_JSON}")
    objects[objects.index(SPHERE_JSON)] = {"type": "mesh", "file": "ball.obj", "material": "plastic"}
    with open(os.path.join(tmp, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)
    shutil.copy(os.path.join(pp.ROOT, "scenes", "icosahedron.obj"), tmp)
    with open(os.path.join(pp.ROOT, pp.POV_SCENE)) as f:
        pov = f.read()
    m = SPHERE_POV.search(pov)
    if not m:
        raise RuntimeError(f"{pp.POV_SCENE} no longer holds the plastic sphere")
    mesh2 = ["mesh2 {", f"  vertex_vectors {{ {len(placed)},"]
    mesh2 += [f"    <{x}, {y}, {z}>," for x, y, z in placed]
    mesh2[-1] = mesh2[-1].rstrip(",")
    mesh2 += ["  }", f"  face_indices {{ {len(faces)},"]
    mesh2 += [f"    <{a}, {b}, {c}>," for a, b, c in faces]
    mesh2[-1] = mesh2[-1].rstrip(",")
    mesh2 += ["  }", m.group(1), "}", ""]
    with open(os.path.join(tmp, "scene.pov"), "w") as f:
        f.write(pov[:m.start()] + "\n".join(mesh2) + pov[m.end():])
    return len(faces), len(placed)


def markdown(args, version, results, sizes, triangles, vertices, comparison, load, identical):
    lines = ["# rt against POV-Ray 3.7: the mesh twin", "",
             f"The Whitted twins of peers_povray.md with the plastic sphere replaced by a generated closed "
             f"mesh of {triangles:,} triangles ({vertices:,} vertices; `rt_gen_mesh`'s cube-sphere scaled "
             f"by {RADIUS} and moved to {CENTRE}), an OBJ for rt and a `mesh2` for POV-Ray, shaded flat in "
             f"both. Written by bench/peers/povray_mesh_peer.py; {version}; {args.runs} timed runs per "
             "configuration after one untimed warm-up, alternating. Render: rt's `seconds.render` (no load, "
             "no BVH build) against POV-Ray's \"Trace Time\" (no parse, no bounding); ratios paired per "
             "run, median (bootstrap 95% interval); below 1 means rt took less time. Per ray: the render "
             f"ratio times POV-Ray's rays over rt's. Load average (1 min) before / after: {load[0]:.2f} / "
             f"{load[1]:.2f}.", "",
             "| size | threads | rt render s | POV-Ray trace s | render rt/POV-Ray (goal ≤ 0.2) | per ray "
             "rt/POV-Ray | rt CPU s | POV-Ray CPU s | CPU rt/POV-Ray | rt load + build s | POV-Ray parse + "
             "bounding s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for size in sizes:
        for threads in pp.THREADS:
            rt_rows, pov_rows = results[(size, "rt", threads)], results[(size, "povray", threads)]
            render = pp.paired(results, size, threads, "render_s")
            cpu = pp.paired(results, size, threads, "cpu_s")
            lo, hi = pp.bootstrap(render)
            clo, chi = pp.bootstrap(cpu)
            m = statistics.median(render)
            per_ray = m * pp.pov_rays(pov_rows[0]) / pp.rt_rays(rt_rows[0])
            prep_rt = statistics.median(r["rt_load_s"] + r["rt_bvh_build_s"] for r in rt_rows)
            prep_pov = statistics.median(r["pov_parse_s"] + r["pov_bounding_s"] for r in pov_rows)
            lines.append(f"| {size[0]}×{size[1]} | {threads} | {pp.fmt(pp.median(rt_rows, 'render_s'))} | "
                         f"{pp.fmt(pp.median(pov_rows, 'render_s'))} | **{m:.2f}** ({lo:.2f}–{hi:.2f})"
                         f"{' ✓' if m <= 0.2 else ' ✗'} | {per_ray:.2f} | {pp.fmt(pp.median(rt_rows, 'cpu_s'))} | "
                         f"{pp.fmt(pp.median(pov_rows, 'cpu_s'))} | {statistics.median(cpu):.2f} "
                         f"({clo:.2f}–{chi:.2f}) | {prep_rt:.3f} | {prep_pov:.3f} |")
    lines.append("")
    lines += ["## Rays traced", "", "| size | rt camera | rt reflected | rt refracted | rt shadow | "
              "POV-Ray rays − saved | POV-Ray shadow tests |", "|---|---|---|---|---|---|---|"]
    for size in sizes:
        r, p = results[(size, "rt", 1)][0], results[(size, "povray", 1)][0]
        lines.append(f"| {size[0]}×{size[1]} | {r['rt_camera']:,} | {r['rt_reflection']:,} | "
                     f"{r['rt_refraction']:,} | {r['rt_shadow']:,} | {p['pov_rays'] - p['pov_saved']:,} | "
                     f"{p['pov_shadow_tests']:,} |")
    c = comparison
    lines += ["", "## Images", "", "![rt left, POV-Ray right](peers_povray_mesh.png)", "",
              f"At {sizes[0][0]}×{sizes[0][1]}, over {c['pixels']:,} pixels (8-bit sRGB, largest channel "
              f"difference): {c['identical']:,} identical, {c['over2']:,} differ by more than 2/255, "
              f"{c['over8']:,} by more than 8/255; largest {c['max']}/255, mean absolute {c['mean']:.4f}/255. "
              "Every difference of the sphere twin (peers_povray.md) applies here too.", "",
              "Pixels (a hash of each run's image, peers_povray_mesh.csv): " + "; ".join(
                  f"{ren}: {what}" for ren, what in identical.items()) + ".", ""]
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rt")
    p.add_argument("gen_mesh")
    p.add_argument("out_dir")
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--sizes", default="1024x768")
    p.add_argument("--povray", default=shutil.which("povray") or "povray")
    args = p.parse_args()
    if args.runs < 1:
        p.error("--runs must be at least 1")
    args.rt = os.path.abspath(args.rt)
    for exe in (args.rt, args.gen_mesh):
        if not os.access(exe, os.X_OK):
            p.error(f"{exe} is not an executable")
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    os.makedirs(args.out_dir, exist_ok=True)
    version = pp.povray_version(args.povray)
    load_before = os.getloadavg()[0]
    configs = [(r, t) for t in pp.THREADS for r in pp.RENDERERS]
    results, rows, images = {}, [], {}
    with tempfile.TemporaryDirectory(prefix="povray_mesh_peer_", dir="/tmp") as tmp:
        triangles, vertices = write_twins(args.gen_mesh, tmp)
        scenes = (os.path.join(tmp, "scene.json"), os.path.join(tmp, "scene.pov"))
        for size in sizes:
            for renderer, threads in configs:
                pp.run_once(renderer, size, threads, tmp, "warmup", args, scenes)
            for run in range(args.runs):
                order = configs if run % 2 == 0 else configs[::-1]
                for position, (renderer, threads) in enumerate(order):
                    row, png = pp.run_once(renderer, size, threads, tmp, f"r{run}", args, scenes)
                    row.update(run=run, order=position,
                               pixels_sha256=hashlib.sha256(pp.load_rgb(png).tobytes()).hexdigest()[:16])
                    rows.append(row)
                    results.setdefault((size, renderer, threads), []).append(row)
                    images[(size, renderer, threads)] = png
                    print(f"mesh twin {size[0]}x{size[1]} {renderer:6s} {threads}t run {run}: "
                          f"render {row['render_s']:.3f} s", flush=True)
        rt_png, pov_png = images[(sizes[0], "rt", 2)], images[(sizes[0], "povray", 2)]
        comparison = pp.compare(rt_png, pov_png)
        pp.side_by_side(rt_png, pov_png, ["rt (mesh twin)", "POV-Ray 3.7 (mesh2 twin)"],
                        os.path.join(args.out_dir, "peers_povray_mesh.png"))
    identical = {}
    for ren in pp.RENDERERS:
        mine = [r for r in rows if r["renderer"] == ren]
        if len({r["pixels_sha256"] for r in mine}) == len(sizes):
            identical[ren] = "the same image in every run on 1 and 2 threads"
        elif all(len({r["pixels_sha256"] for r in mine if r["threads"] == t}) == len(sizes) for t in pp.THREADS):
            identical[ren] = "each thread count repeats its image, but 1 and 2 threads differ"
        else:
            identical[ren] = "runs on one thread count differ"
    fields = sorted({k for r in rows for k in r})
    with open(os.path.join(args.out_dir, "peers_povray_mesh.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6f}" if isinstance(v, float) else v) for k, v in r.items()})
    with open(os.path.join(args.out_dir, "peers_povray_mesh.md"), "w") as f:
        f.write(markdown(args, version, results, sizes, triangles, vertices, comparison,
                         (load_before, os.getloadavg()[0]), identical))
    print(f"wrote {os.path.join(args.out_dir, 'peers_povray_mesh.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
