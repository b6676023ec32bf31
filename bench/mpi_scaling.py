#!/usr/bin/env python3
"""Distributed rendering under mpirun: strong scaling, rank 0's service rate, load balance and
start-up. Writes OUT_DIR/mpi.md and OUT_DIR/mpi.csv.

usage: mpi_scaling.py RT_BINARY MESH_JSON OUT_DIR [--runs N] [--quick]

Strong scaling, on scenes/whitted.json and MESH_JSON (the 1M-triangle mesh, rt_gen_mesh) at
1920x1080 with --spp 16: one process with 2 threads, 2 ranks with 1 thread each (rank 0 renders
too), 3 ranks with 1 thread each where rank 0 only serves (--coordinator-only), and one process
with 1 thread. Each configuration runs once per round, rounds interleaved; medians of N rounds
(default 3). The figure is rank 0's seconds.render (tiles handed out, rendered and gathered;
every rank loads and builds on its own before), and the job's wall clock from launch to exit.
Parallel efficiency of 2 ranks = T(1 process x 2 threads) / T(2 ranks x 1 thread).

Service rate: 8 ranks (oversubscribed on this machine), rank 0 serving only, on tiles that cost
almost nothing (--eye-light, 1920x1080: 8,160 tiles of 256 camera rays): tiles per second rank 0
hands out and gathers, and the bytes a worker sends per tile. The workers share the cores with
rank 0, so the rate is a lower bound on what rank 0 alone could serve.

Load balance: 2 ranks of 1 thread, each bound to its core, rank 1's core shared with a busy loop
(rank 1 has half a core): the time against one process with 1 thread (T1), against T1 / 1.5 (the
job's 1.5 cores, shared as well as dynamic sharing can) and T1 (halves split in advance, the slow
rank's at half speed), and the tiles each rank took.

Start-up: the first tile's time since the process started (--stats startup.first_tile) for rt
alone and for rank 0 under mpirun -np 2, on the default scene at its size; medians of 11.

Every mpirun is `mpirun -q --bind-to none --oversubscribe` (as root with Open MPI's
allow-run-as-root variables).
"""
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

MPIRUN = ["mpirun", "-q", "--bind-to", "none", "--oversubscribe"]


def env():
    e = dict(os.environ)
    e["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    e["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return e


def run(command, stats_file):
    start = time.monotonic()
    r = subprocess.run(command, env=env(), capture_output=True, text=True)
    wall = time.monotonic() - start
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(command)}\n{r.stderr}")
    with open(stats_file) as f:
        return json.load(f), wall


def main():
    args = sys.argv[1:]
    if len(args) < 3:
        sys.exit(__doc__)
    rt, mesh, out_dir = os.path.abspath(args[0]), os.path.abspath(args[1]), args[2]
    runs = int(args[args.index("--runs") + 1]) if "--runs" in args else 3
    quick = "--quick" in args
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    whitted = os.path.join(root, "scenes", "whitted.json")
    size = ["--width", "480", "--height", "270"] if quick else ["--width", "1920", "--height", "1080"]
    load_before = os.getloadavg()
    rows, lines = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out, stats = os.path.join(tmp, "o.png"), os.path.join(tmp, "s.json")
        common = size + ["--spp", "16", "--quiet", "-o", out, "--stats", stats]
        configs = [
            ("1 process x 2 threads", lambda s: [rt, "render", s, "--threads", "2"]),
            ("2 ranks x 1 thread", lambda s: MPIRUN + ["-np", "2", rt, "render", s, "--threads", "1"]),
            ("3 ranks x 1 thread, rank 0 serving only",
             lambda s: MPIRUN + ["-np", "3", rt, "render", s, "--threads", "1", "--coordinator-only"]),
            ("1 process x 1 thread", lambda s: [rt, "render", s, "--threads", "1"]),
        ]
        lines.append("## Strong scaling\n")
        lines.append(f"1920x1080, --spp 16; median of {runs} interleaved rounds (min–max).\n")
        lines.append("| scene | configuration | rank 0 render s | job wall s | tiles by rank |")
        lines.append("|---|---|---:|---:|---|")
        for name, scene in (("whitted.json", whitted), ("mesh1m (1M triangles)", mesh)):
            times = {c: [] for c, _ in configs}
            walls = {c: [] for c, _ in configs}
            tiles = {}
            for _ in range(runs):
                for label, make in configs:
                    s, wall = run(make(scene) + common, stats)
                    times[label].append(s["seconds"]["render"])
                    walls[label].append(wall)
                    tiles[label] = "/".join(str(r["tiles"]) for r in s.get("ranks", []))
            for label, _ in configs:
                t, w = times[label], walls[label]
                lines.append(f"| {name} | {label} | {statistics.median(t):.3f} [{min(t):.3f}–{max(t):.3f}] "
                             f"| {statistics.median(w):.3f} | {tiles[label] or '—'} |")
                rows.append({"part": "scaling", "scene": name, "config": label,
                             "render_s": statistics.median(t), "wall_s": statistics.median(w)})
            eff = statistics.median(times[configs[0][0]]) / statistics.median(times[configs[1][0]])
            effw = statistics.median(walls[configs[0][0]]) / statistics.median(walls[configs[1][0]])
            lines.append(f"| {name} | **efficiency of 2 ranks** | **{eff:.1%}** (render) | "
                         f"**{effw:.1%}** (wall) | goal ≥ 90% |")
        lines.append("")

        # rank 0's service rate
        lines.append("## Rank 0's service rate\n")
        service = []
        for _ in range(runs):
            s, _ = run(MPIRUN + ["-np", "8", rt, "render", whitted, "--width", "1920", "--height", "1080",
                                 "--eye-light", "--threads", "1", "--coordinator-only", "--quiet",
                                 "-o", out, "--stats", stats], stats)
            ranks = s["ranks"]
            worker_tiles = sum(r["tiles"] for r in ranks[1:])
            worker_bytes = sum(r["bytes_sent"] for r in ranks[1:])
            service.append((worker_tiles / s["seconds"]["render"], worker_bytes / worker_tiles,
                            ranks[0]["bytes_sent"] / worker_tiles, s["seconds"]["render"]))
        rate = statistics.median(x[0] for x in service)
        per_tile = statistics.median(x[1] for x in service)
        handed = statistics.median(x[2] for x in service)
        lines.append("8 ranks on 2 cores, rank 0 serving only, `--eye-light` at 1920x1080 (8,160 tiles), "
                     f"--threads 1; median of {runs}.\n")
        lines.append(f"- tiles per second rank 0 handed out and gathered: **{rate:,.0f}** "
                     f"(render {statistics.median(x[3] for x in service):.3f} s)")
        lines.append(f"- bytes a worker sends per tile: {per_tile:,.0f} (16x16 RGB floats and the tile's index)")
        lines.append(f"- bytes rank 0 sends per tile: {handed:,.1f} (tile indices, in batches)")
        lines.append("")
        rows.append({"part": "service", "scene": "whitted.json eye-light", "config": "-np 8 coordinator-only",
                     "render_s": statistics.median(x[3] for x in service), "wall_s": rate})

        # load balance: rank 1 on a core it shares with a busy loop
        lines.append("## Load balance\n")
        slowed, alone, shares = [], [], []
        for _ in range(runs):
            hog = subprocess.Popen(["taskset", "-c", "1", "sh", "-c", "while :; do :; done"])
            try:
                s, _ = run(["mpirun", "-q", "--bind-to", "core", "--map-by", "core", "-np", "2", rt,
                            "render", whitted, *common, "--threads", "1"], stats)
            finally:
                hog.kill()
                hog.wait()
            slowed.append(s["seconds"]["render"])
            shares.append((s["ranks"][0]["tiles"], s["ranks"][1]["tiles"]))
            s, _ = run([rt, "render", whitted, *common, "--threads", "1"], stats)
            alone.append(s["seconds"]["render"])
        t, t1 = statistics.median(slowed), statistics.median(alone)
        lines.append("whitted.json as above, 2 ranks x 1 thread bound to one core each (`--bind-to core`), "
                     "rank 1's core shared with a busy loop (`taskset -c 1`): rank 1 has half a core, the "
                     f"job 1.5 cores. Median of {runs}, against one process with 1 thread (T1):\n")
        lines.append(f"- render {t:.3f} s; T1 {t1:.3f} s; {t / t1:.3f} T1")
        lines.append(f"- balanced as dynamic sharing can be: T1 / 1.5 = {t1 / 1.5:.3f} s; "
                     f"halves split in advance would take T1 = {t1:.3f} s (rank 1's half at half speed)")
        lines.append(f"- tiles: rank 0 {shares[-1][0]}, rank 1 {shares[-1][1]} "
                     f"(rank 1's share {shares[-1][1] / sum(shares[-1]):.1%}; its share of the capacity 33.3%)")
        lines.append("")
        rows.append({"part": "balance", "scene": "whitted.json", "config": "rank 1 at half a core",
                     "render_s": t, "wall_s": t1})

        # start-up
        lines.append("## Start-up\n")
        firsts = {"rt alone": [], "rank 0 under mpirun -np 2": []}
        for _ in range(3 if quick else 11):
            s, _ = run([rt, "render", whitted, "--quiet", "-o", out, "--stats", stats], stats)
            firsts["rt alone"].append(s["startup"]["first_tile"])
            s, _ = run(MPIRUN + ["-np", "2", rt, "render", whitted, "--quiet", "-o", out, "--stats", stats],
                       stats)
            firsts["rank 0 under mpirun -np 2"].append(s["startup"]["first_tile"])
        for label, values in firsts.items():
            lines.append(f"- {label}: first tile {statistics.median(values) * 1000:.0f} ms after the "
                         f"process started (median; the kernel's start time has 10 ms ticks)")
            rows.append({"part": "startup", "scene": "whitted.json", "config": label,
                         "render_s": statistics.median(values), "wall_s": 0})
        lines.append("")

    load_after = os.getloadavg()
    head = ["# Distributed rendering (mpirun)\n",
            "`bench/mpi_scaling.py` on this machine (2 cores). Load average "
            f"{load_before[0]:.2f} before, {load_after[0]:.2f} after.\n"]
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "mpi.md"), "w") as f:
        f.write("\n".join(head + lines) + "\n")
    with open(os.path.join(out_dir, "mpi.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["part", "scene", "config", "render_s", "wall_s"])
        w.writeheader()
        w.writerows(rows)
    print("\n".join(head + lines))


if __name__ == "__main__":
    main()
