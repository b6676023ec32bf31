"""What the peer scripts share: the machine's load, the bootstrap interval of a median, and bare
Embree's camera-ray rate."""
import csv
import os
import random
import statistics
import subprocess


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def bootstrap_median(values, seed=1, resamples=4000):
    """A percentile bootstrap 95% interval of the median of `values` (a fixed seed: the same
    samples give the same interval)."""
    rng = random.Random(seed)
    medians = sorted(statistics.median(rng.choices(values, k=len(values))) for _ in range(resamples))
    return medians[int(0.025 * resamples)], medians[int(0.975 * resamples) - 1]


def bare_camera_rate(bench, scene, threads, tmp):
    """Bare rtcIntersect16 on the camera rays of `scene` (rt_overhead_bench --only rtcIntersect16:
    4×4-pixel packets, coherent, warm, no shading): (Mrays/s, rays). Raises RuntimeError."""
    out = os.path.join(tmp, "bare.csv")
    cmd = [bench, "--scene", scene, "--only", "rtcIntersect16", "--threads", str(threads), "--reps", "1",
           "--min-seconds", "0.3", "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        raise RuntimeError(f"rt_overhead_bench failed ({p.returncode}): {' '.join(cmd)}\n"
                           f"{p.stdout[-2000:]}{p.stderr[-2000:]}")
    with open(out, newline="") as f:
        rows = [r for r in csv.DictReader(f)
                if r["kind"] == "camera" and r["side"] == "bare" and r["query"] == "rtcIntersect16"]
    if len(rows) != 1:
        raise RuntimeError(f"rt_overhead_bench wrote {len(rows)} rows of bare camera rtcIntersect16, not 1")
    return float(rows[0]["mrays_median"]), int(rows[0]["rays"])
