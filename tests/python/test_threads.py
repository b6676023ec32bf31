"""Renders off the GIL: two scenes from two Python threads at once, each on its own TBB arena;
the same bits on any thread count; Ctrl-C during a render raises KeyboardInterrupt quickly and
leaves the scene as it was."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np

import rt
from conftest import ROOT

W, H = 160, 120


def bits(image):
    return image.view(np.uint32)


def test_thread_counts_give_the_same_bits():
    scene = rt.load("scenes/whitted.json")
    one = rt.render(scene, width=W, height=H, spp=2, threads=1)
    for threads in (2, 3, 7):
        assert np.array_equal(bits(rt.render(scene, width=W, height=H, spp=2, threads=threads).image),
                              bits(one.image)), threads
    assert one.stats["threads"] == 1


def test_two_scenes_render_from_two_python_threads_at_once():
    scenes = [rt.load("scenes/whitted.json"), rt.load("scenes/shapes.json")]
    alone = [rt.render(s, width=W, height=H, spp=4, threads=1).image for s in scenes]
    results = [None, None]
    inside = [0]
    overlap = threading.Event()
    lock = threading.Lock()

    def work(i):
        for _ in range(3):
            with lock:
                inside[0] += 1
                if inside[0] == 2:
                    overlap.set()
            results[i] = rt.render(scenes[i], width=W, height=H, spp=4, threads=1)
            with lock:
                inside[0] -= 1

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert overlap.is_set(), "the two renders never ran at the same time"
    for i in range(2):
        assert np.array_equal(bits(results[i].image), bits(alone[i])), i
        assert results[i].stats["threads"] == 1


def test_the_gil_is_released_while_rendering():
    scene = rt.load("scenes/whitted.json")
    ticks = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    rt.render(scene, width=640, height=480, spp=4, threads=1)
    elapsed = time.perf_counter() - start
    done.set()
    counter.join()
    # Held for the whole render, the GIL would let the counter run at most a few times.
    assert ticks[0] > 0.1 * elapsed / 0.001, (ticks[0], elapsed)


INTERRUPTED = textwrap.dedent("""
    import sys, time
    import rt
    scene = rt.load("scenes/whitted.json")
    before = scene.image, scene.render_settings, scene.lights, scene.materials
    print("rendering", flush=True)
    start = time.perf_counter()
    try:
        rt.render(scene, width=1920, height=1080, spp=64, exposure=3, threads=1)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", time.perf_counter() - start, flush=True)
    assert (scene.image, scene.render_settings, scene.lights, scene.materials) == before
    again = rt.render(scene, width=32, height=24)
    print("restored", again.image.any(), flush=True)
""")


def test_ctrl_c_raises_keyboard_interrupt_within_a_tile():
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "rendering"
    time.sleep(1.0)  # into the render: 1920x1080 at 64 spp takes minutes on one thread
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline().split()
    reaction = time.perf_counter() - sent
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert line[0] == "interrupted", (line, err)
    # A 16x16 tile at 64 spp takes about 10 ms here; the bound leaves room for a loaded machine.
    assert reaction < 2.0, reaction
    assert out.split() == ["restored", "True"]
