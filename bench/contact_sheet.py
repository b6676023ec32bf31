#!/usr/bin/env python3
"""Renders every glTF model listed in ../shared/scenes-ext/MANIFEST.json with default options and
tiles the images, labelled, into bench/results/gltf_contact_sheet.png."""
import json
import math
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

RT = sys.argv[1] if len(sys.argv) > 1 else "build/rt"
OUT = sys.argv[2] if len(sys.argv) > 2 else "bench/results/gltf_contact_sheet.png"
SHARED = "../shared/scenes-ext"
WIDTH, HEIGHT = 240, 180


def main():
    manifest = os.path.join(SHARED, "MANIFEST.json")
    if not os.path.exists(manifest):
        print(f"skipped: {manifest} is absent")
        return
    with open(manifest) as f:
        models = list(json.load(f)["triangles"])  # null counts too: they render like the rest
    # One variant per model folder: the first listed (GLB where there is one).
    seen, chosen = set(), []
    for m in models:
        folder = m.split("/")[1]
        if folder not in seen:
            seen.add(folder)
            chosen.append(m)
    columns = 6
    rows = math.ceil(len(chosen) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(columns * 2.4, rows * 2.0))
    with tempfile.TemporaryDirectory() as tmp:
        for k, model in enumerate(chosen):
            ax = axes.flat[k]
            ax.axis("off")
            png = os.path.join(tmp, f"{k}.png")
            run = subprocess.run([RT, "render", os.path.join(SHARED, model), "--width", str(WIDTH), "--height",
                                  str(HEIGHT), "--quiet", "-o", png], capture_output=True, text=True)
            if run.returncode != 0:
                ax.text(0.5, 0.5, "failed", ha="center")
                print(f"{model}: exit {run.returncode}: {run.stderr.strip()[:200]}")
            else:
                ax.imshow(mpimg.imread(png))
            ax.set_title(model.split("/")[1], fontsize=7)
        for k in range(len(chosen), rows * columns):
            axes.flat[k].axis("off")
    fig.suptitle(f"Every glTF sample in scenes-ext, default options, {WIDTH}×{HEIGHT}, 1 spp", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT} ({len(chosen)} models)")


if __name__ == "__main__":
    main()
