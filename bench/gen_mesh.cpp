// rt_gen_mesh: writes the million-triangle test mesh of the loading and viewer benchmarks.
//
// A closed mesh of about a million triangles for the loading benchmark (load_bench) and
// the Embree viewer comparison (peers/viewer_peer.py), in three files:
//
//   OUT_DIR/<name>.glb   binary glTF 2.0: one buffer (positions, then uint32 indices), one mesh of
//   one
//                        indexed TRIANGLES primitive, one node, one scene; accessors with min/max
//   OUT_DIR/<name>.obj   the same vertices (v, printed to round-trip float exactly) and faces (f)
//   OUT_DIR/<name>.json  an rt scene rendering the OBJ: 640x480, the camera below, one point light
//
//   rt_gen_mesh OUT_DIR [--triangles N] [--name NAME]      (defaults: 1000000, mesh1m)
//
// The surface: a cube-sphere. Each face of the cube [-1,1]^3 is a k×k grid (k = round(sqrt(N/12)),
// 12k² triangles: 1,002,252 for N = 1e6); each lattice point is mapped to the sphere with the
// equal-angle map (tan(πx/4) per coordinate, then normalised) and its radius displaced by a smooth
// function within ±7%. Lattice points on cube edges are shared between faces, so the mesh is closed
// (checked: every edge in exactly two triangles, opposite directions). Each quad is split along its
// shorter diagonal; triangles wind counter-clockwise seen from outside.
//
// The camera, shared with viewer_peer.py (which passes it to Embree's viewer):
//   from (1, 0.8, 3.2), to (0, 0, 0), up (0, 1, 0), vertical field of view 30°.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "bench_cli.h"

namespace {

namespace fs = std::filesystem;

using Vec3 = std::array<double, 3>;

struct Mesh {
  std::vector<float> positions;     // x, y, z per vertex
  std::vector<uint32_t> triangles;  // three indices per triangle
  size_t vertexCount() const { return positions.size() / 3; }
  size_t triangleCount() const { return triangles.size() / 3; }
};

double radiusAt(const Vec3& d) {
  return 1.0 +
         0.045 * std::sin(6.0 * d[0] + 0.4) * std::sin(5.0 * d[1] + 1.7) *
             std::sin(7.0 * d[2] + 2.9) +
         0.025 * std::sin(9.0 * d[0] - 11.0 * d[1] + 8.0 * d[2] + 0.3);
}

Mesh cubeSphere(long k) {
  const double pi = 3.14159265358979323846;
  Mesh mesh;
  const uint64_t side = uint64_t(k) + 1;
  std::unordered_map<uint64_t, uint32_t> index;  // lattice point (a, b, c) in [0, k]^3 → vertex
  index.reserve(size_t(6 * k * k + 2));
  mesh.positions.reserve(size_t(3 * (6 * k * k + 2)));
  mesh.triangles.reserve(size_t(36 * k * k));
  const auto vertex = [&](const std::array<long, 3>& lattice) {
    const uint64_t key =
        (uint64_t(lattice[0]) * side + uint64_t(lattice[1])) * side + uint64_t(lattice[2]);
    const auto [it, inserted] = index.try_emplace(key, uint32_t(mesh.vertexCount()));
    if (inserted) {
      Vec3 p;
      for (int c = 0; c < 3; ++c)
        p[c] = std::tan(0.25 * pi * (2.0 * double(lattice[c]) / double(k) - 1.0));
      const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      const Vec3 d{p[0] / len, p[1] / len, p[2] / len};
      const double r = radiusAt(d);
      for (int c = 0; c < 3; ++c) mesh.positions.push_back(float(r * d[c]));
    }
    return it->second;
  };
  const auto distance2 = [&](uint32_t a, uint32_t b) {
    double s = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double d = double(mesh.positions[3 * a + c]) - double(mesh.positions[3 * b + c]);
      s += d * d;
    }
    return s;
  };
  // Each face: its normal axis and side, and tangent axes u, v with u × v along the outward normal.
  struct Face {
    int axis, u, v;
    bool high;
  };
  const Face faces[6] = {{0, 1, 2, true},  {0, 2, 1, false}, {1, 2, 0, true},
                         {1, 0, 2, false}, {2, 0, 1, true},  {2, 1, 0, false}};
  for (const Face& f : faces) {
    const auto at = [&](long i, long j) {
      std::array<long, 3> lattice{};
      lattice[size_t(f.axis)] = f.high ? k : 0;
      lattice[size_t(f.u)] = i;
      lattice[size_t(f.v)] = j;
      return vertex(lattice);
    };
    for (long j = 0; j < k; ++j) {
      for (long i = 0; i < k; ++i) {
        const uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
        if (distance2(a, c) <= distance2(b, d)) {
          mesh.triangles.insert(mesh.triangles.end(), {a, b, c, a, c, d});
        } else {
          mesh.triangles.insert(mesh.triangles.end(), {a, b, d, b, c, d});
        }
      }
    }
  }
  return mesh;
}

// Every directed edge once, and its reverse present: a closed, consistently wound 2-manifold.
void checkClosed(const Mesh& mesh) {
  std::unordered_map<uint64_t, uint32_t> directed;
  directed.reserve(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (int e = 0; e < 3; ++e) {
      const uint64_t a = mesh.triangles[3 * t + size_t(e)],
                     b = mesh.triangles[3 * t + size_t((e + 1) % 3)];
      if (a == b) throw std::logic_error("degenerate triangle");
      if (!directed.emplace((a << 32) | b, 1).second)
        throw std::logic_error("an edge is used twice in one direction");
    }
  }
  for (const auto& [key, unused] : directed)
    if (!directed.count((key << 32) | (key >> 32)))
      throw std::logic_error("the mesh has a boundary edge");
}

void writeFile(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

void appendU32(std::string& s, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // little-endian on every machine this runs on (x86-64)
  s.append(b, 4);
}

std::string glb(const Mesh& mesh, const std::string& name) {
  const size_t v = mesh.vertexCount(), t = mesh.triangleCount();
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < v; ++i)
    for (int c = 0; c < 3; ++c)
      lo[c] = std::min(lo[c], mesh.positions[3 * i + c]),
      hi[c] = std::max(hi[c], mesh.positions[3 * i + c]);
  const size_t positionBytes = 12 * v, indexBytes = 12 * t;
  std::string json =
      "{\"asset\":{\"version\":\"2.0\",\"generator\":\"rt bench/gen_mesh.cpp\"},\"scene\":0,"
      "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"name\":\"" +
      name +
      "\"}],"
      "\"meshes\":[{\"name\":\"" +
      name +
      "\",\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":4}]}],"
      "\"buffers\":[{\"byteLength\":" +
      std::to_string(positionBytes + indexBytes) +
      "}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" +
      std::to_string(positionBytes) +
      ",\"byteStride\":12,\"target\":34962},{\"buffer\":0,\"byteOffset\":" +
      std::to_string(positionBytes) + ",\"byteLength\":" + std::to_string(indexBytes) +
      ",\"target\":34963}],"
      "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" +
      std::to_string(v) + ",\"type\":\"VEC3\",\"min\":[" + number(lo[0]) + "," + number(lo[1]) +
      "," + number(lo[2]) + "],\"max\":[" + number(hi[0]) + "," + number(hi[1]) + "," +
      number(hi[2]) +
      "]},"
      "{\"bufferView\":1,\"componentType\":5125,\"count\":" +
      std::to_string(3 * t) + ",\"type\":\"SCALAR\",\"min\":[0],\"max\":[" + std::to_string(v - 1) +
      "]}]}";
  while (json.size() % 4 != 0) json += ' ';
  const size_t binBytes = positionBytes + indexBytes;  // both multiples of 4
  std::string out;
  out.reserve(12 + 8 + json.size() + 8 + binBytes);
  appendU32(out, 0x46546C67u);  // "glTF"
  appendU32(out, 2);
  appendU32(out, uint32_t(12 + 8 + json.size() + 8 + binBytes));
  appendU32(out, uint32_t(json.size()));
  appendU32(out, 0x4E4F534Au);  // "JSON"
  out += json;
  appendU32(out, uint32_t(binBytes));
  appendU32(out, 0x004E4942u);  // "BIN\0"
  out.append(reinterpret_cast<const char*>(mesh.positions.data()), positionBytes);
  out.append(reinterpret_cast<const char*>(mesh.triangles.data()), indexBytes);
  return out;
}

std::string obj(const Mesh& mesh) {
  std::string out;
  out.reserve(mesh.vertexCount() * 40 + mesh.triangleCount() * 24);
  out += "# rt bench/gen_mesh.cpp: " + std::to_string(mesh.vertexCount()) + " vertices, " +
         std::to_string(mesh.triangleCount()) + " triangles\n";
  char line[128];
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    const int n =
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", double(mesh.positions[3 * i]),
                      double(mesh.positions[3 * i + 1]), double(mesh.positions[3 * i + 2]));
    out.append(line, size_t(n));
  }
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const int n = std::snprintf(line, sizeof line, "f %u %u %u\n", mesh.triangles[3 * t] + 1,
                                mesh.triangles[3 * t + 1] + 1, mesh.triangles[3 * t + 2] + 1);
    out.append(line, size_t(n));
  }
  return out;
}

std::string scene(const std::string& objName) {
  return "{\n"
         "  \"image\": {\"width\": 640, \"height\": 480},\n"
         "  \"camera\": {\"from\": [1, 0.8, 3.2], \"to\": [0, 0, 0], \"up\": [0, 1, 0], \"fov_y\": "
         "30},\n"
         "  \"materials\": {\"default\": {\"diffuse\": [1, 1, 1]}},\n"
         "  \"lights\": [{\"type\": \"point\", \"position\": [4, 6, 8]}],\n"
         "  \"objects\": [{\"type\": \"mesh\", \"file\": \"" +
         objName +
         "\"}]\n"
         "}\n";
}

struct Options {
  std::string outDir;
  std::string name = "mesh1m";
  double triangles = 1e6;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  bench::CommandLine cli(
      "rt_gen_mesh",
      "Writes a closed cube-sphere test mesh of about N triangles as OUT_DIR/NAME.glb, NAME.obj "
      "and NAME.json (an rt scene rendering the OBJ).");
  cli.app().add_option("OUT_DIR", o.outDir, "Where the three files go")->required();
  cli.number("--triangles", o.triangles, 12, 1e8, "--triangles wants a count from 12 to 1e8",
             "About how many triangles (12k², k = round(sqrt(N/12)))");
  cli.checked("--name", "The files' stem", "NAME", o.name, "--name wants a plain file stem",
              [&o](const std::string& v) {
                if (v.empty() || v.find_first_of("/\\\"") != std::string::npos) return false;
                o.name = v;
                return true;
              });
  cli.parse(argc, argv);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    const long k = std::max(1L, std::lround(std::sqrt(opt.triangles / 12.0)));
    const Mesh mesh = cubeSphere(k);
    if (mesh.vertexCount() != size_t(6 * k * k + 2) || mesh.triangleCount() != size_t(12 * k * k))
      throw std::logic_error("cube-sphere: wrong vertex or triangle count");
    checkClosed(mesh);
    fs::create_directories(opt.outDir);
    const fs::path dir(opt.outDir);
    writeFile(dir / (opt.name + ".glb"), glb(mesh, opt.name));
    writeFile(dir / (opt.name + ".obj"), obj(mesh));
    writeFile(dir / (opt.name + ".json"), scene(opt.name + ".obj"));
    std::printf(
        "rt_gen_mesh: %zu triangles, %zu vertices (cube-sphere, k = %ld, closed) -> "
        "%s/%s.{glb,obj,json}\n",
        mesh.triangleCount(), mesh.vertexCount(), k, opt.outDir.c_str(), opt.name.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_gen_mesh: %s\n", e.what());
    return 1;
  }
  return 0;
}
