#!/usr/bin/env python3
"""The table and chart of rt_shape_loop_bench's CSV: render time with the spheres in Embree's BVH
(user geometry) and in a loop beside it, against their count, at 1 and 2 threads.

usage: plot_shape_loop.py SHAPE_LOOP.csv OUT_DIR   (writes shape_loop.md and shape_loop.png)

Each ratio (loop ÷ BVH) is paired per repetition (the two ran in the same interleaved round);
its median over the repetitions and a bootstrap 95% interval of that median (2,000 resamples).
The threshold rt uses (EmbreeOptions::analyticLoopUpTo) is the largest count at which the loop's
interval lies wholly below 1 at both thread counts, among the counts measured.
"""
import csv
import os
import random
import statistics
import sys
from collections import defaultdict


def bootstrap(values, seed=1):
    rng = random.Random(seed)
    meds = sorted(statistics.median(rng.choices(values, k=len(values))) for _ in range(2000))
    return meds[49], meds[1949]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    out_dir = sys.argv[2]
    seconds = defaultdict(dict)  # (scene, spheres, threads, mode) -> {rep: s}
    rays = {}
    for r in rows:
        key = (r["scene"], int(r["spheres"]), int(r["threads"]), r["mode"])
        seconds[key][int(r["rep"])] = float(r["seconds"])
        rays[(r["scene"], int(r["spheres"]))] = int(r["rays"])
    scenes = sorted({(k[0], k[1]) for k in seconds}, key=lambda s: (s[0] != "spheres", s[1]))
    threads = sorted({k[2] for k in seconds})
    md = ["# Few spheres: Embree user geometry against a loop beside the BVH", "",
          "Written by `rt_shape_loop_bench` and `bench/plot_shape_loop.py` (`make bench`): a whole "
          "render per run, every sphere either in Embree's BVH (one user-geometry callback per "
          "candidate) or tested by every ray beside it, as the planes are. Medians of "
          f"{len(next(iter(seconds.values())))} interleaved repetitions; loop ÷ BVH paired per "
          "repetition, with a bootstrap 95% interval of its median. The images are the same bits "
          "either way (the same intersection routine on the same interval).", ""]
    ratios = {}
    for t in threads:
        md += [f"## {t} thread{'s' if t > 1 else ''}", "",
               "| scene | spheres | rays | BVH ms | loop ms | loop ÷ BVH | 95% interval |",
               "|---|---|---|---|---|---|---|"]
        for scene, n in scenes:
            bvh, loop = seconds[(scene, n, t, "bvh")], seconds[(scene, n, t, "loop")]
            paired = [loop[k] / bvh[k] for k in sorted(bvh) if k in loop]
            lo, hi = bootstrap(paired)
            ratios[(scene, n, t)] = (statistics.median(paired), lo, hi)
            md.append(f"| {scene} | {n} | {rays[(scene, n)]:,} | "
                      f"{1e3 * statistics.median(bvh.values()):.1f} | "
                      f"{1e3 * statistics.median(loop.values()):.1f} | "
                      f"{statistics.median(paired):.3f} | {lo:.3f}–{hi:.3f} |")
        md.append("")
    counts = [n for scene, n in scenes if scene == "spheres"]
    wins = [n for n in counts if all(ratios[("spheres", n, t)][2] < 1.0 for t in threads)]
    below = [n for n in counts if all(n <= w for w in wins)] if wins else []
    threshold = max(below) if below else 0
    md += [f"Largest count up to which the loop wins at every thread count (interval below 1): "
           f"**{threshold}** (rt's EmbreeOptions::analyticLoopUpTo is 1).", ""]
    open(os.path.join(out_dir, "shape_loop.md"), "w").write("\n".join(md))
    print("\n".join(md))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for t, colour in zip(threads, ("tab:blue", "tab:orange")):
        med = [ratios[("spheres", n, t)][0] for n in counts]
        lo = [ratios[("spheres", n, t)][1] for n in counts]
        hi = [ratios[("spheres", n, t)][2] for n in counts]
        ax.plot(counts, med, "o-", color=colour, label=f"{t} thread{'s' if t > 1 else ''}")
        ax.fill_between(counts, lo, hi, color=colour, alpha=0.2)
    ax.axhline(1.0, color="gray", lw=0.8)
    ax.axvline(1, color="gray", lw=0.8, ls="--")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("spheres in the scene")
    ax.set_ylabel("render time, loop ÷ BVH (paired)")
    ax.set_title("Spheres beside the BVH against inside it (95% bootstrap bands)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "shape_loop.png"), dpi=110)


if __name__ == "__main__":
    main()
