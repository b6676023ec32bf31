#!/usr/bin/env python3
"""Loading JSON scenes against their size: `rt render`'s load time for scenes of 10^3 to 10^6
spheres, of 10^3 to 10^5 materials, and for an object of 10^3 to 10^5 unknown keys. Writes
OUT_DIR/json_load.csv, json_load.md and json_load.png (load time against size, log-log).

usage: json_load_scaling.py RT_BINARY OUT_DIR [--runs N] [--baseline OLD_RT_BINARY]
                            [--max-seconds S] [--quick]

The scenes (written to a temporary folder, never kept):
  spheres    N spheres on a square grid, each naming one of 8 materials ("type", "center",
             "radius", "material"), N = 10^3, 10^4, 10^5, 10^6
  materials  N materials (diffuse, specular, shininess), each named by one sphere, N = 10^3 .. 10^5
  unknown    an image section followed by N top-level keys "k0".."kN-1" that rt does not know;
             rt refuses the file (exit 2, "/k0: unknown key"), N = 10^3 .. 10^5
Each scene is rendered at 8x6 (`--width 8 --height 6 --threads 1 -q`) with `--stats`, whose
seconds.load is the time from the start of loading to the loaded scene (reading, parsing and
checking the file; not the BVH build). The refused scene writes no stats: its time is the
process's wall clock, launch to exit. Runs are interleaved (each round runs every scene once) and
the median is reported. The goal: 10^6 spheres in at most 3 s, 10^5 materials in at most 1 s, and
time linear in the size (a log-log slope near 1).

--baseline runs another binary (for example rt before this loader) on the same scenes in the
same rounds; once a baseline's next size is predicted to take more than --max-seconds (default
60: ten times the last time, or more if the time grew faster from the size before), the larger
sizes of that series are skipped for it, and a size whose first run took more than 10 s is not
repeated. --quick stops each series at 10^5 (10^4 materials).
"""
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

GOALS = {("spheres", 10**6): 3.0, ("materials", 10**5): 1.0}  # seconds
SLOW_BASELINE = 10.0  # seconds: a baseline's size this slow runs once, not in every round


def sizes(series, quick):
    top = {"spheres": 6, "materials": 5, "unknown": 5}[series]
    if quick:
        top = min(top, 4 if series == "materials" else 5)
    return [10**k for k in range(3, top + 1)]


def sphere(i, n, material):
    side = max(1, math.isqrt(n - 1) + 1)
    x, z = i % side, i // side
    return ('{"type":"sphere","center":[%d,0,%d],"radius":0.4,"material":"%s"}'
            % (x - side // 2, -z, material))


def camera(n):
    side = max(1, math.isqrt(n - 1) + 1)
    return '"camera":{"from":[0,%d,%d],"to":[0,0,%d],"fov_y":60}' % (side, side // 2, -side // 2)


def write_spheres(path, n):
    names = ["m%d" % k for k in range(8)]
    with open(path, "w") as f:
        f.write('{"image":{"width":8,"height":6},%s,\n"materials":{' % camera(n))
        f.write(",".join('"%s":{"diffuse":[0.%d,0.5,0.5]}' % (m, k + 1) for k, m in enumerate(names)))
        f.write('},\n"lights":[{"type":"point","position":[0,100,0]}],\n"objects":[\n')
        f.write(",\n".join(sphere(i, n, names[i % 8]) for i in range(n)))
        f.write("\n]}\n")


def write_materials(path, n):
    with open(path, "w") as f:
        f.write('{"image":{"width":8,"height":6},%s,\n"materials":{\n' % camera(n))
        f.write(",\n".join('"mat%d":{"diffuse":[%.3f,0.5,0.5],"specular":[0.2,0.2,0.2],"shininess":%d}'
                           % (i, (i % 1000) / 1000, 1 + i % 100) for i in range(n)))
        f.write('},\n"lights":[{"type":"point","position":[0,100,0]}],\n"objects":[\n')
        f.write(",\n".join(sphere(i, n, "mat%d" % i) for i in range(n)))
        f.write("\n]}\n")


def write_unknown(path, n):
    with open(path, "w") as f:
        f.write('{"image":{"width":8,"height":6},\n')
        f.write(",\n".join('"k%d":[%d,%d,%d]' % (i, i, i + 1, i + 2) for i in range(n)))
        f.write("\n}\n")


WRITERS = {"spheres": write_spheres, "materials": write_materials, "unknown": write_unknown}


def run_once(rt, scene, tmp):
    """(seconds, source, exit status): seconds.load from --stats, or the wall clock if refused."""
    png, stats = os.path.join(tmp, "out.png"), os.path.join(tmp, "stats.json")
    if os.path.exists(stats):
        os.remove(stats)
    t0 = time.monotonic()
    p = subprocess.Popen([rt, "render", scene, "--width", "8", "--height", "6", "--threads", "1",
                          "-q", "-o", png, "--stats", stats],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.monotonic() - t0
    cpu = usage.ru_utime + usage.ru_stime
    if p.returncode == 0:
        with open(stats) as f:
            return json.load(f)["seconds"]["load"], cpu, "stats", 0
    return wall, cpu, "wall", p.returncode


def fit_slope(points):
    """Least-squares slope of log10(t) against log10(N)."""
    xs = [math.log10(n) for n, _ in points]
    ys = [math.log10(t) for _, t in points]
    if len(xs) < 2:
        return float("nan")
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def measure(binaries, runs, max_seconds, quick, tmp):
    """rows: one per (binary label, series, N) with the medians; scenes are interleaved."""
    scenes = []
    for series in ("spheres", "materials", "unknown"):
        for n in sizes(series, quick):
            path = os.path.join(tmp, "%s_%d.json" % (series, n))
            WRITERS[series](path, n)
            scenes.append((series, n, path, os.path.getsize(path)))
    times = {}  # (label, series, n) -> [seconds]
    cpus = {}  # (label, series, n) -> [the process's CPU seconds]
    status = {}
    skipped = {}  # (label, series) -> the last size run: the next is predicted too slow
    last = {}  # (label, series) -> the previous size's first time
    for round_ in range(runs):
        for label, rt in binaries:
            for series, n, path, _ in scenes:
                if n > skipped.get((label, series), n):
                    continue
                first = times.get((label, series, n))
                if label != "rt" and first and first[0] > SLOW_BASELINE:
                    continue  # one run of a slow baseline is enough to chart it
                t, cpu, source, code = run_once(rt, path, tmp)
                times.setdefault((label, series, n), []).append(t)
                cpus.setdefault((label, series, n), []).append(cpu)
                status[(label, series, n)] = (source, code)
                if round_ == 0 and label != "rt":
                    # the next size (10 N) predicted at the growth seen from the previous one
                    growth = max(10.0, t / last[(label, series)]) if (label, series) in last else 10.0
                    last[(label, series)] = max(t, 1e-3)
                    if t * growth > max_seconds:
                        skipped[(label, series)] = n
    rows = []
    for series, n, _, size in scenes:
        for label, _ in binaries:
            ts = times.get((label, series, n))
            if not ts:
                continue
            source, code = status[(label, series, n)]
            rows.append({"binary": label, "series": series, "n": n, "bytes": size,
                         "runs": len(ts), "seconds_median": statistics.median(ts),
                         "seconds_min": min(ts), "seconds_max": max(ts),
                         "process_cpu_seconds_median": statistics.median(cpus[(label, series, n)]),
                         "timed_by": source,
                         "exit_status": code})
    return rows


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: ("%.4f" % v if isinstance(v, float) else v) for k, v in r.items()})


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colors = {"spheres": "tab:blue", "materials": "tab:green", "unknown": "tab:red"}
    fig, ax = plt.subplots(figsize=(7, 5))
    for (label, style) in (("rt", "-o"), ("baseline", ":x")):
        for series, color in colors.items():
            pts = [(r["n"], r["seconds_median"]) for r in rows
                   if r["binary"] == label and r["series"] == series]
            if pts:
                ax.plot(*zip(*pts), style, color=color, label="%s: %s" % (label, series))
    ns = [r["n"] for r in rows]
    lo, hi = min(ns), max(ns)
    ref = min(r["seconds_median"] for r in rows if r["n"] == lo)
    ax.plot([lo, hi], [ref, ref * hi / lo], "--", color="grey", linewidth=0.8, label="slope 1 (linear)")
    for (series, n), goal in GOALS.items():
        ax.plot([n], [goal], "*", color=colors[series], markersize=12, markerfacecolor="none")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N (spheres, materials or unknown keys)")
    ax.set_ylabel("load time (s)")
    ax.set_title("JSON scene load time against size (stars: goals)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def write_md(rows, path, runs, load_before, load_after):
    lines = ["# Loading JSON scenes: time against size", "",
             "`bench/json_load_scaling.py`: `rt render SCENE --width 8 --height 6 --threads 1` with "
             "`--stats`; the time is `seconds.load` (read, parse, check; no BVH build), or the wall "
             "clock for the refused file of unknown keys. Median of %d interleaved runs (min–max in "
             "brackets). Load average %s before, %s after." % (runs, load_before, load_after), "",
             "The process CPU column is the whole run's user and system time (load, BVH build on one "
             "thread, render, exit): less disturbed by other load on the machine than the wall "
             "clock, an upper bound on the load's own CPU time.", "",
             "| binary | series | N | file MB | seconds | process CPU s | slope from the previous N |",
             "|---|---|---:|---:|---:|---:|---:|"]
    prev = {}
    for r in rows:
        key = (r["binary"], r["series"])
        slope = ""
        if key in prev:
            slope = "%.2f" % fit_slope([prev[key], (r["n"], r["seconds_median"])])
        prev[key] = (r["n"], r["seconds_median"])
        lines.append("| %s | %s | %d | %.1f | %.3f [%.3f–%.3f] | %.3f | %s |" % (
            r["binary"], r["series"], r["n"], r["bytes"] / 1e6, r["seconds_median"],
            r["seconds_min"], r["seconds_max"], r["process_cpu_seconds_median"], slope))
    lines += ["", "Log-log slope of time against N over each whole series (1 is linear):", ""]
    for key in dict.fromkeys((r["binary"], r["series"]) for r in rows):
        pts = [(r["n"], r["seconds_median"]) for r in rows if (r["binary"], r["series"]) == key]
        lines.append("- %s, %s: %.2f (N = %d .. %d)" % (key[0], key[1], fit_slope(pts),
                                                       pts[0][0], pts[-1][0]))
    lines += ["", "Goals:", ""]
    for (series, n), goal in GOALS.items():
        got = [r for r in rows if r["binary"] == "rt" and r["series"] == series and r["n"] == n]
        if got:
            t, cpu = got[0]["seconds_median"], got[0]["process_cpu_seconds_median"]
            lines.append("- %s, N = %d: %.3f s wall (%s), %.3f s process CPU (%s); goal ≤ %.1f s" % (
                series, n, t, "met" if t <= goal else "NOT met", cpu,
                "met" if cpu <= goal else "NOT met", goal))
    lines += ["", "![load time against size](json_load.png)", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    rt, out_dir = args[0], args[1]
    runs = int(args[args.index("--runs") + 1]) if "--runs" in args else 3
    max_seconds = float(args[args.index("--max-seconds") + 1]) if "--max-seconds" in args else 60
    binaries = [("rt", rt)]
    if "--baseline" in args:
        binaries.append(("baseline", args[args.index("--baseline") + 1]))
    load_before = "%.2f %.2f %.2f" % os.getloadavg()
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        rows = measure(binaries, runs, max_seconds, "--quick" in args, tmp)
    load_after = "%.2f %.2f %.2f" % os.getloadavg()
    write_csv(rows, os.path.join(out_dir, "json_load.csv"))
    write_md(rows, os.path.join(out_dir, "json_load.md"), runs, load_before, load_after)
    plot(rows, os.path.join(out_dir, "json_load.png"))
    for r in rows:
        print("%-8s %-9s %8d  %.3f s" % (r["binary"], r["series"], r["n"], r["seconds_median"]))
    print("wrote", os.path.join(out_dir, "json_load.md"))


if __name__ == "__main__":
    main()
