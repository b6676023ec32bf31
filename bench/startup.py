"""Start-up of `rt render` on the default scene: where the time from launch to the first finished
tile goes. Writes OUT_DIR/startup.md.

usage: startup.py RT_BINARY OUT_DIR [--runs N]

Each run launches rt with --stats and reads its start-up milestones (seconds since the process
started, from the kernel's start time in /proc/self/stat: 10 ms ticks) and the first tile's wall
clock. The launcher's own clock, read just before the launch, times the first tile finely; the
milestones before it are placed by their distance to the first tile, which needs no tick.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    rt, out_dir = args[0], args[1]
    runs = int(args[args.index("--runs") + 1]) if "--runs" in args else 21
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    scene = os.path.join(root, "scenes", "whitted.json")
    load_before = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        png, stats = os.path.join(tmp, "w.png"), os.path.join(tmp, "s.json")
        for _ in range(runs):
            t0 = time.time()
            subprocess.run([rt, "render", scene, "-q", "-o", png, "--stats", stats],
                           stdout=subprocess.DEVNULL, check=True)
            t_exit = time.time() - t0
            with open(stats) as f:
                d = json.load(f)
            s = d["startup"]
            tile = s["first_tile_unix"] - t0  # the launcher's clock
            rows.append({
                "command": tile - (s["first_tile"] - s["command"]),
                "scene_loaded": tile - (s["first_tile"] - s["scene_loaded"]),
                "bvh_built": tile - (s["first_tile"] - s["bvh_built"]),
                "first_tile": tile,
                "images_written": tile + (s["images_written"] - s["first_tile"]),
                "exit": t_exit,
                "ticks_first_tile": s["first_tile"],
                "render": d["seconds"]["render"],
            })
    def med(key):
        return statistics.median(r[key] for r in rows) * 1000.0

    def rng(key):
        return f"{min(r[key] for r in rows) * 1000.0:.1f}–{max(r[key] for r in rows) * 1000.0:.1f}"

    steps = [("command", "process start to the render command (exec, dynamic linking, static init, CLI parse)"),
             ("scene_loaded", "scene loaded (JSON scene and its OBJ)"),
             ("bvh_built", "Embree device and BVH built"),
             ("first_tile", "first 16×16 tile finished"),
             ("images_written", "whole image rendered and the PNG written"),
             ("exit", "process exited")]
    lines = ["# Start-up", "",
             f"`rt render scenes/whitted.json` (640×480, PNG), {runs} runs; milliseconds after the launch, "
             "median (min–max). The launcher reads its clock just before starting rt; rt reports the first tile's "
             "wall-clock time and the other milestones' distance to it. The kernel's own start time "
             "(/proc/self/stat, 10 ms ticks) puts the first tile at "
             f"{med('ticks_first_tile'):.1f} ms median.", "",
             f"Load average before / after the runs: {' '.join(f'{x:.2f}' for x in load_before)} / "
             f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}.", "",
             "| milestone | ms after launch | step |", "|---|---|---|"]
    prev = 0.0
    for key, text in steps:
        m = med(key)
        lines.append(f"| {text} | {m:.1f} ({rng(key)}) | {m - prev:+.1f} |")
        prev = m
    lines += ["", f"Goal: the first tile under 50 ms after the start: **{med('first_tile'):.1f} ms** "
              f"({'met' if med('first_tile') < 50 else 'missed'}). The render itself took {med('render'):.1f} ms.", ""]
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "startup.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
