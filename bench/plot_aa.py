#!/usr/bin/env python3
"""Plots aa_bench's CSV: render time against display error, and writes a short Markdown summary.

    plot_aa.py [bench/results/aa.csv]

Reads FILE.csv and FILE.meta.json (written together by aa_bench) and writes FILE.png and FILE.md
beside them. The finding in FILE.md is computed from the figures, never fixed in advance.
"""

import csv
import json
import math
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
from matplotlib import ticker  # noqa: E402

MAIN_DEPTH = 3  # the adaptive series; other depths are drawn as a check
PLATEAU_SPREAD = 1.10  # consecutive thresholds whose errors stay within 10% form a plateau
DEPTH_HELPS = 0.85  # a deeper split "helps" when it cuts the error by more than 15%


def read_rows(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            row = {
                "method": r["method"],
                "parameter": r["parameter"],
                "value": float(r["spp_or_threshold"]),
                "rays": float(r["camera_rays_per_pixel"]),
                "t": float(r["time_median_s"]),
                "tmin": float(r["time_min_s"]),
                "tmax": float(r["time_max_s"]),
                "disp": float(r["rmse_display"]),
                "lin": float(r["rmse_linear"]),
            }
            m = re.search(r"aa_depth (\d+)", row["parameter"])
            row["depth"] = int(m.group(1)) if m else None
            rows.append(row)
    return rows


def read_meta(csv_path):
    meta_path = csv_path.with_name(csv_path.stem + ".meta.json")
    if meta_path.exists():
        return json.loads(meta_path.read_text())
    return {}


def fmt_value(row):
    return f"{int(row['value'])}" if row["method"] == "stratified" else f"{row['value']:g}"


def fmt_s(x):
    return f"{x:.3g} s"


def describe_setup(meta):
    scene = meta.get("scene", "unknown scene")
    size = f"{meta['width']}×{meta['height']}" if "width" in meta else "unknown size"
    spp = meta.get("reference_spp")
    if spp is not None:
        side = math.isqrt(spp)
        grid = f"{side}×{side}, " if side * side == spp else ""
        ref = f"reference: {meta.get('reference', 'stratified')} {grid}{spp} spp"
    else:
        ref = "reference: unknown"
    return scene, size, ref


def plot(rows, meta, out_png):
    scene, size, ref = describe_setup(meta)
    strat = sorted((r for r in rows if r["method"] == "stratified"), key=lambda r: r["value"])
    adaptive = [r for r in rows if r["method"] == "adaptive"]
    depths = sorted({r["depth"] for r in adaptive if r["depth"] is not None})

    fig, ax = plt.subplots(figsize=(9, 6.2), dpi=120)

    def series(points, label, color, marker, fill=True, text=None, alternate=False):
        if not points:
            return
        xs = [p["t"] for p in points]
        ys = [p["disp"] for p in points]
        xerr = [[p["t"] - p["tmin"] for p in points], [p["tmax"] - p["t"] for p in points]]
        ax.errorbar(xs, ys, xerr=xerr, fmt=marker + "-", color=color, label=label, capsize=3, lw=1.2, ms=6,
                    mfc=color if fill else "white", mec=color, elinewidth=1)
        for i, p in enumerate(points):
            # Labels alternate above and below the line where points crowd together.
            below = alternate and i % 2 == 1
            ax.annotate(text(p), (p["t"], p["disp"]), textcoords="offset points", xytext=(0, -13 if below else 7),
                        ha="center", fontsize=8, color=color)

    series(strat, "stratified (label: spp)", "tab:blue", "o", text=lambda p: f"{int(p['value'])}")
    colors = {MAIN_DEPTH: "tab:orange"}
    extra_colors = iter(["tab:green", "tab:purple", "tab:brown", "tab:gray"])
    for d in depths:
        pts = sorted((r for r in adaptive if r["depth"] == d), key=lambda r: -r["value"])
        main = d == MAIN_DEPTH
        color = colors.get(d) or next(extra_colors)
        series(pts, f"adaptive, aa_depth {d} (label: threshold)", color, "s" if main else "D", fill=main,
               text=lambda p: f"{p['value']:g}", alternate=True)

    s16 = next((r for r in strat if r["value"] == 16), None)
    if s16:
        ax.axhline(s16["disp"], color="tab:blue", ls=":", lw=1)
        ax.text(0.01, s16["disp"], " 16-spp error", transform=ax.get_yaxis_transform(), va="top", fontsize=8,
                color="tab:blue")

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(ticker.NullFormatter())
    ax.set_xlabel("render time, median (s); bars: min–max" +
                  (f" of {meta['repetitions']} runs" if "repetitions" in meta else ""))
    ax.set_ylabel("RMSE of display values (sRGB 8-bit / 255)")
    ax.set_title(f"Antialiasing: time against error, {scene} at {size}\n"
                 f"({ref}; all threads)", fontsize=11)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=9, loc="upper right")
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)


def time_comparison(a, b):
    """How a's time compares with b's, as a phrase; 'clearly' when the min–max ranges do not overlap."""
    ratio = a["t"] / b["t"]
    if a["tmax"] < b["tmin"]:
        return f"clearly less time: {fmt_s(a['t'])} against {fmt_s(b['t'])}, {100 * (1 - ratio):.0f}% less", "less"
    if a["tmin"] > b["tmax"]:
        return f"clearly more time: {fmt_s(a['t'])} against {fmt_s(b['t'])}, {ratio:.2f}× as long", "more"
    return f"about the same time: {fmt_s(a['t'])} against {fmt_s(b['t'])} (the min–max ranges overlap)", "same"


def plateau(points):
    """The longest run (≥ 3) of consecutive thresholds, largest first, whose errors stay within PLATEAU_SPREAD."""
    best = None
    for i in range(len(points)):
        lo = hi = points[i]["disp"]
        j = i
        while j + 1 < len(points):
            lo2, hi2 = min(lo, points[j + 1]["disp"]), max(hi, points[j + 1]["disp"])
            if hi2 > PLATEAU_SPREAD * lo2:
                break
            lo, hi, j = lo2, hi2, j + 1
        if j - i + 1 >= 3 and (best is None or j - i > best[1] - best[0]):
            best = (i, j)
    return best


def finding(rows, meta):
    strat = {int(r["value"]): r for r in rows if r["method"] == "stratified"}
    main = sorted((r for r in rows if r["method"] == "adaptive" and r["depth"] == MAIN_DEPTH), key=lambda r: -r["value"])
    s16 = strat.get(16)
    if s16 is None or not main:
        return "No finding: the data lack the 16-spp stratified row or the adaptive series."

    parts = []
    reach = [r for r in main if r["disp"] <= s16["disp"]]
    if reach:
        best = min(reach, key=lambda r: r["t"])
        phrase, kind = time_comparison(best, s16)
        lead = {"less": "Yes", "more": "No", "same": "Not clearly"}[kind]
        parts.append(
            f"{lead}: the fastest adaptive render (aa_depth {MAIN_DEPTH}) at or below the 16-spp display error "
            f"({s16['disp']:.4f}) is threshold {best['value']:g} ({best['disp']:.4f}, {best['rays']:.1f} camera "
            f"rays per pixel), and it takes {phrase}.")
    else:
        best = min(main, key=lambda r: r["disp"])
        parts.append(
            f"No: at aa_depth {MAIN_DEPTH} no threshold reaches the 16-spp display error ({s16['disp']:.4f}); the "
            f"best is {best['disp']:.4f} at threshold {best['value']:g} ({best['disp'] / s16['disp']:.2f}× the "
            f"16-spp error, {best['rays']:.1f} camera rays per pixel, {fmt_s(best['t'])}).")

    run = plateau(main)
    if run:
        a, b = main[run[0]], main[run[1]]
        errs = [p["disp"] for p in main[run[0]:run[1] + 1]]
        after = main[run[1] + 1] if run[1] + 1 < len(main) else None
        sentence = (f"From threshold {a['value']:g} down to {b['value']:g} the error hardly moves "
                    f"({max(errs):.4f} to {min(errs):.4f}) while camera rays per pixel grow from {a['rays']:.1f} to "
                    f"{b['rays']:.1f}")
        if after:
            steps = after["value"] * 255
            where = (f"thresholds of a few 8-bit display steps ({after['value']:g} ≈ {steps:.1f}/255 summed over "
                     f"R, G, B" if steps <= 10 else f"threshold {after['value']:g} (")
            sentence += f"; it falls only below that, at {where}: {after['disp']:.4f})"
        parts.append(sentence + ".")

    checks = []
    for r in rows:
        if r["method"] != "adaptive" or r["depth"] in (None, MAIN_DEPTH):
            continue
        base = next((m for m in main if math.isclose(m["value"], r["value"], rel_tol=1e-6)), None)
        if base:
            checks.append((base, r))
    if checks:
        helps = [c for c in checks if c[1]["disp"] < DEPTH_HELPS * c[0]["disp"]]
        desc = " and ".join(
            f"from {b['disp']:.4f} to {d['disp']:.4f} at threshold {b['value']:g} "
            f"({d['rays'] / b['rays']:.1f}× the camera rays, {d['t'] / b['t']:.1f}× the time)"
            for b, d in checks)
        depth = checks[0][1]["depth"]
        if not helps:
            parts.append(
                f"A deeper split is not the cure: aa_depth {depth} moves the error only {desc}. What is left lies in "
                f"squares that are never split because their four corners agree within the threshold: detail "
                f"between the corners that the corner test cannot see.")
        else:
            parts.append(f"A deeper split helps: aa_depth {depth} takes the error {desc}.")

    reach_lin = [r for r in main if r["lin"] <= s16["lin"]]
    if reach_lin:
        first = max(reach_lin, key=lambda r: r["value"])
        parts.append(f"In linear values the 16-spp error ({s16['lin']:.4f}) is first reached at threshold "
                     f"{first['value']:g} ({first['lin']:.4f}, {fmt_s(first['t'])}).")
    else:
        parts.append(f"In linear values no threshold reaches the 16-spp error ({s16['lin']:.4f}) either.")

    ratio = (best["t"] / best["rays"]) / (s16["t"] / s16["rays"])
    parts.append(f"Render time per camera ray is {ratio:.1f}× that of stratified sampling at threshold "
                 f"{best['value']:g}" + (f" ({per_ray_ns(best, meta):.0f} against {per_ray_ns(s16, meta):.0f} ns)"
                                        if "width" in meta else "") + ".")
    return " ".join(parts)


def per_ray_ns(row, meta):
    return 1e9 * row["t"] / (row["rays"] * meta["width"] * meta["height"])


def write_markdown(rows, meta, out_md, png_name):
    scene, size, ref = describe_setup(meta)
    reps = meta.get("repetitions")
    lines = [
        "# Antialiasing: render time against image error",
        "",
        f"`{scene}` at {size}, {ref}"
        + (f" ({meta['reference_seconds']:.1f} s)" if "reference_seconds" in meta else "")
        + ". Time: median of " + (f"{reps} " if reps else "") + "interleaved runs of `rt::render` on all threads"
        + (f" ({meta['hardware_threads']} hardware threads)" if "hardware_threads" in meta else "")
        + ", scene load and BVH build excluded; min–max in brackets. Error: RMSE over pixels and channels of "
        "display values (8-bit sRGB / 255) and of linear values. Written by `bench/aa_bench`, drawn by "
        "`bench/plot_aa.py`.",
        "",
        f"![time against display error]({png_name})",
        "",
        "| method | parameter | value | camera rays/px | time (s) median [min–max] | RMSE display | RMSE linear |",
        "|---|---|---:|---:|---|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['method']} | {r['parameter']} | {fmt_value(r)} | {r['rays']:.2f} | "
            f"{r['t']:.3f} [{r['tmin']:.3f}–{r['tmax']:.3f}] | {r['disp']:.4f} | {r['lin']:.4f} |")
    lines += ["", "## Finding", "", finding(rows, meta), ""]
    out_md.write_text("\n".join(lines))


def main():
    csv_path = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parent / "results" / "aa.csv")
    rows = read_rows(csv_path)
    if not rows:
        sys.exit(f"plot_aa.py: no rows in {csv_path}")
    meta = read_meta(csv_path)
    out_png = csv_path.with_suffix(".png")
    out_md = csv_path.with_suffix(".md")
    plot(rows, meta, out_png)
    write_markdown(rows, meta, out_md, out_png.name)
    print(f"wrote {out_png} and {out_md}")
    print(finding(rows, meta))


if __name__ == "__main__":
    main()
