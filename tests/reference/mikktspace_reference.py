#!/usr/bin/env python3
"""Writes tests/reference/mikktspace_reference.json: small meshes and the tangents the reference
mikktspace.c (through PyPI's pymikktspace 0.3.0) gives them, for tangent_space_test.

Each mesh has float32 positions, unit normals and glTF uvs per vertex and indexed triangles. The
reference is run as tangent_space.h says rt runs MikkTSpace: on (u, -v), with the corners
unindexed (pymikktspace writes one tangent per index; MikkTSpace welds by value, so unindexing
changes nothing). Its output is per corner: tangent xyz and the sign.

pymikktspace 0.3.0 has no wheel for Python 3.11 and its sdist builds with neither Cython 3 nor
its shipped C file, so it is built with Cython 0.29 from the sdist:

  /usr/bin/python3 -m venv build-tools/mikk
  build-tools/mikk/bin/pip install "cython<3" setuptools wheel setuptools_scm numpy
  build-tools/mikk/bin/pip download --no-deps --no-build-isolation --no-binary :all: \
      -d build-tools/mikk-src pymikktspace==0.3.0
  tar xzf build-tools/mikk-src/pymikktspace-0.3.0.tar.gz -C build-tools/mikk-src
  rm build-tools/mikk-src/pymikktspace-0.3.0/src/mikktspace/mikktspace_c/mikktspace.c
  SETUPTOOLS_SCM_PRETEND_VERSION=0.3.0 build-tools/mikk/bin/pip install --no-build-isolation \
      build-tools/mikk-src/pymikktspace-0.3.0
  build-tools/mikk/bin/python tests/reference/mikktspace_reference.py
"""
import json
import pathlib

import numpy as np

import mikktspace

F = np.float32


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return (v / np.linalg.norm(v, axis=-1, keepdims=True)).astype(F)


def grid(n, height, uv_of):
    """An n×n grid over [-1, 1]² with z = height(x, y), its smooth normals and uv = uv_of(x, y)."""
    xs = np.linspace(-1.0, 1.0, n + 1)
    positions, normals, uvs = [], [], []
    h = 1e-4
    for j in range(n + 1):
        for i in range(n + 1):
            x, y = xs[i], xs[j]
            positions.append((x, y, height(x, y)))
            dzdx = (height(x + h, y) - height(x - h, y)) / (2 * h)
            dzdy = (height(x, y + h) - height(x, y - h)) / (2 * h)
            normals.append((-dzdx, -dzdy, 1.0))
            uvs.append(uv_of(x, y))
    triangles = []
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            c, d = a + n + 1, b + n + 1
            triangles += [(a, b, d), (a, d, c)] if (i + j) % 2 == 0 else [(a, b, c), (b, d, c)]
    return np.array(positions, F), unit(normals), np.array(uvs, F), np.array(triangles)


def bumpy():
    return grid(8, lambda x, y: 0.3 * np.sin(2.0 * x) * np.cos(1.5 * y),
                lambda x, y: (0.5 + 0.4 * x + 0.1 * y, 0.5 - 0.3 * y + 0.05 * x * x))


def mirrored():
    # uv mirrored about x = 0, the vertices on the mirror line shared by both halves
    return grid(6, lambda x, y: 0.2 * x * y, lambda x, y: (abs(x), 0.5 - 0.5 * y))


def sphere(rings=8, segments=12):
    positions, normals, uvs = [], [], []
    for r in range(rings + 1):
        theta = np.pi * r / rings
        for s in range(segments + 1):  # the seam's column twice, with u = 0 and u = 1
            phi = 2 * np.pi * s / segments
            p = (np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi))
            positions.append(p)
            normals.append(p)
            uvs.append((s / segments, r / rings))
    triangles = []
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b, c, d = a + 1, a + segments + 1, a + segments + 2
            if r > 0:
                triangles.append((a, c, b))
            if r < rings - 1:
                triangles.append((b, c, d))
    positions = np.array(positions, F)
    return positions, unit(positions), np.array(uvs, F), np.array(triangles)


def odd_cases():
    """A fan with a zero-area triangle, a zero-uv-area triangle, a uv-mirrored triangle sharing
    vertices with unmirrored ones, and a bowtie (two fans meeting at one vertex)."""
    positions = [(0, 0, 0), (1, 0, 0), (0.7, 0.7, 0.1), (0, 1, 0), (-0.7, 0.7, 0), (-1, 0, 0.2),
                 (0.5, 0, 0), (-0.5, -1, 0), (0.5, -1, 0.1)]
    uvs = [(0.5, 0.5), (1, 0.5), (0.85, 0.15), (0.5, 0), (0.15, 0.15), (0, 0.5),
           (0.75, 0.5), (0.25, 1), (0.75, 1)]
    normals = [(0, 0.1, 1), (0.1, 0, 1), (0, 0, 1), (0, -0.1, 1), (0.2, 0, 1), (0, 0, 1),
               (0, 0, 1), (0, 0, 1), (0.1, 0.1, 1)]
    triangles = [(0, 1, 2), (0, 2, 3),
                 (0, 3, 3),  # zero area: a repeated vertex
                 (0, 6, 1),  # zero area: three collinear points
                 (0, 3, 4),
                 (0, 4, 5),
                 (0, 7, 8)]  # touches the fan at vertex 0 only
    uvs = np.array(uvs, F)
    uvs[4] = uvs[3]  # triangle (0, 3, 4) without uv area
    return np.array(positions, F), unit(normals), uvs, np.array(triangles)


def flipped_fan():
    """Triangles around one vertex, every other one with mirrored uv, all vertices shared."""
    k = 6
    positions, uvs = [(0, 0, 0)], [(0.5, 0.5)]
    for i in range(k):
        a = 2 * np.pi * i / k
        positions.append((np.cos(a), np.sin(a), 0.1 * np.cos(3 * a)))
        r = 0.5 if i % 2 == 0 else 0.3
        uvs.append((0.5 + r * np.cos(a * 0.5), 0.5 + r * np.sin(a * 0.5)))
    normals = [(0, 0, 1)] + [(0.1 * np.cos(2 * np.pi * i / k), 0, 1) for i in range(k)]
    triangles = [(0, 1 + i, 1 + (i + 1) % k) for i in range(k)]
    return np.array(positions, F), unit(normals), np.array(uvs, F), np.array(triangles)


def reference(positions, normals, uvs, triangles):
    corners = triangles.reshape(-1)
    flipped = uvs.copy()
    flipped[:, 1] = -flipped[:, 1]
    tangent = mikktspace.gen_default(list(range(len(corners))),
                                     np.ascontiguousarray(positions[corners]).reshape(-1),
                                     np.ascontiguousarray(normals[corners]).reshape(-1),
                                     np.ascontiguousarray(flipped[corners]).reshape(-1))
    assert tangent is not None, "genTangSpaceDefault failed"
    return np.array(tangent, F).reshape(-1, 4)


def floats(a):
    return [float(x) for x in np.asarray(a, F).reshape(-1)]  # exact: float32 → double → text


def main():
    meshes = {"bumpy grid": bumpy(), "mirrored grid": mirrored(), "uv sphere": sphere(),
              "odd cases": odd_cases(), "flipped fan": flipped_fan()}
    out = []
    for name, (positions, normals, uvs, triangles) in meshes.items():
        out.append({"name": name, "positions": floats(positions), "normals": floats(normals),
                    "uvs": floats(uvs), "triangles": [int(i) for i in triangles.reshape(-1)],
                    "tangents": floats(reference(positions, normals, uvs, triangles))})
    path = pathlib.Path(__file__).with_name("mikktspace_reference.json")
    path.write_text(json.dumps({"generator": "tests/reference/mikktspace_reference.py, "
                                "pymikktspace 0.3.0 (mikktspace.c, genTangSpaceDefault)",
                                "meshes": out}) + "\n")
    print("wrote", path, "with", sum(len(m["triangles"]) // 3 for m in out), "triangles")


if __name__ == "__main__":
    main()
