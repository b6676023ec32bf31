#!/usr/bin/env python3
"""`mpirun -np 3 rt render ...` against `rt render ...`, and the faults of a distributed render.

usage: mpi_render_test.py RT_BINARY SOURCE_DIR

Each render under mpirun must write the same bytes as the one-process render: PNG and EXR, AOVs,
--spp, adaptive antialiasing, --crop, the naive backend, a textured glTF. Bad input exits 2 with
one message; a worker that cannot read the scene's mesh, or has no memory for the image, is named
once; a worker killed mid-render
ends the job within KILL_BOUND seconds with a message naming its rank, and the old output stays
intact. Runs as root with Open MPI's allow-run-as-root setting, every rank unpinned
(--bind-to none) so that --threads is not capped at one core.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

KILL_BOUND = 30.0  # seconds from the kill to the job's exit
RANKS = 3


def mpirun(ranks=RANKS):
    return ["mpirun", "-q", "--bind-to", "none", "--oversubscribe", "-np", str(ranks)]


def env():
    e = dict(os.environ)
    e["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    e["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    # Shared-memory messages without cross-memory attach (process_vm_readv), which a container
    # without ptrace rights refuses: the test checks rt, not the container.
    e.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    return e


def run(args, cwd=None, timeout=300):
    return subprocess.run(args, cwd=cwd, env=env(), capture_output=True, text=True, timeout=timeout)


failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)
    else:
        print("ok:", message)


def rt_lines(stderr):
    return [line for line in stderr.splitlines() if line.startswith("rt:")]


def same_bytes(rt, source, tmp):
    scenes = os.path.join(source, "scenes")
    cases = [
        ("whitted-png", [os.path.join(scenes, "whitted.json"), "--width", "160", "--height", "120"], ".png"),
        ("whitted-exr-aov", [os.path.join(scenes, "whitted.json"), "--width", "96", "--height", "64",
                             "--aov", "z,n,albedo,id"], ".exr"),
        ("shapes-spp", [os.path.join(scenes, "shapes.json"), "--width", "96", "--height", "64",
                        "--spp", "4"], ".png"),
        ("whitted-adaptive", [os.path.join(scenes, "whitted.json"), "--width", "96", "--height", "64",
                              "--aa", "adaptive"], ".exr"),
        ("whitted-crop", [os.path.join(scenes, "whitted.json"), "--width", "96", "--height", "64",
                          "--crop", "10,7,70,50"], ".png"),
        ("whitted-naive", [os.path.join(scenes, "whitted.json"), "--width", "48", "--height", "32",
                           "--backend", "naive"], ".exr"),
        ("box-textured", [os.path.join(scenes, "models", "box-textured", "BoxTextured.glb"),
                          "--width", "96", "--height", "64"], ".png"),
    ]
    for name, args, ext in cases:
        alone, shared = os.path.join(tmp, name + "-1" + ext), os.path.join(tmp, name + "-3" + ext)
        a = run([rt, "render", *args, "--quiet", "-o", alone])
        b = run(mpirun() + [rt, "render", *args, "--quiet", "--threads", "1", "-o", shared])
        ok = a.returncode == 0 and b.returncode == 0 and os.path.exists(shared)
        if ok:
            with open(alone, "rb") as f1, open(shared, "rb") as f2:
                ok = f1.read() == f2.read()
        check(ok, f"{name}: mpirun -np {RANKS} writes the bytes rt render writes "
                  f"(exit {a.returncode}/{b.returncode}{', ' + b.stderr.strip() if b.stderr else ''})")


def stats(rt, source, tmp):
    out = os.path.join(tmp, "stats.png")
    stats_file = os.path.join(tmp, "stats.json")
    r = run(mpirun() + [rt, "render", os.path.join(source, "scenes", "whitted.json"), "--width", "64",
                        "--height", "48", "-o", out, "--stats", stats_file])
    check(r.returncode == 0, "--stats under mpirun exits 0")
    with open(stats_file) as f:
        s = json.load(f)
    ranks = s.get("ranks", [])
    check(len(ranks) == RANKS and [x["rank"] for x in ranks] == list(range(RANKS)),
          "--stats lists every rank")
    check(sum(x["tiles"] for x in ranks) == 4 * 3, "the ranks' tiles add up to the image's 12")
    check(sum(x["rays"] for x in ranks) == s["rays"]["total"], "the ranks' rays add up to the total")
    check(" ranks: tiles " in r.stdout and r.stdout.count("\n") == 1, "one stats line, from rank 0")
    # the naive backend's ray-primitive tests: every rank's, added up
    naive = [os.path.join(source, "scenes", "whitted.json"), "--width", "48", "--height", "32",
             "--backend", "naive", "-o", out]
    counts = []
    for command in ([rt, "render", *naive], mpirun() + [rt, "render", *naive]):
        line = run(command).stdout
        counts.append(line.split(" ray-primitive tests")[0].rsplit("| ", 1)[-1] if "ray-primitive" in line else "")
    check(counts[0] != "" and counts[0] == counts[1],
          f"the ray-primitive tests under mpirun add up to one process's ({counts})")


def bad_input(rt, tmp):
    out = os.path.join(tmp, "bad.png")
    r = run(mpirun() + [rt, "render", os.path.join(tmp, "missing.json"), "-o", out])
    check(r.returncode == 2 and len(rt_lines(r.stderr)) == 1 and not os.path.exists(out),
          f"a missing scene: exit 2 and one message (exit {r.returncode}, {rt_lines(r.stderr)})")
    r = run(mpirun() + [rt, "render", "--no-such-option", "x.json"])
    check(r.returncode == 2 and r.stderr.count("rt:") == 1,
          f"a bad option: exit 2 and one message (exit {r.returncode}: {r.stderr.strip()!r})")


def worker_failure(rt, source, tmp):
    # rank 2 starts in a folder without the scene's mesh file: its load alone fails
    for rank in range(RANKS):
        folder = os.path.join(tmp, f"r{rank}")
        os.makedirs(folder)
        shutil.copy(os.path.join(source, "scenes", "whitted.json"), folder)
        if rank != 2:
            shutil.copy(os.path.join(source, "scenes", "icosahedron.obj"), folder)
    out = os.path.join(tmp, "worker.png")
    script = f'cd {tmp}/r$OMPI_COMM_WORLD_RANK && exec "$0" render whitted.json --width 32 --height 24 -o {out}'
    r = run(mpirun() + ["sh", "-c", script, rt])
    lines = rt_lines(r.stderr)
    check(r.returncode == 2 and len(lines) == 1 and lines[0].startswith("rt: rank 2: ")
          and not os.path.exists(out),
          f"a worker that cannot read the mesh: exit 2, named once (exit {r.returncode}, {lines})")


def worker_out_of_memory(rt, source, tmp):
    # rank 2 alone under an address-space limit its framebuffer does not fit in
    out = os.path.join(tmp, "memory.png")
    script = ('if [ "$OMPI_COMM_WORLD_RANK" = 2 ]; then ulimit -v 1000000; fi; exec "$0" render '
              f'{source}/scenes/whitted.json --width 10000 --height 10000 --eye-light -o {out}')
    r = run(mpirun() + ["sh", "-c", script, rt])
    lines = rt_lines(r.stderr)
    check(r.returncode != 0 and len(lines) == 1 and lines[0].startswith("rt: rank 2: ")
          and "framebuffer" in lines[0] and not os.path.exists(out),
          f"a worker without the memory for the image: named once (exit {r.returncode}, {lines})")


def killed_worker(rt, source, tmp):
    out = os.path.join(tmp, "kept.png")
    with open(out, "wb") as f:
        f.write(b"the old image")
    args = mpirun() + [rt, "render", os.path.join(source, "scenes", "whitted.json"), "--width", "1920",
                       "--height", "1080", "--spp", "64", "--threads", "1", "--quiet", "-o", out]
    job = subprocess.Popen(args, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    victim = None
    deadline = time.monotonic() + 60
    while victim is None and time.monotonic() < deadline and job.poll() is None:
        time.sleep(0.2)
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                with open(f"/proc/{pid}/environ", "rb") as f:
                    environ = f.read().split(b"\0")
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    cmdline = f.read().split(b"\0")
            except OSError:
                continue
            if (b"OMPI_COMM_WORLD_RANK=1" in environ and cmdline and cmdline[0] == rt.encode()
                    and os.path.exists(f"/proc/{pid}/fd")):
                # past loading: its BVH is built once it has sent its status; wait a moment more
                victim = int(pid)
                break
    if victim is None:
        job.kill()
        check(False, "found rank 1 to kill")
        return
    time.sleep(3.0)  # past loading and the settlement (whitted.json loads in about 0.1 s): rendering
    os.kill(victim, signal.SIGKILL)
    killed = time.monotonic()
    try:
        _, stderr = job.communicate(timeout=KILL_BOUND + 10)
    except subprocess.TimeoutExpired:
        job.kill()
        check(False, f"the job ends after rank 1 is killed (still running after {KILL_BOUND + 10} s)")
        return
    took = time.monotonic() - killed
    check(job.returncode != 0 and took <= KILL_BOUND,
          f"killing rank 1 ends the job, non-zero (exit {job.returncode}), in {took:.2f} s <= {KILL_BOUND} s")
    check("rt: rank 1 " in stderr, f"the message names rank 1 ({rt_lines(stderr)})")
    with open(out, "rb") as f:
        check(f.read() == b"the old image", "the old output is intact")
    check(not [n for n in os.listdir(tmp) if n.startswith(".kept.png.tmp")], "no temporary file is left")


def main():
    rt, source = os.path.abspath(sys.argv[1]), sys.argv[2]
    if shutil.which("mpirun") is None:
        print("mpirun is not installed: skipped")
        return 77
    with tempfile.TemporaryDirectory(prefix="rt_mpi_test_") as tmp:
        same_bytes(rt, source, tmp)
        stats(rt, source, tmp)
        bad_input(rt, tmp)
        worker_failure(rt, source, tmp)
        worker_out_of_memory(rt, source, tmp)
        killed_worker(rt, source, tmp)
    print(f"{len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
