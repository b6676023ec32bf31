// Accuracy against cost, three studies measured in one run:
//  (a) ray/triangle tests: every method of triangle_tests.h in float and double, and Embree's
//      triangles (default and RTC_SCENE_FLAG_ROBUST): ns per ray, leaks at shared edges and
//      shared vertices, double hits, and the hit-distance error on ordinary interior hits;
//  (b) ray/sphere and ray/cylinder roots in float (stable, and the textbook form when built with
//      quadratic_form.h): ns per test and the near root's relative error as distance/radius grows;
//  (c) whole renders on Embree: time against image error versus a naive double watertight
//      reference as max_depth and min_weight vary.
//
//   rt_accuracy_bench [--out-dir DIR] [--reps N] [--size WxH] [--rays-scale F]
//
// Writes DIR/accuracy_triangles.csv, accuracy_triangle_leaks.csv, accuracy_quadratics.csv,
// accuracy_render.csv and accuracy.meta.json; bench/plot_accuracy.py draws them.
//
// Geometry of (a). Each configuration (a quad of two triangles sharing an edge, a closed fan of
// triangles around a vertex, or one triangle) lives in its own cube of side 4 of an 8×8×8 lattice
// centred on the offset point (O, O, O), O ∈ {0, 1e2, 1e4, 1e5}: its vertices within 0.5 of the
// cube's centre and its rays' origins within 1.75, so a ray's segment up to its target never
// leaves the cube and no other configuration can stand in its way. One Embree scene holds one
// lattice (512 configurations). Local coordinates lie on a 2⁻¹¹ grid and edge parameters are
// k/256 in [0.1, 0.9]: at offset 0 the target point on the edge is then a float exactly and so is
// d = P − o, so the ray passes exactly through the edge. At larger offsets the vertices are
// rounded to float first and the target is the edge point of the rounded vertices, rounded to
// float: within half an ULP of the edge, in the interior of the quad, which the ray is checked to
// cross (as seen along the ray, the quad's two far vertices lie on opposite sides of the edge,
// each triangle at least 0.01 off edge-on), so a ray that hits neither triangle is a leak. Fan rays
// aim exactly at the apex (a float at every offset; d = V − o is exact and checked), from
// directions that see every triangle of the fan from the same side, at least 0.01 off edge-on:
// the fan then covers the apex as seen along the ray, and a ray that hits none of its triangles is
// a leak. Vertex orders rotate from one configuration to the next (and the quad's second triangle
// flips winding) so that every edge function takes its turn at the shared edge.
//
// Times are single-threaded, of tight loops over the same rays; methods are interleaved within
// each repetition, the starting method rotating; median, minimum and maximum over repetitions.
// Renders are timed on all threads, like aa_bench.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vector_relational.hpp>

#include "cylinder_intersect.h"
#include "embree_intersector.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"
#include "sphere_intersect.h"
#include "triangle_tests.h"

#if __has_include("quadratic_form.h")
#include "quadratic_form.h"
#define RT_BENCH_HAVE_QUADRATIC_FORM 1
#else
#define RT_BENCH_HAVE_QUADRATIC_FORM 0
#endif

namespace {

using glm::dvec3;
using glm::vec3;
using Clock = std::chrono::steady_clock;

constexpr float kInf = std::numeric_limits<float>::infinity();

// The exact double value of a float vector. GCC 12 at -O2 and above can drop the rounding of a
// double → float → double round trip it vectorises: widening in a function never inlined keeps it.
[[gnu::noinline]] dvec3 widen(const vec3& v) { return dvec3(v); }
[[gnu::noinline]] void widenL(const vec3& v, long double out[3]) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The q-quantile (0 ≤ q ≤ 1) by the nearest rank.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, size_t(std::ceil(q * double(v.size()))) - (q > 0 ? 1 : 0));
  return v[i];
}

double minOf(const std::vector<double>& v) { return v.empty() ? std::nan("") : *std::min_element(v.begin(), v.end()); }
double maxOf(const std::vector<double>& v) { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); }

struct Options {
  std::string outDir = RT_SOURCE_DIR "/bench/results";
  int reps = 7;
  int width = 160, height = 120;
  double raysScale = 1.0;
};

[[noreturn]] void usage(const char* message) {
  std::fprintf(stderr,
               "rt_accuracy_bench: %s\nusage: rt_accuracy_bench [--out-dir DIR] [--reps N] [--size WxH] "
               "[--rays-scale F]\n",
               message);
  std::exit(2);
}

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage(("missing value after " + arg).c_str());
    const char* value = argv[++i];
    if (arg == "--out-dir") {
      o.outDir = value;
    } else if (arg == "--reps") {
      char* end = nullptr;
      const long v = std::strtol(value, &end, 10);
      if (end == value || *end != '\0' || v < 1 || v > 1000) usage("--reps wants a positive integer");
      o.reps = int(v);
    } else if (arg == "--rays-scale") {
      char* end = nullptr;
      const double v = std::strtod(value, &end);
      if (end == value || *end != '\0' || !(v > 0.0 && v <= 16.0)) usage("--rays-scale wants a number in (0, 16]");
      o.raysScale = v;
    } else if (arg == "--size") {
      int w = 0, h = 0;
      char tail = 0;
      if (std::sscanf(value, "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1 || w > 4096 || h > 4096)
        usage("--size wants WxH, e.g. 160x120");
      o.width = w;
      o.height = h;
    } else {
      usage(("unknown option " + arg).c_str());
    }
  }
  return o;
}

std::FILE* openCsv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

void closeCsv(std::FILE* f, const std::string& path) {
  if (std::ferror(f) || std::fclose(f) != 0) throw std::runtime_error("error writing " + path);
}

// ---------------------------------------------------------------------------------------------
// (a) Triangle configurations

constexpr double kGrid = 1.0 / 2048.0;  // local coordinates: multiples of 2^-11
constexpr int kLatticeSide = 8;         // 8×8×8 cells per Embree scene
constexpr int kCells = kLatticeSide * kLatticeSide * kLatticeSide;
constexpr double kCellSide = 4.0;
constexpr double kOffsets[] = {0.0, 1e2, 1e4, 1e5};

double onGrid(std::mt19937_64& rng, double half) {
  std::uniform_int_distribution<int> k(-int(half / kGrid), int(half / kGrid));
  return k(rng) * kGrid;
}

dvec3 gridPoint(std::mt19937_64& rng, double half) { return {onGrid(rng, half), onGrid(rng, half), onGrid(rng, half)}; }
dvec3 snap(const dvec3& p) { return glm::round(p / kGrid) * kGrid; }

dvec3 cellCentre(int cell) {
  const int i = cell % kLatticeSide, j = (cell / kLatticeSide) % kLatticeSide, k = cell / (kLatticeSide * kLatticeSide);
  const auto c = [](int n) { return kCellSide * (n - 0.5 * (kLatticeSide - 1)); };
  return {c(i), c(j), c(k)};
}

struct RayF {
  vec3 o, d;
};

// One lattice of configurations: triangles (3 vertices each, trisPerConfig per configuration),
// rays, and which configuration each ray belongs to. Float data as the float tests and Embree
// see it, and its exact double widening for the double tests and the reference.
struct Batch {
  double offset = 0.0;
  int trisPerConfig = 0;
  std::vector<vec3> verts;
  std::vector<dvec3> vertsD;
  std::vector<RayF> rays;
  std::vector<dvec3> raysO, raysD;
  std::vector<uint32_t> rayConfig;
  uint64_t notExact = 0;  // rays whose o + d is not exactly the target (checked in double)

  void finish() {
    vertsD.resize(verts.size());
    for (size_t i = 0; i < verts.size(); ++i) vertsD[i] = widen(verts[i]);
    raysO.resize(rays.size());
    raysD.resize(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      raysO[i] = widen(rays[i].o);
      raysD[i] = widen(rays[i].d);
    }
  }
};

vec3 toFloat(const dvec3& local, const dvec3& base) { return vec3(local + base); }

// Seen along dir, is each triangle of the list front-facing with the same sign, and at least
// `margin` off edge-on? Triangles are given by their float vertices.
bool sameSideClear(const dvec3& dir, const std::vector<std::array<dvec3, 3>>& tris, double margin) {
  int sign = 0;
  for (const auto& t : tris) {
    const dvec3 n = glm::cross(t[1] - t[0], t[2] - t[0]);
    const double len = glm::length(n);
    if (!(len > 0.0)) return false;
    const double s = glm::dot(dir, n / len);
    if (!(std::abs(s) >= margin)) return false;
    const int sg = s > 0 ? 1 : -1;
    if (sign == 0) sign = sg;
    if (sg != sign) return false;
  }
  return true;
}

// (X − o) × (Y − o) · d in long double. Every quantity here is a float, the differences of
// nearby floats are floats on the same grid, and within the lattice's magnitudes the products and
// their sums need at most about 60 significant bits: the 64-bit significand holds them exactly.
long double volume(const vec3& x, const vec3& y, const vec3& o, const vec3& d) {
  long double X[3], Y[3], O[3], D[3];
  widenL(x, X);
  widenL(y, Y);
  widenL(o, O);
  widenL(d, D);
  for (int i = 0; i < 3; ++i) X[i] -= O[i], Y[i] -= O[i];
  return (X[1] * Y[2] - X[2] * Y[1]) * D[0] + (X[2] * Y[0] - X[0] * Y[2]) * D[1] + (X[0] * Y[1] - X[1] * Y[0]) * D[2];
}

// Does the ray o + t·d cross triangle (a, b, c) strictly inside its edges a–b and b–c, and on
// or inside c–a (the shared edge)? Exact (see volume), but for the sign of t. The coarse float
// grid at large offsets puts some rays exactly through a quad's outer edge or corner, where a
// hit is a matter of convention: those are excluded.
bool trulyHits(const vec3& a, const vec3& b, const vec3& c, const vec3& o, const vec3& d) {
  const long double s1 = volume(a, b, o, d), s2 = volume(b, c, o, d), s3 = volume(c, a, o, d);
  const bool pos = s1 > 0 && s2 > 0 && s3 >= 0, neg = s1 < 0 && s2 < 0 && s3 <= 0;
  if (!(pos || neg)) return false;
  // Ahead of the origin: the plane's crossing t = n·(a − o) / n·d is positive (far from 0 here).
  long double A[3], B[3], C[3], O[3], D[3];
  widenL(a, A);
  widenL(b, B);
  widenL(c, C);
  widenL(o, O);
  widenL(d, D);
  long double e1[3], e2[3], ao[3];
  for (int i = 0; i < 3; ++i) e1[i] = B[i] - A[i], e2[i] = C[i] - A[i], ao[i] = A[i] - O[i];
  const long double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  const long double num = n[0] * ao[0] + n[1] * ao[1] + n[2] * ao[2], den = n[0] * D[0] + n[1] * D[1] + n[2] * D[2];
  return num / den > 0.01L;
}

// Pushes triangle (p0, p1, p2) with its vertex order rotated by `rot` and, when `flip`, reversed.
void pushTriangle(Batch& b, const vec3& p0, const vec3& p1, const vec3& p2, int rot, bool flip) {
  const vec3 t[3] = {p0, p1, p2};
  const vec3 &a = t[rot % 3], &bb = t[(rot + (flip ? 2 : 1)) % 3], &c = t[(rot + (flip ? 1 : 2)) % 3];
  b.verts.push_back(a);
  b.verts.push_back(bb);
  b.verts.push_back(c);
}

// Quads of two triangles, (A, B, C) and (A, C, D), sharing the edge A–C; raysPerConfig rays each,
// aimed at points on the shared edge (see the file comment).
Batch makeEdgeBatch(std::mt19937_64& rng, double offset, int raysPerConfig) {
  Batch batch;
  batch.offset = offset;
  batch.trisPerConfig = 2;
  const dvec3 off(offset);
  std::uniform_int_distribution<int> edgeK(26, 230);  // s = k/256 in [0.1, 0.9]
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell) + off;
    for (;;) {
      const dvec3 a = gridPoint(rng, 0.5), c = gridPoint(rng, 0.5), e = c - a;
      if (glm::length(e) < 0.25) continue;
      const dvec3 w = gridPoint(rng, 0.25);
      if (glm::length(glm::cross(e, w)) < 0.0625 * glm::length(e)) continue;
      const dvec3 b = snap(a + (0.2 + 0.6 * unit(rng)) * e + w + gridPoint(rng, 1.0 / 32));
      const dvec3 d2 = snap(a + (0.2 + 0.6 * unit(rng)) * e - w + gridPoint(rng, 1.0 / 32));
      if (glm::any(glm::greaterThan(glm::abs(b), dvec3(0.75))) || glm::any(glm::greaterThan(glm::abs(d2), dvec3(0.75))))
        continue;
      const vec3 af = toFloat(a, base), bf = toFloat(b, base), cf = toFloat(c, base), df2 = toFloat(d2, base);
      const dvec3 A = widen(af), B = widen(bf), C = widen(cf), D = widen(df2), E = C - A;
      if (!(glm::dot(glm::cross(E, B - A), glm::cross(E, D - A)) < 0.0)) continue;
      // The rays: each must see B and D on opposite sides of the edge, clear of edge-on.
      std::vector<RayF> rays;
      int tries = 0;
      while (int(rays.size()) < raysPerConfig && tries < 200 * raysPerConfig) {
        ++tries;
        const double s = edgeK(rng) / 256.0;
        const vec3 pf = vec3(A + s * E);  // exact at offset 0, else within half an ULP of the edge
        const dvec3 ol = gridPoint(rng, 1.75);
        const vec3 of = toFloat(ol, base);
        const dvec3 P = widen(pf), O = widen(of);
        if (glm::length(P - O) < 0.25) continue;
        const dvec3 dir = glm::normalize(P - O);
        const double sideB = glm::dot(dir, glm::normalize(glm::cross(E, B - A)));
        const double sideD = glm::dot(dir, glm::normalize(glm::cross(E, D - A)));
        if (!(sideB * sideD < 0.0) || std::min(std::abs(sideB), std::abs(sideD)) < 0.01) continue;
        const vec3 df = pf - of;
        // The rounded target may leave the quad as seen along the ray: keep only rays that truly
        // cross it, decided exactly.
        if (!trulyHits(af, bf, cf, of, df) && !trulyHits(cf, df2, af, of, df)) continue;
        rays.push_back({of, df});
      }
      if (int(rays.size()) < raysPerConfig) continue;
      const int rot1 = cell % 3, rot2 = (cell / 3) % 3;
      const bool flip = (cell / 9) % 2 == 1;
      pushTriangle(batch, af, bf, cf, rot1, false);
      pushTriangle(batch, af, cf, df2, rot2, flip);
      for (const RayF& r : rays) {
        batch.rays.push_back(r);
        batch.rayConfig.push_back(uint32_t(cell));
      }
      break;
    }
  }
  batch.finish();
  // The exactness check, in double where a float sum is exact: o + d must be the target.
  batch.notExact = 0;
  for (size_t i = 0; i < batch.rays.size(); ++i) {
    const vec3 target = batch.rays[i].o + batch.rays[i].d;
    if (batch.raysO[i] + batch.raysD[i] != widen(target)) ++batch.notExact;
  }
  return batch;
}

// Closed fans of n triangles (V, R_i, R_i+1) around an apex V, like a cone's tip; rays aimed
// exactly at V from directions that see every triangle from the same side.
Batch makeFanBatch(std::mt19937_64& rng, double offset, int n, int raysPerConfig) {
  Batch batch;
  batch.offset = offset;
  batch.trisPerConfig = n;
  const dvec3 off(offset);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double kPi = 3.141592653589793;
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell) + off;
    for (;;) {
      const dvec3 v = gridPoint(rng, 0.125);
      dvec3 axis(normal(rng), normal(rng), normal(rng));
      if (glm::length(axis) < 0.1) continue;
      axis = glm::normalize(axis);
      const dvec3 helper = std::abs(axis.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
      const dvec3 u = glm::normalize(glm::cross(axis, helper)), w = glm::cross(axis, u);
      const double radius = 0.25 + 0.15 * unit(rng), height = 0.08 + 0.2 * unit(rng);
      std::vector<dvec3> ring(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        const double theta = 2.0 * kPi * (i + 0.3 * (unit(rng) - 0.5)) / n;
        const double rr = radius * (0.85 + 0.3 * unit(rng));
        ring[size_t(i)] = snap(v - height * axis + rr * (std::cos(theta) * u + std::sin(theta) * w));
      }
      const vec3 vf = toFloat(v, base);
      std::vector<vec3> ringF(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) ringF[size_t(i)] = toFloat(ring[size_t(i)], base);
      const dvec3 V = widen(vf);
      std::vector<std::array<dvec3, 3>> tris;
      for (int i = 0; i < n; ++i) tris.push_back({V, widen(ringF[size_t(i)]), widen(ringF[size_t((i + 1) % n)])});
      std::vector<RayF> rays;
      int tries = 0;
      while (int(rays.size()) < raysPerConfig && tries < 100 * raysPerConfig) {
        ++tries;
        const vec3 of = toFloat(gridPoint(rng, 1.75), base);
        const dvec3 O = widen(of);
        if (glm::length(V - O) < 0.25) continue;
        if (!sameSideClear(glm::normalize(V - O), tris, 0.01)) continue;
        rays.push_back({of, vf - of});
      }
      if (int(rays.size()) < raysPerConfig) continue;
      for (int i = 0; i < n; ++i)
        pushTriangle(batch, vf, ringF[size_t(i)], ringF[size_t((i + 1) % n)], (cell + i) % 3, false);
      for (const RayF& r : rays) {
        batch.rays.push_back(r);
        batch.rayConfig.push_back(uint32_t(cell));
      }
      break;
    }
  }
  batch.finish();
  batch.notExact = 0;
  for (size_t i = 0; i < batch.rays.size(); ++i) {
    const vec3 target = batch.rays[i].o + batch.rays[i].d;
    if (batch.raysO[i] + batch.raysD[i] != widen(target)) ++batch.notExact;
  }
  return batch;
}

// One well-shaped triangle per cell (every angle ≥ 20°) and rays at least 30° off its plane aimed
// at interior points whose barycentrics are all ≥ 0.01: ordinary hits.
Batch makeInteriorBatch(std::mt19937_64& rng, int raysPerConfig) {
  Batch batch;
  batch.trisPerConfig = 1;
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  const auto angle = [](const dvec3& p, const dvec3& q, const dvec3& r) {
    return std::acos(std::clamp(glm::dot(glm::normalize(q - p), glm::normalize(r - p)), -1.0, 1.0));
  };
  for (int cell = 0; cell < kCells; ++cell) {
    const dvec3 base = cellCentre(cell);
    for (;;) {
      const dvec3 a(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng)), b(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng)),
          c(0.5 * sym(rng), 0.5 * sym(rng), 0.5 * sym(rng));
      const double minAngle = std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 180.0 / 3.141592653589793;
      if (!(minAngle >= 20.0) || glm::length(b - a) < 0.2) continue;
      const vec3 af = toFloat(a, base), bf = toFloat(b, base), cf = toFloat(c, base);
      const dvec3 A = widen(af), B = widen(bf), C = widen(cf);
      const dvec3 n = glm::normalize(glm::cross(B - A, C - A));
      std::vector<RayF> rays;
      while (int(rays.size()) < raysPerConfig) {
        double beta = unit(rng), gamma = unit(rng);
        if (beta + gamma > 1.0) beta = 1.0 - beta, gamma = 1.0 - gamma;
        const double alpha = 1.0 - beta - gamma;
        if (std::min({alpha, beta, gamma}) < 0.01) continue;
        const dvec3 target = alpha * A + beta * B + gamma * C;
        const dvec3 wdir(sym(rng), sym(rng), sym(rng));
        if (glm::length(wdir) < 0.1) continue;
        const dvec3 dir = glm::normalize(wdir);
        if (std::abs(glm::dot(dir, n)) < 0.5) continue;
        const double distance = 0.25 + 1.0 * unit(rng);
        const dvec3 o = target - distance * dir;
        if (glm::any(glm::greaterThan(glm::abs(o - base), dvec3(1.9)))) continue;
        const double speed = 0.5 + 1.5 * unit(rng);
        rays.push_back({vec3(o), vec3(speed * dir)});
      }
      batch.verts.push_back(af);
      batch.verts.push_back(bf);
      batch.verts.push_back(cf);
      for (const RayF& r : rays) {
        batch.rays.push_back(r);
        batch.rayConfig.push_back(uint32_t(cell));
      }
      break;
    }
  }
  batch.finish();
  return batch;
}

// The scene Embree sees for a batch: one mesh of all its triangles, nothing shared by index.
rt::Scene sceneOf(const Batch& b) {
  rt::Scene scene;
  scene.name = "accuracy";
  scene.materials.push_back(rt::Material{});
  scene.materialNames.push_back("default");
  rt::TriangleMesh mesh;
  mesh.name = "configurations";
  mesh.positions.reserve(b.verts.size());
  for (const vec3& v : b.verts) mesh.positions.push_back(v);
  for (size_t i = 0; i < b.verts.size() / 3; ++i)
    mesh.triangles.emplace_back(uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2));
  scene.meshes.push_back(std::move(mesh));
  return scene;
}

// A method under test: a triangle test in a precision, or Embree.
struct TriMethod {
  std::string name, precision, label;
  bool embree = false;
  bool robust = false;
  rt::TriangleTest test = rt::TriangleTest::Watertight;
  bool isDouble = false;
};

struct Counts {
  uint64_t rays = 0, leaks = 0, multi = 0;
  double checksum = 0.0;  // keeps the timed loops from being optimised away
  Counts& operator+=(const Counts& o) {
    rays += o.rays;
    leaks += o.leaks;
    multi += o.multi;
    checksum += o.checksum;
    return *this;
  }
};

template <class T, class Fn>
Counts runBatch(const Batch& b, Fn fn) {
  Counts c;
  const int n = b.trisPerConfig;
  for (size_t i = 0; i < b.rays.size(); ++i) {
    const size_t first = size_t(b.rayConfig[i]) * size_t(n) * 3;
    int hits = 0;
    T tSum = 0;
    if constexpr (std::is_same_v<T, float>) {
      const vec3 o = b.rays[i].o, d = b.rays[i].d;
      for (int k = 0; k < n; ++k) {
        const vec3* v = &b.verts[first + size_t(k) * 3];
        const auto h = fn(o, d, v[0], v[1], v[2], 0.0f, kInf);
        hits += h.hit;
        tSum += h.t;
      }
    } else {
      const dvec3 o = b.raysO[i], d = b.raysD[i];
      for (int k = 0; k < n; ++k) {
        const dvec3* v = &b.vertsD[first + size_t(k) * 3];
        const auto h = fn(o, d, v[0], v[1], v[2], 0.0, std::numeric_limits<double>::infinity());
        hits += h.hit;
        tSum += h.t;
      }
    }
    c.leaks += hits == 0;
    c.multi += hits >= 2;
    c.checksum += double(tSum);
  }
  c.rays = b.rays.size();
  return c;
}

template <class T>
Counts runTest(rt::TriangleTest test, const Batch& b) {
  using V = glm::vec<3, T>;
  switch (test) {
    case rt::TriangleTest::InsideOutside:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectInsideOutside<T>(o, d, a, bb, c, t0, t1);
      });
    case rt::TriangleTest::Barycentric:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectBarycentric<T>(o, d, a, bb, c, t0, t1);
      });
    case rt::TriangleTest::Projection:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectProjection<T>(o, d, a, bb, c, t0, t1);
      });
    case rt::TriangleTest::MollerTrumbore:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectMollerTrumbore<T>(o, d, a, bb, c, t0, t1);
      });
    case rt::TriangleTest::MollerTrumboreEps:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectMollerTrumboreEps<T>(o, d, a, bb, c, t0, t1);
      });
    case rt::TriangleTest::Watertight:
      return runBatch<T>(b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
        return rt::intersectWatertight<T>(o, d, a, bb, c, t0, t1);
      });
  }
  return {};
}

// Embree: a leak when the closest hit is not one of the ray's own configuration's triangles.
Counts runEmbree(const rt::EmbreeIntersector& isect, const Batch& b) {
  Counts c;
  const uint32_t n = uint32_t(b.trisPerConfig);
  for (size_t i = 0; i < b.rays.size(); ++i) {
    rt::Ray ray;
    ray.origin = b.rays[i].o;
    ray.direction = b.rays[i].d;
    rt::Hit hit;
    const bool found = isect.intersect(ray, hit);
    const bool own = found && hit.kind == rt::ShapeKind::Triangle && hit.prim / n == b.rayConfig[i];
    c.leaks += !own;
    c.checksum += found ? double(hit.t) : 0.0;
  }
  c.rays = b.rays.size();
  return c;
}

struct EmbreeSet {
  std::vector<rt::Scene> scenes;  // the intersectors keep pointers into these
  std::vector<std::unique_ptr<rt::EmbreeIntersector>> isects;
};

std::unique_ptr<EmbreeSet> buildEmbree(const std::vector<Batch>& batches, bool robust) {
  auto set = std::make_unique<EmbreeSet>();
  set->scenes.reserve(batches.size());
  for (const Batch& b : batches) set->scenes.push_back(sceneOf(b));
  rt::EmbreeOptions opt;
  opt.robust = robust;
  for (const rt::Scene& s : set->scenes) set->isects.push_back(std::make_unique<rt::EmbreeIntersector>(s, opt));
  return set;
}

Counts runMethod(const TriMethod& m, const Batch& b, const rt::EmbreeIntersector* isect) {
  if (m.embree) return runEmbree(*isect, b);
  return m.isDouble ? runTest<double>(m.test, b) : runTest<float>(m.test, b);
}

// Hit distances on interior rays: float t per ray (NaN on a miss).
std::vector<double> interiorDistances(const TriMethod& m, const Batch& b, const rt::EmbreeIntersector* isect) {
  std::vector<double> t(b.rays.size(), std::nan(""));
  for (size_t i = 0; i < b.rays.size(); ++i) {
    const size_t first = size_t(b.rayConfig[i]) * 3;
    if (m.embree) {
      rt::Ray ray;
      ray.origin = b.rays[i].o;
      ray.direction = b.rays[i].d;
      rt::Hit hit;
      if (isect->intersect(ray, hit) && hit.kind == rt::ShapeKind::Triangle && hit.prim == b.rayConfig[i])
        t[i] = double(hit.t);
    } else if (m.isDouble) {
      const auto h = rt::intersectTriangle<double>(m.test, b.raysO[i], b.raysD[i], b.vertsD[first],
                                                   b.vertsD[first + 1], b.vertsD[first + 2], 0.0,
                                                   std::numeric_limits<double>::infinity());
      if (h.hit) t[i] = h.t;
    } else {
      const auto h = rt::intersectTriangle<float>(m.test, b.rays[i].o, b.rays[i].d, b.verts[first],
                                                  b.verts[first + 1], b.verts[first + 2], 0.0f, kInf);
      if (h.hit) t[i] = double(h.t);
    }
  }
  return t;
}

struct TriResult {
  TriMethod method;
  std::vector<double> nsPerRay;
  // [set][offset]: set 0 edges, 1 fan of 8, 2 fan of 64
  Counts counts[3][4];
  uint64_t interiorRays = 0, interiorMisses = 0;
  double errMedian = 0, errP999 = 0, errMax = 0;
};

const char* kSetNames[3] = {"edge", "vertex8", "vertex64"};

void triangleStudy(const Options& opt, std::FILE* summaryCsv, std::FILE* leakCsv, std::string& metaOut) {
  const auto start = Clock::now();
  std::mt19937_64 rng(20240611);
  // Per offset: edge batches of 512 quads × 64 rays; fan batches of 512 fans × 16 rays.
  const int edgeBatchesPerOffset = std::max(1, int(std::lround(8 * opt.raysScale)));
  const int fanBatchesPerOffset = std::max(1, int(std::lround(4 * opt.raysScale)));
  std::vector<Batch> sets[3];
  for (double off : kOffsets) {
    for (int i = 0; i < edgeBatchesPerOffset; ++i) sets[0].push_back(makeEdgeBatch(rng, off, 64));
    for (int i = 0; i < fanBatchesPerOffset; ++i) sets[1].push_back(makeFanBatch(rng, off, 8, 16));
    for (int i = 0; i < fanBatchesPerOffset; ++i) sets[2].push_back(makeFanBatch(rng, off, 64, 16));
  }
  std::vector<Batch> interior;
  for (int i = 0; i < std::max(1, int(std::lround(4 * opt.raysScale))); ++i) interior.push_back(makeInteriorBatch(rng, 16));
  uint64_t notExact = 0, edgeRays = 0;
  for (int s = 0; s < 3; ++s)
    for (const Batch& b : sets[s]) notExact += b.notExact, edgeRays += s == 0 ? b.rays.size() : 0;
  std::printf("triangles: %llu edge rays generated in %.1f s; %llu rays not exactly through their target\n",
              (unsigned long long)edgeRays, secondsSince(start), (unsigned long long)notExact);
  std::fflush(stdout);

  std::vector<TriMethod> methods;
  for (bool dbl : {false, true})
    for (rt::TriangleTest t : rt::kTriangleTests) {
      const std::string prec = dbl ? "double" : "float";
      methods.push_back({rt::triangleTestName(t), prec, std::string(rt::triangleTestName(t)) + " (" + prec + ")",
                         false, false, t, dbl});
    }
  methods.push_back({"embree", "float", "Embree default", true, false, rt::TriangleTest::Watertight, false});
  methods.push_back({"embree-robust", "float", "Embree robust", true, true, rt::TriangleTest::Watertight, false});

  const auto buildStart = Clock::now();
  std::unique_ptr<EmbreeSet> embree[2][3];
  for (int r = 0; r < 2; ++r)
    for (int s = 0; s < 3; ++s) embree[r][s] = buildEmbree(sets[s], r == 1);
  std::unique_ptr<EmbreeSet> embreeInterior[2] = {buildEmbree(interior, false), buildEmbree(interior, true)};
  std::printf("triangles: %zu Embree scenes built in %.1f s\n",
              2 * (sets[0].size() + sets[1].size() + sets[2].size() + interior.size()), secondsSince(buildStart));
  std::fflush(stdout);

  const auto isectOf = [&](const TriMethod& m, int set, size_t i) -> const rt::EmbreeIntersector* {
    return m.embree ? embree[m.robust ? 1 : 0][set]->isects[i].get() : nullptr;
  };
  const auto offsetIndex = [](double off) {
    return int(std::find(std::begin(kOffsets), std::end(kOffsets), off) - std::begin(kOffsets));
  };

  std::vector<TriResult> results;
  for (const TriMethod& m : methods) results.push_back({m, {}, {}, 0, 0, 0, 0, 0});
  // Counting pass (untimed): every set, every offset.
  double checksum = 0.0;
  for (TriResult& r : results)
    for (int s = 0; s < 3; ++s)
      for (size_t i = 0; i < sets[s].size(); ++i) {
        const Counts c = runMethod(r.method, sets[s][i], isectOf(r.method, s, i));
        r.counts[s][offsetIndex(sets[s][i].offset)] += c;
        checksum += c.checksum;
      }
  // Timed passes over the edge rays, interleaved.
  const size_t nm = results.size();
  for (int rep = 0; rep < opt.reps; ++rep) {
    for (size_t k = 0; k < nm; ++k) {
      TriResult& r = results[(k + size_t(rep)) % nm];
      uint64_t rays = 0;
      const auto t0 = Clock::now();
      for (size_t i = 0; i < sets[0].size(); ++i) {
        const Counts c = runMethod(r.method, sets[0][i], isectOf(r.method, 0, i));
        rays += c.rays;
        checksum += c.checksum;
      }
      r.nsPerRay.push_back(1e9 * secondsSince(t0) / double(rays));
    }
    std::fprintf(stderr, "\rtriangles: timing repetition %d/%d", rep + 1, opt.reps);
  }
  std::fprintf(stderr, "\n");

  // Interior hits: reference double watertight on the same float inputs.
  std::vector<std::vector<double>> ref;
  const TriMethod refMethod{"watertight", "double", "", false, false, rt::TriangleTest::Watertight, true};
  for (const Batch& b : interior) ref.push_back(interiorDistances(refMethod, b, nullptr));
  for (TriResult& r : results) {
    std::vector<double> errs;
    for (size_t i = 0; i < interior.size(); ++i) {
      const rt::EmbreeIntersector* isect =
          r.method.embree ? embreeInterior[r.method.robust ? 1 : 0]->isects[i].get() : nullptr;
      const std::vector<double> t = interiorDistances(r.method, interior[i], isect);
      for (size_t j = 0; j < t.size(); ++j) {
        if (std::isnan(ref[i][j])) continue;  // the reference itself missed: not an ordinary hit
        ++r.interiorRays;
        if (std::isnan(t[j])) {
          ++r.interiorMisses;
          continue;
        }
        errs.push_back(std::abs(t[j] - ref[i][j]) / ref[i][j]);
      }
    }
    r.errMedian = median(errs);
    r.errP999 = quantile(errs, 0.999);
    r.errMax = maxOf(errs);
  }

  std::fprintf(summaryCsv,
               "method,precision,label,ns_per_ray_median,ns_per_ray_min,ns_per_ray_max,edge_rays,edge_leaks,"
               "edge_double_hits,vertex8_rays,vertex8_leaks,vertex8_multi_hits,vertex64_rays,vertex64_leaks,"
               "vertex64_multi_hits,interior_rays,interior_misses,relerr_t_median,relerr_t_p999,relerr_t_max\n");
  std::fprintf(leakCsv, "method,precision,set,offset,rays,leaks,double_hits\n");
  std::printf("%-22s %-6s %9s %12s %12s %12s %12s %12s\n", "method", "prec", "ns/ray", "edge leak/M", "v8 leak/M",
              "v64 leak/M", "err median", "err p99.9");
  for (const TriResult& r : results) {
    Counts tot[3];
    for (int s = 0; s < 3; ++s)
      for (int o = 0; o < 4; ++o) {
        tot[s] += r.counts[s][o];
        const Counts& c = r.counts[s][o];
        if (c.rays == 0) continue;
        std::fprintf(leakCsv, "%s,%s,%s,%g,%llu,%llu,%s\n", r.method.name.c_str(), r.method.precision.c_str(),
                     kSetNames[s], kOffsets[o], (unsigned long long)c.rays, (unsigned long long)c.leaks,
                     r.method.embree ? "" : std::to_string(c.multi).c_str());
      }
    const auto multi = [&](int s) { return r.method.embree ? std::string() : std::to_string(tot[s].multi); };
    std::fprintf(summaryCsv, "%s,%s,%s,%.4f,%.4f,%.4f,%llu,%llu,%s,%llu,%llu,%s,%llu,%llu,%s,%llu,%llu,%.6g,%.6g,%.6g\n",
                 r.method.name.c_str(), r.method.precision.c_str(), r.method.label.c_str(), median(r.nsPerRay),
                 minOf(r.nsPerRay), maxOf(r.nsPerRay), (unsigned long long)tot[0].rays,
                 (unsigned long long)tot[0].leaks, multi(0).c_str(), (unsigned long long)tot[1].rays,
                 (unsigned long long)tot[1].leaks, multi(1).c_str(), (unsigned long long)tot[2].rays,
                 (unsigned long long)tot[2].leaks, multi(2).c_str(), (unsigned long long)r.interiorRays,
                 (unsigned long long)r.interiorMisses, r.errMedian, r.errP999, r.errMax);
    const auto perM = [&](int s) { return 1e6 * double(tot[s].leaks) / double(std::max<uint64_t>(1, tot[s].rays)); };
    std::printf("%-22s %-6s %9.2f %12.1f %12.1f %12.1f %12.3g %12.3g\n", r.method.name.c_str(),
                r.method.precision.c_str(), median(r.nsPerRay), perM(0), perM(1), perM(2), r.errMedian, r.errP999);
  }
  char meta[512];
  std::snprintf(meta, sizeof meta,
                "  \"triangles\": {\"edge_rays_per_offset\": %d, \"fan_rays_per_offset\": %d, \"interior_rays\": %zu,"
                " \"offsets\": [0, 100, 10000, 100000], \"rays_not_exact\": %llu, \"timing\": \"edge rays, single "
                "thread\", \"checksum\": %.6g, \"seconds\": %.1f},\n",
                edgeBatchesPerOffset * kCells * 64, fanBatchesPerOffset * kCells * 16, interior.size() * kCells * 16,
                (unsigned long long)notExact, checksum, secondsSince(start));
  metaOut += meta;
}

// ---------------------------------------------------------------------------------------------
// (b) Spheres and cylinders

enum class Form { Stable, Naive };

// The near root of the sphere in long double on the float inputs (stable form; a float product
// is exact in long double, and the 64-bit significand leaves ~1e-19 relative rounding).
long double sphereReference(const vec3& of, const vec3& df, const vec3& cf, float r) {
  long double o[3], d[3], c[3];
  widenL(of, o);
  widenL(df, d);
  widenL(cf, c);
  long double f[3], a = 0, bh = 0;
  for (int i = 0; i < 3; ++i) f[i] = o[i] - c[i];
  for (int i = 0; i < 3; ++i) a += d[i] * d[i], bh -= f[i] * d[i];
  long double ll = 0, ff = 0;
  for (int i = 0; i < 3; ++i) {
    const long double l = f[i] + (bh / a) * d[i];
    ll += l * l;
    ff += f[i] * f[i];
  }
  const long double rr = (long double)r * (long double)r;
  const long double disc = a * (rr - ll);
  if (disc < 0) return std::numeric_limits<long double>::quiet_NaN();
  const long double q = bh + std::copysign(std::sqrt(disc), bh);
  const long double t0 = (ff - rr) / q, t1 = q / a;
  return std::min(t0, t1);
}

// The side's near root of the infinite cylinder through base–top, in long double.
long double cylinderReference(const vec3& of, const vec3& df, const vec3& bf, const vec3& tf, float r) {
  long double o[3], d[3], b[3], t[3];
  widenL(of, o);
  widenL(df, d);
  widenL(bf, b);
  widenL(tf, t);
  long double w[3], len = 0;
  for (int i = 0; i < 3; ++i) w[i] = t[i] - b[i], len += w[i] * w[i];
  len = std::sqrt(len);
  for (int i = 0; i < 3; ++i) w[i] /= len;
  long double g[3], s = 0, da = 0;
  for (int i = 0; i < 3; ++i) g[i] = o[i] - b[i], s += g[i] * w[i], da += d[i] * w[i];
  long double fp[3], dp[3], a = 0, bh = 0, ff = 0;
  for (int i = 0; i < 3; ++i) {
    fp[i] = g[i] - s * w[i];
    dp[i] = d[i] - da * w[i];
  }
  for (int i = 0; i < 3; ++i) a += dp[i] * dp[i], bh -= fp[i] * dp[i], ff += fp[i] * fp[i];
  long double ll = 0;
  for (int i = 0; i < 3; ++i) {
    const long double l = fp[i] + (bh / a) * dp[i];
    ll += l * l;
  }
  const long double rr = (long double)r * (long double)r;
  const long double disc = a * (rr - ll);
  if (disc < 0) return std::numeric_limits<long double>::quiet_NaN();
  const long double q = bh + std::copysign(std::sqrt(disc), bh);
  return std::min((ff - rr) / q, q / a);
}

struct QuadRay {
  vec3 o, d;
  double ref;
};

struct QuadCase {
  std::string shape;
  Form form;
  double ratio;  // distance / radius
  std::vector<QuadRay> rays;
  vec3 centre, base, top;
  float radius = 1.0f;
  std::vector<double> nsPerTest;
  double errMedian = 0, errP999 = 0, errMax = 0;
  uint64_t misses = 0;
};

const char* formName(Form f) { return f == Form::Stable ? "stable" : "naive"; }

// The near root reported (NaN when none) by the float routine.
double nearRoot(const QuadCase& c, const QuadRay& r) {
#if RT_BENCH_HAVE_QUADRATIC_FORM
  const rt::QuadraticForm form = c.form == Form::Stable ? rt::QuadraticForm::Stable : rt::QuadraticForm::Naive;
  if (c.shape == "sphere") {
    const auto h = rt::intersectSphere<float>(r.o, r.d, c.centre, c.radius, 0.0f, kInf, form);
    return h.count > 0 ? double(h.t[0]) : std::nan("");
  }
  const auto h = rt::intersectCylinder<float>(r.o, r.d, c.base, c.top, c.radius, true, 0.0f, kInf, form);
  return h.count > 0 ? double(h.t[0]) : std::nan("");
#else
  if (c.shape == "sphere") {
    const auto h = rt::intersectSphere<float>(r.o, r.d, c.centre, c.radius, 0.0f, kInf);
    return h.count > 0 ? double(h.t[0]) : std::nan("");
  }
  const auto h = rt::intersectCylinder<float>(r.o, r.d, c.base, c.top, c.radius, true, 0.0f, kInf);
  return h.count > 0 ? double(h.t[0]) : std::nan("");
#endif
}

void quadraticStudy(const Options& opt, std::FILE* csv, std::string& metaOut) {
  const auto start = Clock::now();
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> sym(-1.0, 1.0);
  const int raysPerCase = std::max(1000, int(std::lround(20000 * opt.raysScale)));
  const dvec3 u = glm::normalize(dvec3(1.0, 0.6, -0.4));
  const dvec3 v = glm::normalize(glm::cross(u, dvec3(0, 0, 1)));  // the cylinder's axis, ⊥ u
  std::vector<Form> forms = {Form::Stable};
  if (RT_BENCH_HAVE_QUADRATIC_FORM) forms.push_back(Form::Naive);
  std::vector<QuadCase> cases;
  for (int e = 2; e <= 12; ++e) {  // distance/radius 10^(e/2): 1e1 … 1e6
    const double ratio = std::pow(10.0, e / 2.0);
    for (const char* shape : {"sphere", "cylinder"}) {
      QuadCase base;
      base.shape = shape;
      base.ratio = ratio;
      base.radius = 1.0f;
      base.centre = vec3(ratio * u);
      base.base = vec3(dvec3(base.centre) - v);
      base.top = vec3(dvec3(base.centre) + v);
      for (int i = 0; i < raysPerCase; ++i) {
        const vec3 o = vec3(dvec3(sym(rng), sym(rng), sym(rng)));
        dvec3 target;
        if (base.shape == "sphere") {
          dvec3 p;
          do p = dvec3(sym(rng), sym(rng), sym(rng));
          while (glm::length(p) > 1.0);
          target = widen(base.centre) + 0.9 * p;  // inside: impact parameter ≤ 0.9 r
        } else {
          dvec3 p;
          do p = dvec3(sym(rng), 0.0, sym(rng));
          while (p.x * p.x + p.z * p.z > 1.0);
          const dvec3 w2 = glm::cross(u, v);
          target = widen(base.centre) + 0.8 * sym(rng) * v + 0.9 * (p.x * u + p.z * w2);
        }
        const vec3 d = vec3(target - widen(o));
        const long double ref = base.shape == "sphere" ? sphereReference(o, d, base.centre, base.radius)
                                                       : cylinderReference(o, d, base.base, base.top, base.radius);
        if (std::isnan(double(ref))) continue;
        base.rays.push_back({o, d, double(ref)});
      }
      for (Form f : forms) {
        QuadCase c = base;
        c.form = f;
        cases.push_back(std::move(c));
      }
    }
  }
  for (QuadCase& c : cases) {
    std::vector<double> errs;
    for (const QuadRay& r : c.rays) {
      const double t = nearRoot(c, r);
      if (std::isnan(t)) {
        ++c.misses;
        continue;
      }
      errs.push_back(std::abs(t - r.ref) / r.ref);
    }
    c.errMedian = median(errs);
    c.errP999 = quantile(errs, 0.999);
    c.errMax = maxOf(errs);
  }
  double checksum = 0.0;
  const size_t n = cases.size();
  for (int rep = 0; rep < opt.reps; ++rep) {
    for (size_t k = 0; k < n; ++k) {
      QuadCase& c = cases[(k + size_t(rep)) % n];
      const auto t0 = Clock::now();
      for (const QuadRay& r : c.rays) {
        const double t = nearRoot(c, r);
        checksum += std::isnan(t) ? 0.0 : t;
      }
      c.nsPerTest.push_back(1e9 * secondsSince(t0) / double(c.rays.size()));
    }
  }
  std::fprintf(csv, "shape,form,distance_over_radius,rays,misses,ns_per_test_median,ns_per_test_min,ns_per_test_max,"
                    "relerr_median,relerr_p999,relerr_max\n");
  std::printf("%-9s %-7s %10s %9s %8s %12s %12s %12s\n", "shape", "form", "dist/r", "ns/test", "misses", "err median",
              "err p99.9", "err max");
  for (const QuadCase& c : cases) {
    std::fprintf(csv, "%s,%s,%g,%zu,%llu,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g\n", c.shape.c_str(), formName(c.form), c.ratio,
                 c.rays.size(), (unsigned long long)c.misses, median(c.nsPerTest), minOf(c.nsPerTest),
                 maxOf(c.nsPerTest), c.errMedian, c.errP999, c.errMax);
    std::printf("%-9s %-7s %10.3g %9.2f %8llu %12.3g %12.3g %12.3g\n", c.shape.c_str(), formName(c.form), c.ratio,
                median(c.nsPerTest), (unsigned long long)c.misses, c.errMedian, c.errP999, c.errMax);
  }
  char meta[512];
  std::snprintf(meta, sizeof meta,
                "  \"quadratics\": {\"rays_per_case\": %d, \"naive_form_available\": %s, \"reference\": \"long double, "
                "stable form, on the float inputs\", \"checksum\": %.6g, \"seconds\": %.1f},\n",
                raysPerCase, RT_BENCH_HAVE_QUADRATIC_FORM ? "true" : "false", checksum, secondsSince(start));
  metaOut += meta;
}

// ---------------------------------------------------------------------------------------------
// (c) Whole renders

struct RenderCase {
  std::string sweep;  // "max_depth", "min_weight" or "default"
  int maxDepth;
  float minWeight;
  rt::Framebuffer image;
  uint64_t rays = 0;
  std::vector<double> seconds;
  bool deterministic = true;
};

bool samePixels(const rt::Framebuffer& a, const rt::Framebuffer& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(rt::Color)) == 0;
}

void renderStudy(const Options& opt, std::FILE* csv, std::string& metaOut) {
  const std::string scenes[] = {"scenes/whitted.json", "scenes/tests/mesh.json", "scenes/shapes.json"};
  std::fprintf(csv, "scene,sweep,max_depth,min_weight,rays,time_median_s,time_min_s,time_max_s,rmse_linear,"
                    "max_abs_linear,deterministic\n");
  std::string metaScenes;
  for (const std::string& rel : scenes) {
    std::vector<std::string> warnings;
    rt::Scene scene = rt::loadScene(std::string(RT_SOURCE_DIR "/") + rel, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    scene.image.width = opt.width;
    scene.image.height = opt.height;
    const rt::Scene sceneDefaults = scene;
    // The reference: naive backend, double, watertight, max_depth 16, min_weight 0.
    rt::NaiveOptions naiveOpt;
    naiveOpt.triangleTest = rt::TriangleTest::Watertight;
    naiveOpt.precision = rt::Precision::Double;
    const rt::NaiveIntersector naive(scene, naiveOpt);
    scene.render.maxDepth = 16;
    scene.render.minWeight = 0.0f;
    auto t0 = Clock::now();
    const rt::Framebuffer reference = rt::render(scene, naive).image;
    const double refSeconds = secondsSince(t0);

    const rt::EmbreeIntersector embree(scene);
    std::vector<RenderCase> cases;
    for (int d : {0, 1, 2, 3, 4, 6, 8, 12, 16}) cases.push_back({"max_depth", d, 0.0f, {}, 0, {}, true});
    for (float w : {1e-4f, 1e-3f, 1e-2f, 1e-1f}) cases.push_back({"min_weight", 16, w, {}, 0, {}, true});
    cases.push_back({"default", sceneDefaults.render.maxDepth, sceneDefaults.render.minWeight, {}, 0, {}, true});
    const auto run = [&](RenderCase& c) {
      scene.render.maxDepth = c.maxDepth;
      scene.render.minWeight = c.minWeight;
      const auto s = Clock::now();
      rt::RenderResult r = rt::render(scene, embree);
      const double secs = secondsSince(s);
      return std::make_pair(std::move(r), secs);
    };
    for (RenderCase& c : cases) {  // untimed warm-up, which also gives the image
      auto [r, secs] = run(c);
      c.image = std::move(r.image);
      c.rays = r.rays.traced();
    }
    for (int rep = 0; rep < opt.reps; ++rep)
      for (size_t k = 0; k < cases.size(); ++k) {
        RenderCase& c = cases[(k + size_t(rep)) % cases.size()];
        auto [r, secs] = run(c);
        c.seconds.push_back(secs);
        if (!samePixels(r.image, c.image)) c.deterministic = false;
      }
    std::printf("render %s at %dx%d: reference (naive double) %.2f s\n", rel.c_str(), opt.width, opt.height,
                refSeconds);
    for (const RenderCase& c : cases) {
      double sum = 0.0, maxAbs = 0.0;
      for (size_t i = 0; i < reference.pixels.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
          const double e = double(c.image.pixels[i][ch]) - double(reference.pixels[i][ch]);
          sum += e * e;
          maxAbs = std::max(maxAbs, std::abs(e));
        }
      const double rmse = std::sqrt(sum / (3.0 * double(reference.pixels.size())));
      std::fprintf(csv, "%s,%s,%d,%g,%llu,%.6f,%.6f,%.6f,%.6g,%.6g,%d\n", rel.c_str(), c.sweep.c_str(), c.maxDepth,
                   double(c.minWeight), (unsigned long long)c.rays, median(c.seconds), minOf(c.seconds),
                   maxOf(c.seconds), rmse, maxAbs, c.deterministic ? 1 : 0);
      std::printf("  %-10s depth %2d min_weight %-6g rays %9llu  %.4f s  rmse %.3g  max %.3g%s\n", c.sweep.c_str(),
                  c.maxDepth, double(c.minWeight), (unsigned long long)c.rays, median(c.seconds), rmse, maxAbs,
                  c.deterministic ? "" : "  (not deterministic)");
    }
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s{\"scene\": \"%s\", \"reference_seconds\": %.3f, \"default_max_depth\": %d, "
                  "\"default_min_weight\": %g}", metaScenes.empty() ? "" : ", ", rel.c_str(), refSeconds,
                  sceneDefaults.render.maxDepth, double(sceneDefaults.render.minWeight));
    metaScenes += buf;
  }
  char meta[256];
  std::snprintf(meta, sizeof meta, "  \"render\": {\"width\": %d, \"height\": %d, \"scenes\": [", opt.width, opt.height);
  metaOut += meta + metaScenes + "]},\n";
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    const auto start = Clock::now();
    std::filesystem::create_directories(opt.outDir);
    const std::string triPath = opt.outDir + "/accuracy_triangles.csv";
    const std::string leakPath = opt.outDir + "/accuracy_triangle_leaks.csv";
    const std::string quadPath = opt.outDir + "/accuracy_quadratics.csv";
    const std::string renderPath = opt.outDir + "/accuracy_render.csv";
    std::FILE* triCsv = openCsv(triPath);
    std::FILE* leakCsv = openCsv(leakPath);
    std::FILE* quadCsv = openCsv(quadPath);
    std::FILE* renderCsv = openCsv(renderPath);
    std::string meta = "{\n";
    char head[256];
    std::snprintf(head, sizeof head, "  \"repetitions\": %d,\n  \"hardware_threads\": %u,\n  \"rays_scale\": %g,\n",
                  opt.reps, std::thread::hardware_concurrency(), opt.raysScale);
    meta += head;

    triangleStudy(opt, triCsv, leakCsv, meta);
    closeCsv(triCsv, triPath);
    closeCsv(leakCsv, leakPath);
    quadraticStudy(opt, quadCsv, meta);
    closeCsv(quadCsv, quadPath);
    renderStudy(opt, renderCsv, meta);
    closeCsv(renderCsv, renderPath);

    char tail[128];
    std::snprintf(tail, sizeof tail, "  \"total_seconds\": %.1f\n}\n", secondsSince(start));
    meta += tail;
    const std::string metaPath = opt.outDir + "/accuracy.meta.json";
    std::ofstream m(metaPath);
    m << meta;
    m.close();
    if (!m) throw std::runtime_error("cannot write " + metaPath);
    std::printf("wrote %s, %s, %s, %s and %s in %.0f s\n", triPath.c_str(), leakPath.c_str(), quadPath.c_str(),
                renderPath.c_str(), metaPath.c_str(), secondsSince(start));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_accuracy_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
