"""Mitsuba 3 (variant llvm_ad_rgb) on the work of bench/peers/mitsuba_peer.py. Run by the Python of
the bench's Mitsuba environment, DRJIT_LIBLLVM_PATH naming an LLVM shared library:

    mitsuba_child.py OBJ CAMERA_JSON WIDTH HEIGHT THREADS WARM FRAMES MODE [OUT.npy]

MODE: depth (the `depth` integrator: camera rays only) or direct (`direct`, emitter_samples 1,
bsdf_samples 0: camera rays and one shadow ray per hit to the point light). CAMERA_JSON is the rt
scene's camera and light as JSON ({"from", "to", "up", "fov_y", "light"}). One sample per pixel,
box filter. WARM untimed renders (the first compiles the kernels), then FRAMES timed ones, each
through dr.eval and dr.sync_thread. Prints one JSON object: the load and each frame's seconds.
With OUT.npy the last frame is saved there as a numpy array (a whole-process run: WARM 0,
FRAMES 1; Mitsuba 3.9.1's EXR writer was seen to hang at 1 thread).
"""
import json
import sys
import time


def main():
    if len(sys.argv) not in (9, 10):
        sys.exit("usage: mitsuba_child.py OBJ CAMERA_JSON WIDTH HEIGHT THREADS WARM FRAMES MODE [OUT.npy]")
    obj, camera_json, width, height, threads, warm, frames, mode = sys.argv[1:9]
    out = sys.argv[9] if len(sys.argv) == 10 else None
    import drjit as dr
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(int(threads))
    cam = json.loads(camera_json)
    integrator = ({"type": "depth"} if mode == "depth" else
                  {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0})
    start = time.perf_counter()
    scene = mi.load_dict({
        "type": "scene",
        "integrator": integrator,
        "sensor": {
            "type": "perspective", "fov": cam["fov_y"], "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=cam["from"], target=cam["to"], up=cam["up"]),
            "film": {"type": "hdrfilm", "width": int(width), "height": int(height), "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 1},
        },
        "mesh": {"type": "obj", "filename": obj, "bsdf": {"type": "diffuse"}},
        "light": {"type": "point", "position": cam["light"], "intensity": {"type": "rgb", "value": 100.0}},
    })
    load = time.perf_counter() - start
    seconds = []
    image = None
    for k in range(int(warm) + int(frames)):
        t = time.perf_counter()
        image = mi.render(scene, spp=1, seed=k)
        dr.eval(image)
        dr.sync_thread()
        if k >= int(warm):
            seconds.append(time.perf_counter() - t)
    if out:
        import numpy as np
        np.save(out, np.array(image))
    print(json.dumps({"load": load, "seconds": seconds}))


if __name__ == "__main__":
    main()
