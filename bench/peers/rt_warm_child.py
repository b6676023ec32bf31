"""Warm frames of rt in one process, for the peers that time their own warm frames (Embree's viewer,
Mitsuba 3). Run by the Python that has the rt module (make python's .venv):

    rt_warm_child.py SCENE WIDTH HEIGHT THREADS WARM FRAMES MODE [packets|single|mitsuba-embree]

MODE: eye-light (camera rays only, k_d·|N·D|) or direct (max_depth 0: camera rays and their shadow
rays). mitsuba-embree: packets, with the Embree settings Mitsuba 3 builds its scenes with (high
build quality, spatial splits; not robust). The scene is loaded once; WARM untimed renders, then
FRAMES timed ones. Prints one JSON object: each timed frame's render seconds (rt's own
render_seconds: the frame, without the BVH build that rt.render repeats per call) and the rays it
traced; the scene's load seconds and each render's BVH build seconds.
"""
import json
import sys
import time

import rt


def main():
    if len(sys.argv) not in (8, 9):
        sys.exit("usage: rt_warm_child.py SCENE WIDTH HEIGHT THREADS WARM FRAMES MODE "
                 "[packets|single|mitsuba-embree]")
    scene_path, width, height, threads, warm, frames, mode = sys.argv[1:8]
    tracing = sys.argv[8] if len(sys.argv) == 9 else "packets"
    if mode not in ("eye-light", "direct"):
        sys.exit(f"rt_warm_child.py: unknown mode {mode}")
    if tracing not in ("packets", "single", "mitsuba-embree"):
        sys.exit(f"rt_warm_child.py: unknown tracing {tracing}")
    start = time.perf_counter()
    scene = rt.load(scene_path)
    load = time.perf_counter() - start
    options = dict(width=int(width), height=int(height), threads=int(threads), packets=tracing != "single")
    if tracing == "mitsuba-embree":
        options.update(embree_quality="high", embree_robust=False)
    if mode == "eye-light":
        options["eye_light"] = True
    else:
        options["max_depth"] = 0
    seconds, rays, build = [], [], []
    for k in range(int(warm) + int(frames)):
        stats = rt.render(scene, **options).stats
        build.append(stats["build_seconds"])
        if k >= int(warm):
            seconds.append(stats["render_seconds"])
            rays.append(stats["rays"])
    print(json.dumps({"load": load, "build": build, "seconds": seconds, "rays": rays}))


if __name__ == "__main__":
    main()
