#!/usr/bin/env python3
"""Draws the stability suite's two charts from bench/results/stability.csv:

1. stability_pareto.png: x = Mrays/s of a whole render of a fixed scene (measured here, median of
   runs), y = leaks per million rays over S1 ∪ S2; a zero count is drawn at a floor labelled with its
   Wilson upper bound; the front drawn; the watertight cost given as a percentage over Möller–Trumbore.
2. stability_onset.png: failure rate against log10 of coordinate magnitude (S1, S2, S4) or of
   distance/radius (S5, S6), one line per method, with the predicted onsets marked.
Also writes stability.md with both charts and the per-case failure table."""
import csv
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RESULTS = sys.argv[1] if len(sys.argv) > 1 else "bench/results"
RT = sys.argv[2] if len(sys.argv) > 2 else "build/rt"
# A fixed scene where triangle tests dominate: the Cornell box with a tessellated sphere (2,188
# triangles) when ../shared is there, else the small icosahedron scene.
SHARED_SCENE = "../shared/scenes-ext/classic/cornell-box-mcguire/CornellBox-Sphere.glb"
SCENE = SHARED_SCENE if os.path.exists(SHARED_SCENE) else "scenes/tests/mesh.json"
REPS = 3
Z = 1.959963984540054


def wilson_upper(failures, trials):
    if trials == 0:
        return 1.0
    n, p = trials, failures / trials
    centre = (p + Z * Z / (2 * n)) / (1 + Z * Z / n)
    half = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / (1 + Z * Z / n)
    return min(1.0, centre + half)


def read_rows():
    with open(os.path.join(RESULTS, "stability.csv")) as f:
        return list(csv.DictReader(f))


def mrays(args):
    """Median Mrays/s of REPS renders of SCENE at 160×120 with the given backend options."""
    values = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(REPS):
            stats = os.path.join(tmp, "s.json")
            subprocess.run([RT, "render", SCENE, "--width", "160", "--height", "120", "--quiet",
                            "-o", os.path.join(tmp, "x.png"), "--stats", stats] + args,
                           check=True, capture_output=True)
            with open(stats) as f:
                values.append(json.load(f)["mrays_per_second"])
    return statistics.median(values)


# Embree's two traversals: S1 and S2 name the fast one "embree-default" (Embree's own default);
# rt's default is the robust one.
RT_DEFAULT = "embree-robust"


def method_args(method):
    if method == "embree-default":
        return ["--embree-fast"]
    if method == "embree-robust":
        return []
    test, precision = method.split("/")
    return ["--backend", "naive", "--tri-test", test, "--precision", precision]


def pareto(rows):
    leaks = {}
    for r in rows:
        if r["case"] not in ("S1", "S2") or r["method"].endswith("/double-hits"):
            continue
        f, t = leaks.get(r["method"], (0, 0))
        leaks[r["method"]] = (f + int(r["failures"]), t + int(r["trials"]))
    points = []
    for method, (failures, trials) in sorted(leaks.items()):
        points.append((method, mrays(method_args(method)), failures, trials))
    floor = min(wilson_upper(0, t) * 1e6 for _, _, _, t in points) / 3
    fig, ax = plt.subplots(figsize=(9, 6))
    zeros = 0
    for method, speed, failures, trials in sorted(points, key=lambda p: p[1]):
        y = failures / trials * 1e6 if failures else floor
        colour = "tab:red" if method.startswith("embree") else ("tab:green" if "double" in method else "tab:blue")
        ax.scatter([speed], [y], color=colour, marker="o" if failures else "v", s=50)
        name = {"embree-default": "embree-fast (--embree-fast)", RT_DEFAULT: f"{RT_DEFAULT} (rt's default)"}.get(method, method)
        label = name if failures else f"{name}: 0 in {trials:,} (95% ≤ {wilson_upper(0, trials) * 1e6:.2g}/M)"
        offset = (4, 3) if failures else (4, 6 + 11 * zeros)  # zero points share the floor: stack their labels
        zeros += 0 if failures else 1
        ax.annotate(label, (speed, y), fontsize=7, xytext=offset, textcoords="offset points",
                    arrowprops=None if failures else dict(arrowstyle="-", lw=0.3, color="grey"))
    # The front: faster and leaking less; a point is dominated if another is at least as fast and leaks no more.
    front = [p for p in points if not any(q is not p and q[1] >= p[1] and q[2] / q[3] <= p[2] / p[3] and
                                          (q[1] > p[1] or q[2] / q[3] < p[2] / p[3]) for q in points)]
    front.sort(key=lambda p: p[1])
    ax.plot([p[1] for p in front], [p[2] / p[3] * 1e6 if p[2] else floor for p in front], "k--", lw=1,
            label="Pareto front")
    speeds = {m: s for m, s, _, _ in points}
    note = ""
    if "watertight/float" in speeds and "moller-trumbore/float" in speeds:
        cost = speeds["moller-trumbore/float"] / speeds["watertight/float"] - 1
        note = (f"watertight/float takes {cost * 100:+.0f}% render time against moller-trumbore/float\n"
                f"(whole renders: triangle tests are one part of the time)")
    if "embree-default" in speeds and RT_DEFAULT in speeds:
        cost = speeds["embree-default"] / speeds[RT_DEFAULT] - 1
        note += (f"\n" if note else "") + (f"rt's default {RT_DEFAULT} takes {cost * 100:+.0f}% render time "
                                            f"against --embree-fast (embree-default)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"Mrays/s, whole render of {os.path.basename(SCENE)} at 160×120 (median of {REPS})")
    ax.set_ylabel("leaks per million rays, S1 ∪ S2 (zero drawn at the floor)")
    ax.set_title("Stability against speed" + (f"\n{note}" if note else ""), fontsize=9, wrap=True)
    ax.axhline(floor, color="grey", lw=0.5)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "stability_pareto.png"), dpi=110)
    return points, note


def onset(rows):
    fig, ax = plt.subplots(figsize=(9, 6))
    series = {}
    for r in rows:
        case, method, param = r["case"], r["method"], r["parameter"]
        if method.endswith("/double-hits"):
            continue
        m = re.match(r"(?:n=\d+ |layout=\S+ )?offset=([0-9.e+]+)$", param) if case in ("S1", "S2") else None
        m = m or (re.match(r"D/r=([0-9.e+]+)", param) if case in ("S5", "S6") else None)
        m = m or (re.match(r"(?:\S+ )?offset=([0-9.e+]+) self-hits", param) if case == "S4" else None)
        if not m:
            continue
        x = float(m.group(1))
        layout = re.match(r"(layout=\S+) ", param)
        key = f"{case} {method}" + (f" {layout.group(1)}" if layout else "")
        f, t = series.setdefault(key, {}).get(x, (0, 0))
        series[key][x] = (f + int(r["failures"]), t + int(r["trials"]))
    for key, values in sorted(series.items()):
        xs = sorted(values)
        ys = [max(values[x][0] / values[x][1], 1e-7) for x in xs]
        if max(ys) <= 1e-7:
            continue  # never fails: listed in the table instead
        ax.plot([math.log10(max(x, 1.0)) for x in xs], ys, marker="o", ms=3, lw=1, label=key)
    ax.axvline(math.log10(1e-4 / 2 ** -23), color="grey", ls=":", lw=1)
    ax.text(math.log10(1e-4 / 2 ** -23), 2e-7, " ε = 1e-4 = 1 ULP", fontsize=7, rotation=90)
    ax.axvline(3, color="grey", ls="--", lw=1)
    ax.text(3, 2e-7, " textbook sphere D/r ≈ 1e3", fontsize=7, rotation=90)
    ax.set_yscale("log")
    ax.set_xlabel("log10 of coordinate magnitude (S1, S2, S4) or of distance/radius (S5, S6)")
    ax.set_ylabel("failure rate (1e-7 = none)")
    ax.set_title("Where each method starts to fail")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "stability_onset.png"), dpi=110)


def table(rows):
    lines = ["| case | method | parameter | failures | trials | 95% Wilson | worst error |", "|---|---|---|---:|---:|---|---:|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['method']} | {r['parameter']} | {r['failures']} | {r['trials']} | "
                     f"{float(r['wilson_lower']):.2g} – {float(r['wilson_upper']):.2g} | {float(r['worst_error']):.3g} |")
    return "\n".join(lines)


def main():
    rows = read_rows()
    points, note = pareto(rows)
    onset(rows)
    speeds = "\n".join(f"| {m} | {s:.2f} | {f} | {t} |" for m, s, f, t in points)
    text = f"""# Stability suite

From `rt stability` (stability.csv), drawn by `bench/plot_stability.py`.

![stability against speed](stability_pareto.png)

{note.replace(chr(10), " ")}.

| method | Mrays/s ({SCENE}, 160×120) | S1 ∪ S2 leaks | rays |
|---|---:|---:|---:|
{speeds}

![failure onset](stability_onset.png)

## Every case × method × parameter

{table(rows)}
"""
    with open(os.path.join(RESULTS, "stability.md"), "w") as f:
        f.write(text)
    print(f"wrote {RESULTS}/stability_pareto.png, stability_onset.png, stability.md")


if __name__ == "__main__":
    main()
