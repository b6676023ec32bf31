#!/usr/bin/env python3
"""The stability suite run whole in quick mode, as `make bench` runs it in full, and its CSV read back:

    tests/stability_csv_test.py RT OUT_DIR

Runs `RT stability --quick --out OUT_DIR` and checks OUT_DIR/stability.csv: the header the
suite's readers rely on, every case S1 to S13 present, every row with trials > 0 and
failures <= trials, and the rate and Wilson interval columns consistent with the counts.
Exit status 1 with one line per problem."""
import csv
import math
import os
import subprocess
import sys

HEADER = ["case", "method", "parameter", "failures", "trials", "rate", "wilson_lower", "wilson_upper",
          "worst_error", "note"]
CASES = [f"S{i}" for i in range(1, 14)]


def wilson(failures, trials, z=1.959963984540054):
    """The 95% Wilson score interval, computed here rather than read from the suite."""
    p = failures / trials
    denominator = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def close(written, value):
    """The CSV prints %.6g: six significant digits, so a relative 1e-5 covers the rounding."""
    return abs(written - value) <= 1e-5 * max(abs(value), 1e-300) + 1e-12


def check(path):
    problems = []
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0] != HEADER:
        return [f"{path}: header {rows[0] if rows else None}, expected {HEADER}"]
    seen = {}
    for number, row in enumerate(rows[1:], start=2):
        where = f"{path}:{number}"
        if len(row) != len(HEADER):
            problems.append(f"{where}: {len(row)} fields, expected {len(HEADER)}")
            continue
        r = dict(zip(HEADER, row))
        seen[r["case"]] = seen.get(r["case"], 0) + 1
        try:
            failures, trials = int(r["failures"]), int(r["trials"])
            rate, lower, upper = float(r["rate"]), float(r["wilson_lower"]), float(r["wilson_upper"])
        except ValueError as e:
            problems.append(f"{where}: {e}")
            continue
        if trials <= 0:
            problems.append(f"{where}: {r['case']} {r['method']} {r['parameter']}: {trials} trials")
            continue
        if not 0 <= failures <= trials:
            problems.append(f"{where}: {failures} failures in {trials} trials")
        if not close(rate, failures / trials):
            problems.append(f"{where}: rate {rate}, but {failures}/{trials} = {failures / trials}")
        lo, hi = wilson(failures, trials)
        if not (close(lower, lo) and close(upper, hi)):
            problems.append(f"{where}: Wilson interval ({lower}, {upper}), computed ({lo:.6g}, {hi:.6g})")
    for case in CASES:
        if case not in seen:
            problems.append(f"{path}: no row for case {case}")
    extra = sorted(set(seen) - set(CASES))
    if extra:
        problems.append(f"{path}: rows for unknown cases {extra}")
    return problems


def main():
    rt, out = sys.argv[1], sys.argv[2]
    csv_path = os.path.join(out, "stability.csv")
    if os.path.exists(csv_path):
        os.remove(csv_path)  # a CSV left by an earlier run proves nothing
    run = subprocess.run([rt, "stability", "--quick", "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    if run.returncode != 0:
        print(f"rt stability exited {run.returncode}:\n{run.stderr}")
        return 1
    problems = check(csv_path) if os.path.exists(csv_path) else [f"no {csv_path}"]
    for p in problems:
        print(p)
    if not problems:
        print(f"{csv_path}: every case S1-S13, every row with trials")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
