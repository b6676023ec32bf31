#!/usr/bin/python3
"""Instruction counts of rt's own code per ray, from valgrind's callgrind: the figure to compare two
versions of the hot loop by, since it does not move with the load on a shared machine.

    callgrind_profile.py RT_BINARY MESH_DIR OUT_DIR [--baseline FILE.csv]

RT_BINARY must be built for x86-64-v3 (cmake -DRT_PORTABLE=ON; `make callgrind` builds one in
build-callgrind): valgrind 3.19 decodes no AVX-512. Embree picks its kernels from the CPU valgrind
reports, which has no AVX-512 either, so under valgrind it runs its AVX2 code: its counts are not
those of a native run, and only rt's own code (the rt binary) is compared here.

Each scenario is one `rt render ... --threads 1` under `valgrind --tool=callgrind`, counting only
inside rt::render (--toggle-collect; the load, the BVH build and the image output are not counted):
  whitted     scenes/whitted.json, 640x480, the default options: the whole Whitted render;
  eye-light   MESH_DIR/mesh1m.glb (rt_gen_mesh), the viewer peer's camera, --eye-light;
  mesh-shadow the same mesh with its scene's point light: camera and shadow rays, Phong.
Rays come from the render's --stats. Per scenario: instructions (Ir) per ray by object (rt, Embree,
libm, the rest), and rt's functions with the most. Writes OUT_DIR/callgrind.csv (scenario, object,
function, Ir, rays) and OUT_DIR/callgrind.md. With --baseline (a callgrind.csv of another version;
`make callgrind` passes the previous OUT_DIR/callgrind.csv when there is one), the report also gives
each scenario's change in rt's instructions per ray and the functions that changed most.
Standard library only; needs valgrind (Debian's valgrind package) and its callgrind_annotate.
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

RENDER = "rt::render(rt::Scene const&, rt::Intersector const&, rt::RenderOptions const&)"
LINE = re.compile(r"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+([^:]*):(.*?)(?:\s+\[(.*)\])?\s*$")
MESH = "mesh1m"


def fail(message):
    print(f"callgrind_profile.py: {message}", file=sys.stderr)
    sys.exit(2)


def object_group(path, rt_binary):
    if not path:
        return "other"
    if os.path.realpath(path) == os.path.realpath(rt_binary):
        return "rt"
    name = os.path.basename(path)
    for prefix, group in (("libembree", "embree"), ("libm.", "libm"), ("libm-", "libm"), ("libc.", "libc"),
                          ("libtbb", "tbb"), ("libstdc++", "libstdc++")):
        if name.startswith(prefix):
            return group
    return "other"


def short_name(function):
    """The function's name without its parameter list (lambdas and operator() kept readable)."""
    function = function.replace("(anonymous namespace)", "{anonymous}")
    depth, cut = 0, None
    for i, ch in enumerate(function):
        if ch in "<>" and re.search(r"operator(<|>|-|<<|>>)?$", function[:i]):
            continue  # operator<, operator>, operator->, operator<<, ...: not a template bracket
        if ch in "<{":
            depth += 1
        elif ch in ">}":
            depth -= 1
        elif ch == "(" and depth == 0 and not function[:i].endswith("operator"):
            cut = i
            break
    name = function[:cut] if cut else function
    return name if len(name) <= 100 else name[:97] + "..."


def run_scenario(rt, name, args, tmp):
    out = os.path.join(tmp, f"{name}.callgrind")
    stats = os.path.join(tmp, f"{name}.json")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", f"--toggle-collect={RENDER}",
           rt, "render", *args, "--threads", "1", "-o", os.path.join(tmp, f"{name}.png"), "--quiet", "--stats", stats]
    start = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    if p.returncode != 0:
        fail(f"{name}: valgrind or rt failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr[-3000:]}")
    with open(stats) as f:
        rays = json.load(f)["rays"]["total"]
    a = subprocess.run(["callgrind_annotate", "--inclusive=no", "--threshold=100", out],
                       capture_output=True, text=True, timeout=600)
    if a.returncode != 0:
        fail(f"{name}: callgrind_annotate failed: {a.stderr[-2000:]}")
    rows, merged, total = [], {}, None
    for line in a.stdout.splitlines():
        if "PROGRAM TOTALS" in line:
            total = int(line.split()[0].replace(",", ""))
            continue
        m = LINE.match(line)
        if m and total is not None:
            # callgrind names a recursive function's deeper levels f'2, f'3, ...: one function here.
            function = re.sub(r"'\d+$", "", m.group(3).strip())
            key = (object_group(m.group(4), rt), function)
            if key not in merged:
                merged[key] = {"scenario": name, "object": key[0], "function": function, "ir": 0, "rays": rays}
                rows.append(merged[key])
            merged[key]["ir"] += int(m.group(1).replace(",", ""))
    if total is None or not rows:
        fail(f"{name}: no counts in callgrind_annotate's output")
    counted = sum(r["ir"] for r in rows)
    if abs(counted - total) > total * 1e-6:
        fail(f"{name}: the functions sum to {counted:,} of {total:,} instructions")
    print(f"  {name}: {total:,} instructions in rt::render, {rays:,} rays, {time.time() - start:.0f} s", flush=True)
    return rows


def per_ray(rows, scenario, object_=None):
    sel = [r for r in rows if r["scenario"] == scenario and (object_ is None or r["object"] == object_)]
    if not sel:
        return None
    rays = sel[0]["rays"]
    return sum(r["ir"] for r in sel) / rays


def main():
    args = sys.argv[1:]
    baseline_path = None
    if "--baseline" in args:
        i = args.index("--baseline")
        if i + 1 >= len(args):
            fail("--baseline needs a file")
        baseline_path = args[i + 1]
        del args[i:i + 2]
    if len(args) != 3:
        fail("usage: callgrind_profile.py RT_BINARY MESH_DIR OUT_DIR [--baseline FILE.csv]")
    rt, mesh_dir, out_dir = args
    for tool in ("valgrind", "callgrind_annotate"):
        if not shutil.which(tool):
            fail(f"{tool} is missing: apt-get install valgrind")
    if not os.access(rt, os.X_OK):
        fail(f"{rt} is not an executable")
    source = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    glb = os.path.join(mesh_dir, MESH + ".glb")
    mesh_scene = os.path.join(mesh_dir, MESH + ".json")
    for path in (glb, mesh_scene):
        if not os.path.isfile(path):
            fail(f"{path} is missing (run rt_gen_mesh {mesh_dir} first)")
    baseline = []
    if baseline_path:
        with open(baseline_path, newline="") as f:
            baseline = [{**r, "ir": int(r["ir"]), "rays": int(r["rays"])} for r in csv.DictReader(f)]

    os.makedirs(out_dir, exist_ok=True)
    rows = []
    start = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        with open(mesh_scene) as f:
            desc = json.load(f)
        desc["objects"][0]["file"] = os.path.abspath(glb)
        glb_scene = os.path.join(tmp, MESH + "-glb.json")  # the GLB lies outside its folder
        with open(glb_scene, "w") as f:
            json.dump(desc, f)
        scenarios = [("whitted", [os.path.join(source, "scenes", "whitted.json")]),
                     ("eye-light", [glb_scene, "--allow-outside-paths", "--eye-light"]),
                     ("mesh-shadow", [glb_scene, "--allow-outside-paths"])]
        for name, scenario_args in scenarios:
            rows += run_scenario(rt, name, scenario_args, tmp)
    total = time.time() - start

    csv_path = os.path.join(out_dir, "callgrind.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["scenario", "object", "function", "ir", "rays"])
        w.writeheader()
        w.writerows(rows)

    names = [name for name, _ in scenarios]
    lines = [
        "# Instructions per ray (callgrind)",
        "",
        "Written by bench/callgrind_profile.py: each scenario is one `rt render --threads 1` under valgrind's "
        "callgrind, counting only inside rt::render (not the load, the BVH build or the image output), rt built "
        f"for x86-64-v3 (`{rt}`). Instruction counts do not move with the machine's load: they are the "
        "figure for comparing two versions of rt's own code. Embree runs its AVX2 kernels under valgrind "
        "(no AVX-512), so its counts are not those of a native run. "
        f"whitted: scenes/whitted.json, default options; eye-light: {MESH}.glb with --eye-light; mesh-shadow: "
        f"{MESH}.glb with its point light (camera and shadow rays). {total:.0f} s in all.",
        "",
        "## Instructions per ray, by object",
        "",
        "| scenario | rays | rt | Embree | libm | the rest | all |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in names:
        rays = next(r["rays"] for r in rows if r["scenario"] == name)
        parts = {g: per_ray(rows, name, g) or 0.0 for g in ("rt", "embree", "libm")}
        everything = per_ray(rows, name)
        rest = everything - sum(parts.values())
        lines.append(f"| {name} | {rays:,} | {parts['rt']:.0f} | {parts['embree']:.0f} | {parts['libm']:.0f} | "
                     f"{rest:.0f} | {everything:.0f} |")
    if baseline:
        lines += ["", f"## Against the baseline ({baseline_path})", "",
                  "rt's own instructions per ray (the rt binary), this version against the baseline file's.", "",
                  "| scenario | baseline | now | change |", "|---|---|---|---|"]
        for name in names:
            old, new = per_ray(baseline, name, "rt"), per_ray(rows, name, "rt")
            if old is None:
                lines.append(f"| {name} | – | {new:.0f} | – |")
            else:
                lines.append(f"| {name} | {old:.0f} | {new:.0f} | {100.0 * (new - old) / old:+.1f}% |")
    def by_short_name(table, name):
        """rt's instructions per function name, overloads together (signatures change between versions)."""
        out = {}
        for r in table:
            if r["scenario"] == name and r["object"] == "rt":
                key = short_name(r["function"])
                out[key] = out.get(key, 0) + r["ir"]
        return out

    for name in names:
        rays = next(r["rays"] for r in rows if r["scenario"] == name)
        mine = by_short_name(rows, name)
        old = by_short_name(baseline, name) if baseline else {}
        old_rays = next((r["rays"] for r in baseline if r["scenario"] == name), None)
        lines += ["", f"## {name}: rt's functions with the most instructions", "",
                  "| function | Ir per ray | share of rt's |" + (" baseline Ir per ray |" if baseline else ""),
                  "|---|---|---|" + ("---|" if baseline else "")]
        own = sum(mine.values())
        for function, ir in sorted(mine.items(), key=lambda kv: -kv[1])[:12]:
            cell = f"| `{function}` | {ir / rays:.1f} | {100.0 * ir / own:.1f}% |"
            if baseline:
                cell += f" {old[function] / old_rays:.1f} |" if function in old and old_rays else " – |"
            lines.append(cell)
    lines.append("")
    md_path = os.path.join(out_dir, "callgrind.md")
    with open(md_path, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {csv_path} and {md_path}")


if __name__ == "__main__":
    main()
