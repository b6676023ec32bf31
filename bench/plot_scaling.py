#!/usr/bin/env python3
"""Plots rt_scaling_bench's CSV (time per ray against triangle count) and writes a Markdown summary.

    plot_scaling.py [bench/results/scaling.csv] [--ray-primitive bench/results/ray_primitive.csv]

Reads FILE.csv and FILE.meta.json and writes FILE.png and FILE.md beside them. The slopes, the
crossover, the speedups and the thread scaling are computed from the figures, never fixed in
advance; the machine (CPU model, cores, Embree package version) is read from the system. With
--ray-primitive (default: ray_primitive.csv beside FILE.csv, if present) the ns per test of each
ray-primitive method is tabulated too.
"""

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

PROCEDURAL = "displaced-sphere"
COLORS = {("naive", "camera"): "tab:red", ("naive", "shadow"): "tab:orange",
          ("embree", "camera"): "tab:blue", ("embree", "shadow"): "tab:cyan",
          ("embree-single", "camera"): "tab:purple"}
# Embree's camera rays go as 16-wide packets (`embree`) and one by one (`embree-single`): the naive
# backend is scalar, so the second isolates the BVH's gain from the SIMD packets'.
BACKENDS = ("naive", "embree-single", "embree")
MARKERS = ["D", "s", "^", "v", "P", "X"]


def read_rows(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.append({
                "mesh": r["mesh"], "n": int(r["triangles"]), "backend": r["backend"], "kind": r["ray_kind"],
                "threads": int(r["threads"]), "rays": int(r["rays"]), "t": float(r["ns_per_ray_median"]),
                "tmin": float(r["min"]), "tmax": float(r["max"]), "available": int(r["rays_available"]),
                "hit": float(r["hit_fraction"]), "build": float(r["build_s"]),
            })
    return rows


def series(rows, backend, kind, threads, mesh=PROCEDURAL):
    return sorted((r for r in rows if r["mesh"] == mesh and r["backend"] == backend and r["kind"] == kind
                   and r["threads"] == threads), key=lambda r: r["n"])


def fit_slope(points):
    """Least-squares slope and intercept of log10(t) against log10(N)."""
    xs = [math.log10(r["n"]) for r in points]
    ys = [math.log10(r["t"]) for r in points]
    if len(xs) < 2:
        return float("nan"), float("nan")
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return slope, my - slope * mx


def crossover(naive, embree):
    """N (log-log interpolated) below which naive is faster, or None if naive is never faster, or
    'all' if naive is faster everywhere in range."""
    by_n = {r["n"]: r["t"] for r in embree}
    pts = [(r["n"], math.log10(r["t"]) - math.log10(by_n[r["n"]])) for r in naive if r["n"] in by_n]
    if not pts:
        return None
    if all(d < 0 for _, d in pts):
        return "all"
    if pts[0][1] >= 0:
        return None
    for (n0, d0), (n1, d1) in zip(pts, pts[1:]):
        if d0 < 0 <= d1:
            x0, x1 = math.log10(n0), math.log10(n1)
            return 10 ** (x0 + (x1 - x0) * (-d0) / (d1 - d0))
    return None


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def embree_version():
    for pkg in ("libembree3-3", "libembree-dev"):
        try:
            out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True, text=True,
                                 timeout=10)
            if out.returncode == 0 and out.stdout.strip():
                return f"{out.stdout.strip()} ({pkg})"
        except (OSError, subprocess.SubprocessError):
            pass
    return "unknown"


def fmt_ns(x):
    if x >= 1e6:
        return f"{x / 1e6:.3g} ms"
    if x >= 1e3:
        return f"{x / 1e3:.3g} µs"
    return f"{x:.3g} ns"


def plot(rows, meta, out_png):
    fig, ax = plt.subplots(figsize=(9, 6.2))
    for backend in BACKENDS:
        for kind in ("camera", "shadow"):
            for threads, style in ((1, "-"), (2, "--")):
                s = series(rows, backend, kind, threads)
                if not s:
                    continue
                ns = [r["n"] for r in s]
                ts = [r["t"] for r in s]
                err = [[r["t"] - r["tmin"] for r in s], [r["tmax"] - r["t"] for r in s]]
                # Shadow rays are one rtcOccluded1 each in either Embree configuration.
                name = ("embree" if kind == "shadow" else
                        {"embree": "embree packets", "embree-single": "embree single rays"}.get(backend, backend))
                ax.errorbar(ns, ts, yerr=err, fmt="o" + style, ms=4, capsize=2, color=COLORS[(backend, kind)],
                            label=f"{name} {kind}, {threads} thread{'s' if threads > 1 else ''}",
                            alpha=1.0 if threads == 1 else 0.7)
    real = sorted({r["mesh"] for r in rows if r["mesh"] != PROCEDURAL})
    for i, mesh in enumerate(real):
        for backend in BACKENDS:
            for kind in ("camera", "shadow"):
                s = series(rows, backend, kind, 1, mesh)
                for r in s:
                    ax.plot([r["n"]], [r["t"]], MARKERS[i % len(MARKERS)], ms=9, mfc="none", mew=1.6,
                            color=COLORS[(backend, kind)])
        ax.plot([], [], MARKERS[i % len(MARKERS)], ms=9, mfc="none", mew=1.6, color="black",
                label=f"{mesh} (1 thread; colour as above)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("triangles N")
    ax.set_ylabel("time per ray (ns), median; bars: min–max")
    w, h = meta.get("camera_width", "?"), meta.get("camera_height", "?")
    ax.set_title(f"Time per ray vs triangle count: displaced sphere (lines), real meshes (open markers)\n"
                 f"camera {w}×{h} rays, {meta.get('shadow_rays', '?')} shadow rays; naive times a sample at large N",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    plt.close(fig)


def ray_primitive_table(path):
    lines = []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return lines
    table = {}
    order = []
    for r in rows:
        key = (r["primitive"], r["method"])
        if key not in table:
            table[key] = {}
            order.append(key)
        table[key][(r["precision"], r["case"])] = r
    reps = rows[0].get("repetitions", "?")
    lines.append(f"## Ray–primitive tests ({path.name})\n")
    lines.append(f"ns per test, median of {reps} repetitions (min–max in brackets), Google Benchmark, one thread.\n")
    cols = [("float", "hit"), ("float", "miss"), ("double", "hit"), ("double", "miss")]
    lines.append("| primitive | method | " + " | ".join(f"{p} {c}" for p, c in cols) + " |")
    lines.append("|---|---|" + "---|" * len(cols))
    for key in order:
        cells = []
        for col in cols:
            r = table[key].get(col)
            cells.append(f"{float(r['ns_per_test']):.2f} ({float(r['ns_min']):.2f}–{float(r['ns_max']):.2f})"
                         if r else "—")
        lines.append(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def summary(rows, meta, rp_path):
    out = ["# Time per ray against triangle count\n"]
    out.append(f"- CPU: {cpu_model()}; {os.cpu_count()} logical cores "
               f"(hardware threads seen by the bench: {meta.get('hardware_threads', '?')})")
    out.append(f"- Embree: {embree_version()}; {meta.get('embree', 'default options')}")
    out.append(f"- Naive backend: {meta.get('naive', 'float, watertight')}")
    out.append(f"- Rays: camera {meta.get('camera_width', '?')}×{meta.get('camera_height', '?')} (8×8 tiles, "
               f"closest hit), {meta.get('shadow_rays', '?')} shadow rays (any hit, toward a point light). "
               f"Median of {meta.get('repetitions', '?')} interleaved runs, each ≥ "
               f"{meta.get('min_seconds_per_run', '?')} s; naive budget "
               f"{float(meta.get('naive_budget_tests', 0)):.3g} ray–triangle tests per pass: above "
               f"budget/N rays it times a strided sample (the `rays` column), never extrapolated.")
    out.append(f"- Load average before / after the run: {meta.get('load_average_before', '?')} / "
               f"{meta.get('load_average_after', '?')} (a shared machine: other processes compete for the cores)")
    if meta.get("quick"):
        out.append("- **Quick run** (fewer rays and repetitions): rougher figures.")
    out.append("")

    out.append("## Fitted slopes (log time vs log N, procedural sizes, 1 thread)\n")
    out.append("| backend | rays | slope | sizes |")
    out.append("|---|---|---|---|")
    for backend in BACKENDS:
        for kind in ("camera", "shadow"):
            s = series(rows, backend, kind, 1)
            if not s:
                continue
            slope, _ = fit_slope(s)
            out.append(f"| {backend} | {kind} | {slope:.3f} | {len(s)} ({s[0]['n'] if s else '-'}–"
                       f"{s[-1]['n'] if s else '-'}) |")
    out.append("\nA slope of 1 is linear in N (the naive O(N) per ray); Embree's BVH should be near 0 "
               "(logarithmic) until the tree outgrows the caches.\n")

    out.append("## Crossover (1 thread)\n")
    for kind in ("camera", "shadow"):
        for threads in (1, 2):
            c = crossover(series(rows, "naive", kind, threads), series(rows, "embree", kind, threads))
            if c is None:
                text = "none in range: Embree is faster at every size measured"
            elif c == "all":
                text = "naive is faster at every size measured"
            else:
                text = f"naive is faster below N ≈ {c:.3g} (log-log interpolation)"
            out.append(f"- {kind} rays, {threads} thread{'s' if threads > 1 else ''}: {text}")
    out.append("")

    out.append("## Time per ray and Embree speedup over naive\n")
    out.append("| mesh | N | rays | naive (sampled rays) | Embree single rays | Embree packets "
               "| speedup single/naive | speedup packets/naive |")
    out.append("|---|---|---|---|---|---|---|---|")
    meshes = [PROCEDURAL] + sorted({r["mesh"] for r in rows if r["mesh"] != PROCEDURAL})
    for mesh in meshes:
        for kind in ("camera", "shadow"):
            nv = {r["n"]: r for r in series(rows, "naive", kind, 1, mesh)}
            em = {r["n"]: r for r in series(rows, "embree", kind, 1, mesh)}
            # Shadow rays are single rays in both Embree configurations: the packet one stands for both.
            es = {r["n"]: r for r in series(rows, "embree-single" if kind == "camera" else "embree", kind, 1,
                                            mesh)}
            for n in sorted(set(nv) & set(em)):
                a, b, c = nv[n], em[n], es.get(n)
                single = (f"{fmt_ns(c['t'])} [{fmt_ns(c['tmin'])}–{fmt_ns(c['tmax'])}]" if c else "—")
                out.append(f"| {mesh} | {n} | {kind} | {fmt_ns(a['t'])} [{fmt_ns(a['tmin'])}–{fmt_ns(a['tmax'])}] "
                           f"({a['rays']} of {a['available']}) | {single} | {fmt_ns(b['t'])} [{fmt_ns(b['tmin'])}–"
                           f"{fmt_ns(b['tmax'])}] | {a['t'] / c['t']:.3g}× | {a['t'] / b['t']:.3g}× |"
                           if c else
                           f"| {mesh} | {n} | {kind} | {fmt_ns(a['t'])} | — | {fmt_ns(b['t'])} | — | "
                           f"{a['t'] / b['t']:.3g}× |")
    out.append("\nAll at 1 thread; medians. The naive figure at large N is the mean over its sample only. "
               "Camera rays: Embree single rays is rtcIntersect1 per ray (the BVH alone, scalar as naive is), "
               "packets rtcIntersect16 on 16 consecutive rays of a tile (the BVH and SIMD packets); shadow rays "
               "are one rtcOccluded1 per ray in both, so the two columns are the same run.\n")

    out.append("## Thread scaling 1 → 2 (time at 1 thread / time at 2 threads)\n")
    out.append("| mesh | N | naive camera | naive shadow | Embree camera, packets | Embree shadow "
               "| Embree camera, single rays |")
    out.append("|---|---|---|---|---|---|---|")
    for mesh in meshes:
        ns = sorted({r["n"] for r in rows if r["mesh"] == mesh})
        for n in ns:
            cells = []
            for backend, kind in (("naive", "camera"), ("naive", "shadow"), ("embree", "camera"),
                                  ("embree", "shadow"), ("embree-single", "camera")):
                one = [r for r in series(rows, backend, kind, 1, mesh) if r["n"] == n]
                two = [r for r in series(rows, backend, kind, 2, mesh) if r["n"] == n]
                cells.append(f"{one[0]['t'] / two[0]['t']:.2f}×" if one and two else "—")
            out.append(f"| {mesh} | {n} | " + " | ".join(cells) + " |")
    speedups = []
    for r1 in (r for r in rows if r["threads"] == 1):
        r2 = [r for r in rows if r["threads"] == 2 and r["mesh"] == r1["mesh"] and r["n"] == r1["n"]
              and r["backend"] == r1["backend"] and r["kind"] == r1["kind"]]
        if r2:
            speedups.append(r1["t"] / r2[0]["t"])
    if speedups:
        speedups.sort()
        med = speedups[len(speedups) // 2]
        out.append(f"\nMedian over all points: {med:.2f}× (range {speedups[0]:.2f}–{speedups[-1]:.2f}). "
                   "Ideal is 2×; less where the other core was busy with other processes during those runs.\n")

    if rp_path is not None and rp_path.exists():
        out.extend(ray_primitive_table(rp_path))
    return "\n".join(out) + "\n"


def main(argv):
    args = list(argv[1:])
    rp = None
    if "--ray-primitive" in args:
        i = args.index("--ray-primitive")
        rp = Path(args[i + 1])
        del args[i:i + 2]
    csv_path = Path(args[0]) if args else Path(__file__).resolve().parent / "results" / "scaling.csv"
    if rp is None:
        rp = csv_path.with_name("ray_primitive.csv")
    meta_path = csv_path.with_name(csv_path.stem + ".meta.json")
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    rows = read_rows(csv_path)
    if not rows:
        sys.exit(f"plot_scaling.py: no rows in {csv_path}")
    png = csv_path.with_suffix(".png")
    md = csv_path.with_suffix(".md")
    plot(rows, meta, png)
    md.write_text(summary(rows, meta, rp))
    print(f"wrote {png} and {md}")


if __name__ == "__main__":
    main(sys.argv)
