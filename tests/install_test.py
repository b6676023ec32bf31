"""Installs rt into a scratch prefix, moves the prefix, and renders a textured glTF with the moved
copy: the image module must be found relative to the binary, with no build path in either file.

usage: install_test.py CMAKE BUILD_DIR

The texture is a WebP (EXT_texture_webp), a format the renderer does not decode itself, so that
only the module in PREFIX/lib/rt/ can decode it: the quad's unlit colour is the texel's, and with
the module removed the same render fails naming the paths it tried.
"""
import base64
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

TEXEL = (200, 100, 50)  # sRGB bytes of the 2 × 2 texture
# That texture as a lossless WebP, as Pillow 9.4 encodes it:
# Image.new("RGB", (2, 2), (200, 100, 50)).save(f, "WEBP", lossless=True)
WEBP = bytes.fromhex("524946461e000000574542505650384c110000002f014000000750b22257a6ff8188e87f0000")


def textured_quad(image):
    """A glTF quad facing +z with an unlit base colour texture, as a dict."""
    positions = struct.pack("<12f", -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0)
    uvs = struct.pack("<8f", 0, 1, 1, 1, 1, 0, 0, 0)
    indices = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
    data = positions + uvs + indices + image  # tinygltf reads no data URI of a WebP
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_unlit", "EXT_texture_webp"],
        "extensionsRequired": ["EXT_texture_webp"],
        "buffers": [{"byteLength": len(data), "uri": uri}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 12},
                        {"buffer": 0, "byteOffset": 92, "byteLength": len(image)}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "images": [{"bufferView": 3, "mimeType": "image/webp"}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "textures": [{"sampler": 0, "extensions": {"EXT_texture_webp": {"source": 0}}}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
                       "extensions": {"KHR_materials_unlit": {}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "indices": 2, "material": 0}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }


def png_pixel(path, x, y):
    """The RGB bytes of pixel (x, y) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and colour in (2, 6) and interlace == 0, header
    channels = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * channels
    rows, previous = [], bytearray(stride)
    for r in range(height):
        kind, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = previous[i], previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        previous = line
    return tuple(rows[y][x * channels:x * channels + 3])


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    cmake, build = sys.argv[1], os.path.abspath(sys.argv[2])
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        first, moved = os.path.join(tmp, "first"), os.path.join(tmp, "moved", "prefix")
        subprocess.run([cmake, "--install", build, "--prefix", first], check=True,
                       stdout=subprocess.DEVNULL)
        installed = sorted(os.path.relpath(os.path.join(d, f), first)
                           for d, _, files in os.walk(first) for f in files)
        print("installed:", installed)
        # the MPI module where Open MPI was found at configure time
        expected = ["bin/rt", "lib/rt/librt_oiio.so"]
        if os.path.exists(os.path.join(build, "lib", "rt", "librt_mpi.so")):
            expected = ["bin/rt", "lib/rt/librt_mpi.so", "lib/rt/librt_oiio.so"]
        if installed != expected:
            failures.append(f"expected {expected}, got {installed}")
        os.makedirs(os.path.dirname(moved))
        shutil.move(first, moved)
        # No path into the build tree's lib/ in either file. Debug information (sanitizer and
        # RelWithDebInfo builds) names the build's unity sources, which is not a lookup path.
        for name in expected:
            path = os.path.join(moved, name)
            stripped = os.path.join(tmp, "stripped")
            if shutil.which("objcopy"):
                subprocess.run(["objcopy", "--strip-debug", path, stripped], check=True)
                path = stripped
            with open(path, "rb") as f:
                if (build + "/lib").encode() in f.read():
                    failures.append(f"{name} holds the build tree's {build}/lib")
        scene = os.path.join(tmp, "quad.gltf")
        with open(scene, "w") as f:
            json.dump(textured_quad(WEBP), f)
        rt = os.path.join(moved, "bin", "rt")
        # Through a symbolic link elsewhere, as from a folder on PATH: the real path counts.
        link = os.path.join(tmp, "rt-link")
        os.symlink(rt, link)
        for binary in (rt, link):
            out = os.path.join(tmp, "quad.png")
            r = subprocess.run([binary, "render", scene, "-q", "--width", "9", "--height", "9",
                                "-o", out], capture_output=True, text=True, cwd=tmp)
            if r.returncode != 0:
                failures.append(f"{binary}: exit {r.returncode}: {r.stderr}")
                continue
            centre = png_pixel(out, 4, 4)
            print(binary, "centre pixel", centre)
            if any(abs(a - b) > 1 for a, b in zip(centre, TEXEL)):
                failures.append(f"{binary}: centre pixel {centre}, expected the texel {TEXEL}")
            os.remove(out)
        # Without the module the texture cannot be decoded: the render fails, naming the path.
        os.remove(os.path.join(moved, "lib", "rt", "librt_oiio.so"))
        out = os.path.join(tmp, "none.png")
        r = subprocess.run([rt, "render", scene, "-q", "-o", out], capture_output=True, text=True)
        expected_path = os.path.join(moved, "lib", "rt", "librt_oiio.so")
        print("without the module: exit", r.returncode, r.stderr.strip())
        if (r.returncode != 2 or expected_path not in r.stderr or build in r.stderr
                or os.path.exists(out)):
            failures.append(f"without the module: exit {r.returncode}, {r.stderr!r}; expected 2, "
                            f"naming {expected_path} and no build path, and no image")
    for f in failures:
        print("FAILED:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
