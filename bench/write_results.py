#!/usr/bin/env python3
"""Writes bench/results/results.md: the machine the benchmarks ran on, and each part's charts and
findings, gathered from the per-part markdown files the plot scripts wrote."""
import os
import re
import subprocess
import sys

RESULTS = sys.argv[1] if len(sys.argv) > 1 else "bench/results"
EMBREE_INFO = sys.argv[2] if len(sys.argv) > 2 else "build/bench/rt_embree_info"


def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown"


def embree_report():
    try:
        out = subprocess.run([EMBREE_INFO], capture_output=True, text=True, timeout=30).stdout
    except OSError as e:
        return {"error": str(e)}
    info = {}
    m = re.search(r"Embree Ray Tracing Kernels (\S+)", out)
    info["version"] = m.group(1) if m else "unknown"
    m = re.search(r"Targets : (.*)\(supported\)", out)
    info["targets"] = m.group(1).strip() if m else "unknown"
    m = re.search(r"^\s*Tasking : (.*)$", out, re.M)
    info["tasking"] = m.group(1).strip() if m else "unknown"
    m = re.search(r"native_ray4 (\d) native_ray8 (\d) native_ray16 (\d)", out)
    info["packets"] = "4/8/16-wide native" if m and m.groups() == ("1", "1", "1") else (m.group(0) if m else "unknown")
    return info


def section(name, title):
    path = os.path.join(RESULTS, name)
    if not os.path.exists(path):
        return f"## {title}\n\n(not run: {name} is missing)\n"
    with open(path) as f:
        text = f.read()
    # Demote the part's own headings two levels, under this page's section.
    text = re.sub(r"^(#+) ", lambda m: "##" + m.group(1) + " ", text, flags=re.M)
    return f"## {title}\n\nFrom [{name}]({name}).\n\n{text}\n"


def main():
    e = embree_report()
    lines = [
        "# Benchmark results",
        "",
        "Written by `make bench` (bench/write_results.py). Timings are medians of repeated, interleaved runs on a",
        "shared machine; compare ratios measured side by side in one run, not absolute times across runs.",
        "",
        "## Machine",
        "",
        f"- CPU: {cpu_model()}, {os.cpu_count()} logical cores",
        f"- Embree {e.get('version')}, ISA targets it reports (verbose=1): {e.get('targets')}; {e.get('packets')} packets",
        f"- Tasking: {e.get('tasking')}",
        "",
    ]
    parts = [("scaling.md", "Naive against Embree: time per ray against triangle count"),
             ("accuracy.md", "Speed against accuracy"),
             ("stability.md", "Stability suite"),
             ("aa.md", "Antialiasing: time against error"),
             ("startup.md", "Start-up: launch to the first tile"),
             ("texture_startup.md", "Start-up and memory of textured glTF"),
             ("peers_povray.md", "rt against POV-Ray 3.7"),
             ("peers_povray_mesh.md", "rt against POV-Ray 3.7: the Whitted scene with a 100k-triangle mesh2"),
             ("peers_viewer.md", "rt against Embree's viewer: camera rays with eye-light shading"),
             ("peers_mitsuba.md", "rt against Mitsuba 3: camera rays and direct lighting on a 1M-triangle mesh"),
             ("overhead.md", "Overhead against bare Embree"),
             ("overhead_mesh1m.md", "Overhead against bare Embree on the 1M-triangle mesh (camera and shadow rays)"),
             ("callgrind.md", "Instructions per ray of rt's own code (callgrind)"),
             ("load.md", "Loading a 1M-triangle mesh: load and build time, memory"),
             ("json_load.md", "Loading JSON scenes: time against size"),
             ("instancing.md", "Placements of one 100k-triangle mesh: load, build and memory per placement"),
             ("shape_loop.md", "Few spheres: Embree user geometry against a loop beside the BVH"),
             ("png_encoding.md", "PNG output: filter and deflate level, time against size"),
             ("mpi.md", "Distributed rendering under mpirun: scaling, service rate, balance"),
             ("python.md", "The Python module: overhead against the CLI, ray batches against Open3D and embreex")]
    text = "\n".join(lines) + "\n" + "\n".join(section(n, t) for n, t in parts)
    with open(os.path.join(RESULTS, "results.md"), "w") as f:
        f.write(text)
    print(f"wrote {os.path.join(RESULTS, 'results.md')}")


if __name__ == "__main__":
    main()
