#!/usr/bin/python3
"""Fits POV-Ray's light fading, k * 2 / (1 + (d / fade_distance)^fade_power), to rt's
f_att(d) = min(1, 1 / (a + b d + c d^2)) for the attenuated light of scenes/whitted.json, by least
squares in absolute attenuation over the distances that light meets in the image: one floor point
per pixel (the camera ray's hit on y = -1) and 2,000 random points on each object's surface (each
weighted 20 times). Prints the fitted k, fade_distance, fade_power and the relative error at a few
distances; the numbers are written by hand into bench/peers/whitted.pov."""
import numpy as np
from scipy.optimize import minimize

W, H, FOV_Y = 640, 480, 40.0
EYE, TARGET = np.array([0.0, 1.2, 7.0]), np.array([0.0, 0.1, 0.0])
LIGHT, ABC = np.array([-5.0, 4.0, 3.0]), (1.0, 0.04, 0.008)
OBJECTS = [((1.1, 0.35, -1.6), 1.35), ((-0.7, 0.0, 1.2), 1.0), ((-2.7, -0.4, -1.0), 0.6),
           ((2.3, -0.35, 0.9), 0.65)]  # the icosahedron by its circumscribed sphere


def floor_distances():
    f = (TARGET - EYE) / np.linalg.norm(TARGET - EYE)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    hh = np.tan(np.radians(FOV_Y / 2))
    sx = 2 * (np.arange(W) + 0.5) / W - 1
    sy = 1 - 2 * (np.arange(H) + 0.5) / H
    SX, SY = np.meshgrid(sx, sy)
    d = f + SX[..., None] * hh * W / H * r + SY[..., None] * hh * u
    t = (-1.0 - EYE[1]) / d[..., 1]
    hit = EYE + t[..., None] * d
    return np.linalg.norm(hit[t > 0] - LIGHT, axis=-1)


def object_distances():
    rng = np.random.default_rng(0)
    out = []
    for centre, radius in OBJECTS:
        v = rng.normal(size=(2000, 3))
        v /= np.linalg.norm(v, axis=1)[:, None]
        out.append(np.linalg.norm(np.array(centre) + radius * v - LIGHT, axis=1))
    return np.concatenate(out)


def rt_att(d):
    a, b, c = ABC
    return np.minimum(1.0, 1.0 / (a + b * d + c * d * d))


def pov_att(p, d):
    k, fade_distance, fade_power = p
    return k * 2.0 / (1.0 + (d / fade_distance) ** fade_power)


def main():
    d = np.concatenate([floor_distances(), np.repeat(object_distances(), 20)])
    for free_k in (True, False):
        def loss(p):
            q = p if free_k else (1.0, p[1], p[2])
            return np.mean((pov_att(q, d) - rt_att(d)) ** 2)
        res = minimize(loss, [1.0, 8.0, 2.0], method="Nelder-Mead",
                       options=dict(xatol=1e-7, fatol=1e-14, maxiter=10000))
        p = res.x if free_k else np.array([1.0, res.x[1], res.x[2]])
        print(f"{'free k' if free_k else 'k = 1 '}: k {p[0]:.4f}  fade_distance {p[1]:.3f}  "
              f"fade_power {p[2]:.3f}  rms abs error {np.sqrt(res.fun):.5f}")
        for x in (3, 5, 8, 10, 15, 20, 40, 100):
            print(f"   d = {x:3d}: rt {rt_att(x):.4f}  POV-Ray {pov_att(p, x):.4f}  "
                  f"relative {pov_att(p, x) / rt_att(x) - 1:+.3f}")


if __name__ == "__main__":
    main()
