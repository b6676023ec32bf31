#!/usr/bin/env python3
"""Plots rt_accuracy_bench's CSVs and writes bench/results/accuracy.md.

    plot_accuracy.py [RESULTS_DIR]

Reads accuracy_triangles.csv, accuracy_triangle_leaks.csv, accuracy_quadratics.csv,
accuracy_render.csv and accuracy.meta.json from RESULTS_DIR (default bench/results) and writes
accuracy.png (triangle tests: time against leaks with the Pareto front, and hit-distance error),
accuracy_quadratics.png, accuracy_render.png and accuracy.md. Every finding is computed from the
numbers, never fixed in advance.
"""

import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROBUST_LABEL = "Embree robust (build quality high not applied in robust mode)"
KNEE_GAIN = 0.10  # a step "buys accuracy" while it cuts the RMSE by more than 10%


def num(x):
    return float(x) if x not in ("", None) else math.nan


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def label(r):
    if r["method"] == "embree-robust":
        return ROBUST_LABEL
    return r["label"]


def per_million(leaks, rays):
    return 1e6 * leaks / rays if rays else math.nan


def tri_rows(d):
    rows = []
    for r in read_csv(d / "accuracy_triangles.csv"):
        e_rays, v_rays = num(r["edge_rays"]), num(r["vertex8_rays"]) + num(r["vertex64_rays"])
        e_leaks, v_leaks = num(r["edge_leaks"]), num(r["vertex8_leaks"]) + num(r["vertex64_leaks"])
        rows.append({
            **r,
            "ns": num(r["ns_per_ray_median"]), "nsmin": num(r["ns_per_ray_min"]), "nsmax": num(r["ns_per_ray_max"]),
            "edge": per_million(e_leaks, e_rays), "v8": per_million(num(r["vertex8_leaks"]), num(r["vertex8_rays"])),
            "v64": per_million(num(r["vertex64_leaks"]), num(r["vertex64_rays"])),
            "vertex": per_million(v_leaks, v_rays), "all": per_million(e_leaks + v_leaks, e_rays + v_rays),
            "edge_double": per_million(num(r["edge_double_hits"]), e_rays),
            "err_med": num(r["relerr_t_median"]), "err_p999": num(r["relerr_t_p999"]),
            "name": label(r),
        })
    return rows


def pareto(rows):
    """Rows not dominated in (time, all-ray leak rate): sorted by time, each strictly fewer leaks."""
    front, best = [], math.inf
    for r in sorted(rows, key=lambda r: (r["ns"], r["all"])):
        if r["all"] < best:
            front.append(r)
            best = r["all"]
    return front


COLORS = {"float": "tab:blue", "double": "tab:green"}
MARKERS = {"inside-outside": "o", "barycentric": "s", "projection": "D", "moller-trumbore": "^",
           "moller-trumbore-eps": "v", "watertight": "*", "embree": "P", "embree-robust": "X"}


def plot_triangles(rows, meta, out):
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(15, 8), dpi=110)
    floor = 0.3  # zero leaks drawn on the symlog axis' linear part
    for r in rows:
        c = "tab:red" if r["method"].startswith("embree") else COLORS.get(r["precision"], "k")
        m = MARKERS.get(r["method"], "o")
        ax.errorbar([r["ns"]], [r["all"]], xerr=[[r["ns"] - r["nsmin"]], [r["nsmax"] - r["ns"]]], fmt=m, color=c,
                    ms=9, capsize=3, label=r["name"])
        ax.plot([r["ns"]], [r["edge"]], marker="_", color=c, ms=10)
        ax.plot([r["ns"]], [r["vertex"]], marker="|", color=c, ms=10)
    front = pareto(rows)
    ax.plot([r["ns"] for r in front], [r["all"] for r in front], "k--", lw=1, label="Pareto front (time, leaks)")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(-floor, None)
    ax.set_xlabel("ns per shared-edge ray (two triangle tests; Embree: one traced ray), median, bars min–max")
    ax.set_ylabel("leaks per million rays (marker: all; — edges, | vertices)")
    ax.set_title("Triangle tests: cost against leaks at shared edges and vertices")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3)

    for i, r in enumerate(rows):
        c = "tab:red" if r["method"].startswith("embree") else COLORS.get(r["precision"], "k")
        med = max(r["err_med"], 1e-18)
        p = max(r["err_p999"], 1e-18)
        ax2.plot([i, i], [med, p], color=c, lw=2)
        ax2.plot([i], [med], marker=MARKERS.get(r["method"], "o"), color=c, ms=8)
        ax2.plot([i], [p], marker="_", color=c, ms=14)
    ax2.set_xticks(range(len(rows)))
    ax2.set_xticklabels([r["name"].replace(" (build quality high not applied in robust mode)", "*") for r in rows],
                        rotation=60, ha="right", fontsize=8)
    ax2.set_yscale("log")
    ax2.set_ylabel("|t − t_ref| / t_ref (marker: median, bar to 99.9th percentile)")
    ax2.set_title("Hit-distance error on interior hits vs naive double watertight\n(0 drawn at 1e-18)")
    ax2.grid(True, which="both", alpha=0.25)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def plot_quadratics(rows, out):
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 5.5), dpi=110)
    styles = {("sphere", "stable"): ("tab:blue", "o-"), ("sphere", "naive"): ("tab:blue", "o--"),
              ("cylinder", "stable"): ("tab:orange", "s-"), ("cylinder", "naive"): ("tab:orange", "s--")}
    for key, (c, st) in styles.items():
        pts = sorted((r for r in rows if (r["shape"], r["form"]) == key), key=lambda r: num(r["distance_over_radius"]))
        if not pts:
            continue
        x = [num(r["distance_over_radius"]) for r in pts]
        ax.plot(x, [num(r["relerr_median"]) for r in pts], st, color=c, label=f"{key[0]} {key[1]}, median")
        ax.plot(x, [num(r["relerr_p999"]) for r in pts], st, color=c, alpha=0.4, label=f"{key[0]} {key[1]}, 99.9th pct")
        ax2.errorbar(x, [num(r["ns_per_test_median"]) for r in pts],
                     yerr=[[num(r["ns_per_test_median"]) - num(r["ns_per_test_min"]) for r in pts],
                           [num(r["ns_per_test_max"]) - num(r["ns_per_test_median"]) for r in pts]],
                     fmt=st, color=c, capsize=2, label=f"{key[0]} {key[1]}")
    for a in (ax, ax2):
        a.set_xscale("log")
        a.set_xlabel("distance / radius")
        a.grid(True, which="both", alpha=0.25)
        a.legend(fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("relative error of the near root (float vs long double)")
    ax.set_title("Sphere and cylinder, float: near-root error")
    ax2.set_ylabel("ns per test, median (bars min–max)")
    ax2.set_title("Time per test")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def plot_render(rows, meta, out):
    scenes = sorted({r["scene"] for r in rows}, key=[r["scene"] for r in rows].index)
    fig, axes = plt.subplots(1, len(scenes), figsize=(6 * len(scenes), 5.5), dpi=110, squeeze=False)
    for ax, s in zip(axes[0], scenes):
        pts = [r for r in rows if r["scene"] == s]
        for sweep, c, m in (("max_depth", "tab:blue", "o-"), ("min_weight", "tab:orange", "s-")):
            p = [r for r in pts if r["sweep"] == sweep]
            if sweep == "min_weight":
                p = [r for r in pts if r["sweep"] == "max_depth" and int(r["max_depth"]) == 16] + p
            if not p:
                continue
            x = [num(r["time_median_s"]) for r in p]
            y = [max(num(r["rmse_linear"]), 1e-12) for r in p]
            ax.errorbar(x, y, xerr=[[num(r["time_median_s"]) - num(r["time_min_s"]) for r in p],
                                    [num(r["time_max_s"]) - num(r["time_median_s"]) for r in p]],
                        fmt=m, color=c, capsize=2, label=f"{sweep} sweep" + (" (max_depth 16)" if sweep == "min_weight" else " (min_weight 0)"))
            for r, xi, yi in zip(p, x, y):
                t = r["max_depth"] if sweep == "max_depth" else r["min_weight"]
                ax.annotate(t, (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7, color=c)
        d = [r for r in pts if r["sweep"] == "default"]
        if d:
            ax.plot([num(d[0]["time_median_s"])], [max(num(d[0]["rmse_linear"]), 1e-12)], "k*", ms=12,
                    label=f"default (max_depth {d[0]['max_depth']}, min_weight {d[0]['min_weight']})")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time, median (s), all threads")
        ax.set_ylabel("RMSE, linear, vs naive double reference")
        ax.set_title(s, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7)
    fig.suptitle(f"Render time against image error at {meta.get('render', {}).get('width', '?')}×"
                 f"{meta.get('render', {}).get('height', '?')} (Embree backend)")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def fmt_rate(x):
    return "0" if x == 0 else f"{x:.3g}"


def triangle_findings(rows):
    out = []
    mt = next((r for r in rows if r["method"] == "moller-trumbore" and r["precision"] == "float"), None)
    zero = [r for r in rows if r["all"] == 0]
    if zero:
        fastest = min(zero, key=lambda r: r["ns"])
        out.append(f"{len(zero)} of {len(rows)} methods leaked on no ray at all; the fastest of them is "
                   f"{fastest['name']} at {fastest['ns']:.1f} ns per ray"
                   + (f" ({fastest['ns'] / mt['ns']:.2f}× float Möller–Trumbore)" if mt else "") + ".")
    worst = max(rows, key=lambda r: r["edge"])
    out.append(f"The leakiest at shared edges is {worst['name']}: {fmt_rate(worst['edge'])} per million.")
    front = pareto(rows)
    out.append("Pareto front (time, leaks over all rays): " + ", ".join(
        f"{r['name']} ({r['ns']:.1f} ns, {fmt_rate(r['all'])}/M)" for r in front) + ".")
    e = next((r for r in rows if r["method"] == "embree"), None)
    er = next((r for r in rows if r["method"] == "embree-robust"), None)
    if e and er:
        out.append(f"Embree default leaks {fmt_rate(e['edge'])} per million at edges and {fmt_rate(e['vertex'])} "
                   f"at vertices; robust mode {fmt_rate(er['edge'])} and {fmt_rate(er['vertex'])}, at "
                   f"{er['ns'] / e['ns']:.2f}× the time per ray ({er['ns']:.0f} against {e['ns']:.0f} ns).")
    eps = [r for r in rows if r["method"] == "moller-trumbore-eps"]
    for r in eps:
        out.append(f"Möller–Trumbore-ε ({r['precision']}) pays for its {fmt_rate(r['edge'])}/M edge leaks with "
                   f"double hits on {fmt_rate(r['edge_double'])} per million edge rays.")
    fl = {r["method"]: r for r in rows if r["precision"] == "float" and not r["method"].startswith("embree")}
    db = {r["method"]: r for r in rows if r["precision"] == "double"}
    fixed = [m for m in fl if fl[m]["all"] > 0 and m in db and db[m]["all"] == 0]
    if fixed:
        out.append("Double precision alone stops every leak here for " + ", ".join(fixed) + ".")
    still = [m for m in db if db[m]["all"] > 0]
    if still:
        out.append("In double, " + ", ".join(f"{m} ({fmt_rate(db[m]['all'])}/M)" for m in still) + " still leak.")
    return out


def quadratic_findings(rows):
    out = []
    for shape in ("sphere", "cylinder"):
        forms = {}
        for r in rows:
            if r["shape"] == shape:
                forms.setdefault(r["form"], []).append(r)
        for form, pts in forms.items():
            pts.sort(key=lambda r: num(r["distance_over_radius"]))
            a, b = pts[0], pts[-1]
            ratio = num(b["relerr_p999"]) / num(a["relerr_p999"]) if num(a["relerr_p999"]) > 0 else math.nan
            miss = sum(int(r["misses"]) for r in pts)
            rays = sum(int(r["rays"]) for r in pts)
            peak = max(pts, key=lambda r: num(r["relerr_p999"]))
            out.append(f"{shape} {form}: 99.9th-percentile near-root error {num(a['relerr_p999']):.2g} at "
                       f"distance/radius {num(a['distance_over_radius']):g}, {num(b['relerr_p999']):.2g} at "
                       f"{num(b['distance_over_radius']):g} ({ratio:.3g}×; peak {num(peak['relerr_p999']):.2g} at "
                       f"{num(peak['distance_over_radius']):g}); no root reported on {miss} of {rays} rays; "
                       f"{sum(num(r['ns_per_test_median']) for r in pts) / len(pts):.1f} ns per test on average.")
    if not any(r["form"] == "naive" for r in rows):
        out.append("Only the stable form was measured: the build has no QuadraticForm parameter.")
    return out


def render_findings(rows, meta):
    out = []
    scenes = sorted({r["scene"] for r in rows}, key=[r["scene"] for r in rows].index)
    for s in scenes:
        pts = [r for r in rows if r["scene"] == s]
        depth = sorted((r for r in pts if r["sweep"] == "max_depth"), key=lambda r: int(r["max_depth"]))
        if not depth:
            continue
        floor = depth[-1]
        if all(num(r["rmse_linear"]) == num(floor["rmse_linear"]) for r in depth):
            out.append(f"{s}: max_depth and min_weight change nothing (RMSE {num(floor['rmse_linear']):.3g} at every "
                       f"setting: no reflective or transmissive surface is reached); the remaining error is the "
                       f"Embree float backend against the double reference.")
            continue
        knee = None
        for i, r in enumerate(depth):
            rest = depth[i + 1:]
            if all(num(q["rmse_linear"]) >= (1 - KNEE_GAIN) * num(r["rmse_linear"]) for q in rest):
                knee = r
                break
        weights = sorted([floor] + [r for r in pts if r["sweep"] == "min_weight"], key=lambda r: num(r["min_weight"]))
        s1 = (f"{s}: more depth stops buying accuracy at max_depth {knee['max_depth']} (RMSE "
              f"{num(knee['rmse_linear']):.3g}, {num(knee['time_median_s']) * 1e3:.1f} ms; max_depth 16 gives "
              f"{num(floor['rmse_linear']):.3g} in {num(floor['time_median_s']) * 1e3:.1f} ms, the Embree/float "
              f"floor)") if knee else f"{s}: every depth step still lowers the error"
        wk = None
        for r in sorted(weights, key=lambda r: -num(r["min_weight"])):
            if num(r["rmse_linear"]) <= (1 + KNEE_GAIN) * num(floor["rmse_linear"]):
                wk = r
                break
        d = next((r for r in pts if r["sweep"] == "default"), None)
        s2 = ""
        if wk:
            s2 = (f"; at max_depth 16 the largest min_weight within 10% of the floor error is {wk['min_weight']} "
                  f"({num(wk['rmse_linear']):.3g}, {num(wk['time_median_s']) * 1e3:.1f} ms, "
                  f"{int(wk['rays'])} rays against {int(floor['rays'])})")
        if d and wk:
            dw = num(d["min_weight"])
            at = "sits at the knee" if math.isclose(dw, num(wk["min_weight"]), rel_tol=1e-6) else (
                "is below the knee (safe, more work than needed)" if dw < num(wk["min_weight"]) else
                "is past the knee (costs accuracy)")
            s2 += (f". The default (max_depth {d['max_depth']}, min_weight {d['min_weight']}) {at}: RMSE "
                   f"{num(d['rmse_linear']):.3g}, max {num(d['max_abs_linear']):.3g}, "
                   f"{num(d['time_median_s']) * 1e3:.1f} ms")
        out.append(s1 + s2 + ".")
    return out


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return lines


def main():
    d = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "results")
    meta = json.loads((d / "accuracy.meta.json").read_text()) if (d / "accuracy.meta.json").exists() else {}
    tri = tri_rows(d)
    leaks = read_csv(d / "accuracy_triangle_leaks.csv")
    quad = read_csv(d / "accuracy_quadratics.csv")
    rend = read_csv(d / "accuracy_render.csv")
    plot_triangles(tri, meta, d / "accuracy.png")
    plot_quadratics(quad, d / "accuracy_quadratics.png")
    plot_render(rend, meta, d / "accuracy_render.png")

    mt = next((r for r in tri if r["method"] == "moller-trumbore" and r["precision"] == "float"), None)
    t = meta.get("triangles", {})
    L = ["# Accuracy against cost", "",
         f"Written by `bench/accuracy_bench.cpp` (rt_accuracy_bench), drawn by `bench/plot_accuracy.py`. "
         f"{meta.get('repetitions', '?')} interleaved repetitions, medians with [min–max]; "
         f"{meta.get('hardware_threads', '?')} hardware threads, shared and noisy. Whole run: "
         f"{meta.get('total_seconds', '?')} s.", "",
         "## Triangle tests", "",
         f"Rays aimed at shared edges of quads: {t.get('edge_rays_per_offset', '?')} per offset at offsets "
         f"0, 1e2, 1e4, 1e5 of every coordinate; at shared vertices of closed fans of 8 and 64 triangles: "
         f"{t.get('fan_rays_per_offset', '?')} per fan size per offset, aimed exactly at the apex; "
         f"{t.get('interior_rays', '?')} ordinary interior hits for the distance error (offset 0). Time: single "
         "thread, per shared-edge ray (two triangle tests for the listed methods; one `EmbreeIntersector::intersect` "
         "on a scene of 512 quads for Embree, traversal and API included). Embree's build quality is its default "
         "(medium) in both modes; Embree reports only the closest hit, so its double hits are not observed. A "
         "double hit at a vertex (multi) is legitimate: every fan triangle contains the apex.", "",
         "![triangle tests](accuracy.png)", ""]
    L += md_table(["method", "ns/ray [min–max]", "× MT float", "edge leaks/M", "vertex leaks/M (8 | 64)",
                   "edge double hits/M", "t error median", "t error p99.9", "interior misses"],
                  [[r["name"], f"{r['ns']:.1f} [{r['nsmin']:.1f}–{r['nsmax']:.1f}]",
                    f"{r['ns'] / mt['ns']:.2f}" if mt else "", fmt_rate(r["edge"]),
                    f"{fmt_rate(r['v8'])} \\| {fmt_rate(r['v64'])}",
                    "–" if math.isnan(r["edge_double"]) else fmt_rate(r["edge_double"]),
                    f"{r['err_med']:.3g}", f"{r['err_p999']:.3g}", r["interior_misses"]] for r in tri])
    L += ["", "Edge leaks per million by offset:", ""]
    offs = sorted({num(r["offset"]) for r in leaks})
    names = []
    for r in leaks:
        k = (r["method"], r["precision"])
        if k not in names:
            names.append(k)
    tab = []
    for k in names:
        row = [f"{k[0]} ({k[1]})"]
        for o in offs:
            x = [r for r in leaks if (r["method"], r["precision"]) == k and r["set"] == "edge" and num(r["offset"]) == o]
            row.append(fmt_rate(per_million(num(x[0]["leaks"]), num(x[0]["rays"]))) if x else "")
        tab.append(row)
    L += md_table(["method"] + [f"offset {o:g}" for o in offs], tab)
    L += ["", "### Findings", ""] + [f"- {s}" for s in triangle_findings(tri)]
    L += ["", "## Spheres and cylinders (float)", "",
          "Near root against a long-double stable-form reference on the same float inputs; radius 1, rays from "
          "near the origin aimed inside the shape (impact parameter ≤ 0.9 r). Capped cylinder seen from the side.",
          "", "![quadratics](accuracy_quadratics.png)", ""]
    L += md_table(["shape", "form", "distance/r", "ns/test [min–max]", "error median", "error p99.9", "no root"],
                  [[r["shape"], r["form"], r["distance_over_radius"],
                    f"{num(r['ns_per_test_median']):.1f} [{num(r['ns_per_test_min']):.1f}–{num(r['ns_per_test_max']):.1f}]",
                    f"{num(r['relerr_median']):.3g}", f"{num(r['relerr_p999']):.3g}", f"{r['misses']}/{r['rays']}"]
                   for r in quad])
    L += ["", "### Findings", ""] + [f"- {s}" for s in quadratic_findings(quad)]
    rm = meta.get("render", {})
    L += ["", "## Whole renders", "",
          f"At {rm.get('width', '?')}×{rm.get('height', '?')}, 1 spp, Embree backend, all threads; error against "
          "the naive backend in double with the watertight test, max_depth 16, min_weight 0 (linear values, RMSE "
          "over pixels and channels, and the largest absolute difference). The max_depth sweep uses min_weight 0; "
          "the min_weight sweep uses max_depth 16.", "", "![renders](accuracy_render.png)", ""]
    L += md_table(["scene", "sweep", "max_depth", "min_weight", "rays", "time ms [min–max]", "RMSE", "max abs"],
                  [[r["scene"], r["sweep"], r["max_depth"], r["min_weight"], r["rays"],
                    f"{num(r['time_median_s']) * 1e3:.1f} [{num(r['time_min_s']) * 1e3:.1f}–{num(r['time_max_s']) * 1e3:.1f}]",
                    f"{num(r['rmse_linear']):.3g}", f"{num(r['max_abs_linear']):.3g}"] for r in rend])
    L += ["", "### Findings", ""] + [f"- {s}" for s in render_findings(rend, meta)] + [""]
    (d / "accuracy.md").write_text("\n".join(L))
    print(f"wrote {d / 'accuracy.png'}, accuracy_quadratics.png, accuracy_render.png and accuracy.md")
    for s in triangle_findings(tri) + quadratic_findings(quad) + render_findings(rend, meta):
        print(s)


if __name__ == "__main__":
    main()
