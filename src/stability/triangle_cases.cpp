// Stability cases S1–S3: the triangle tests and Embree at shared edges, shared vertices and on
// closed meshes.
//
// S1 (shared-edge cracks). Per coordinate offset (0, 1e2, 1e4, 1e5 added to every coordinate),
// scenes of 4×4 quads on a grid of spacing 8 around (offset, offset, offset). Each quad has a
// random orientation (normal within 25° of +z), corners (±1 + j, ±1 + j) in its plane with
// j ∈ [−0.25, 0.25] per coordinate, rounded to float, and is split along its diagonal AC into ABC
// and ACD. A ray aims at float(A + s·(C − A)), s ∈ [0.1, 0.9], from float(target + L·w), L ∈ [2,
// 4], w uniform in the 40° cap around the quad's normal; its direction is float(target − origin).
// The rounded target lies a fraction of an ULP off the edge, so a ray is kept only when its line
// really crosses the quad: the four outer edges' Plücker products det(P − o, Q − o, d), in long
// double, share one sign (the quad is convex in projection; every product is of the order of the
// quad's area, far beyond rounding). A failure is a leak: neither triangle hit (Embree: no hit on
// this quad). "…/double-hits" rows count rays that hit both triangles (not a failure; it is what
// breaks closed-mesh parity).
//
// Each quad and its rays are traced in three vertex layouts (the same triangles and winding, only
// which vertex each triangle stores first): ABC+ACD (rows "offset=…"), ABC+CDA and ABC+DAC (rows
// "layout=… offset=…"). Embree's default test (Möller–Trumbore from v0 with e1 = v0 − v1,
// e2 = v2 − v0, R = (v0 − o) × d) computes the same float edge function, negated, in both
// triangles only when both store the same end of the shared edge as v0, as ABC+ACD does; with
// ABC+CDA the two v0 differ (R differs), with ABC+DAC the shared edge is ACD's v1–v2, tested as
// U + V ≤ |den|: both are rounded independently and can both miss.
//
// S2 (shared-vertex fans). Closed fans of n = 8 and 64 triangles around an apex: a cone tip with
// axis within 20° of +z, ring vertices at angles 2π(i + j)/n, j ∈ [−0.3, 0.3], radius [0.8, 1.2],
// [0.3, 0.6] below the apex, every triangle indexing the same apex and ring vertices. Rays aim
// exactly at the float apex from float(apex + L·w), L ∈ [2, 4], w in the 35° cap around the axis;
// the surface is a graph over the plane ⟂ the axis with slope ≤ 0.75 and each ray is steeper than
// 1.4, so every ray's line crosses the fan once, within rounding of the apex. Failure: no triangle
// of the fan hit. 4×4 fans per scene on a grid of spacing 10; same offsets as S1.
//
// S3 (closed-mesh parity). Icospheres (an icosahedron subdivided s = 1…6 times, every midpoint
// shared by the two triangles of its edge and projected to the unit sphere, rounded to float once),
// rays from uniform points in the ball of radius 0.9 in uniform directions. Every hit with t > 0
// is gathered by testing every triangle; sorted hits closer than kMergeUlps ULPs of t (in the
// method's precision) merge into one crossing. Failure: an even number of crossings (a leak gives
// 0, a double hit 2). worstError is the largest crossing count seen.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "embree_intersector.h"
#include "scene.h"
#include "stability_case.h"
#include "stability_util.h"
#include "triangle_tests.h"

namespace rt::stability {

namespace {

using glm::dvec3;
using glm::vec3;

constexpr int kMergeUlps = 4;  // S3: hits within this many ULPs of t are one crossing
constexpr double kOffsets[] = {0.0, 1e2, 1e4, 1e5};
constexpr const char* kOffsetNames[] = {"0", "1e2", "1e4", "1e5"};

struct TiltFrame {
  dvec3 u, v, n;
};

// A frame whose normal lies within maxTilt (radians) of +z, uniformly in the cap, random twist.
TiltFrame randomFrame(Rng& rng, double maxTilt) {
  const double cosTheta = rng.uniform(std::cos(maxTilt), 1.0),
               sinTheta = std::sqrt(1 - cosTheta * cosTheta);
  const double phi = rng.uniform(0, 2 * std::numbers::pi);
  const dvec3 n(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta);
  const double twist = rng.uniform(0, 2 * std::numbers::pi);
  const dvec3 helper = std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  const dvec3 a = glm::normalize(glm::cross(n, helper)), b = glm::cross(n, a);
  const dvec3 u = std::cos(twist) * a + std::sin(twist) * b;
  return {u, glm::cross(n, u), n};
}

// Uniform in the cap of half-angle maxAngle around f.n.
dvec3 capDirection(Rng& rng, const TiltFrame& f, double maxAngle) {
  const double cosTheta = rng.uniform(std::cos(maxAngle), 1.0),
               sinTheta = std::sqrt(1 - cosTheta * cosTheta);
  const double phi = rng.uniform(0, 2 * std::numbers::pi);
  return cosTheta * f.n + sinTheta * (std::cos(phi) * f.u + std::sin(phi) * f.v);
}

struct RayF {
  vec3 o, d;
};

template <class T>
using V3 = glm::vec<3, T>;

template <class T>
bool hits(TriangleTest m, const V3<T>& o, const V3<T>& d, const V3<T>& a, const V3<T>& b,
          const V3<T>& c) {
  return intersectTriangle<T>(m, o, d, a, b, c, T(0), std::numeric_limits<T>::infinity()).hit;
}

std::string precisionName(bool isDouble) { return isDouble ? "double" : "float"; }

Scene meshScene(const std::vector<vec3>& positions, const std::vector<glm::uvec3>& triangles) {
  Scene scene;
  scene.materials.resize(1);
  scene.materialNames.push_back("default");
  TriangleMesh mesh;
  mesh.name = "stability";
  for (const vec3& p : positions) mesh.positions.push_back(p);
  mesh.triangles = triangles;
  scene.meshes.push_back(std::move(mesh));
  return scene;
}

// Long-double Plücker product of the ray line with the edge p→q: det(p − o, q − o, d).
long double plucker(const vec3& p, const vec3& q, const vec3& o, const vec3& d) {
  const long double px = (long double)p.x - o.x, py = (long double)p.y - o.y,
                    pz = (long double)p.z - o.z;
  const long double qx = (long double)q.x - o.x, qy = (long double)q.y - o.y,
                    qz = (long double)q.z - o.z;
  return px * (qy * d.z - qz * d.y) - py * (qx * d.z - qz * d.x) + pz * (qx * d.y - qy * d.x);
}

// ---------------------------------------------------------------------------------------------
// S1

// The quad's two triangles as indices into (A, B, C, D); the parameter's prefix names the layout.
struct QuadLayout {
  const char* prefix;
  uint32_t first[3], second[3];
};
constexpr QuadLayout kQuadLayouts[] = {
    {"", {0, 1, 2}, {0, 2, 3}},                 // ABC+ACD: v0 = A in both, the shared edge at v0
    {"layout=ABC+CDA ", {0, 1, 2}, {2, 3, 0}},  // v0 = A and C: each v0 is a different end of it
    {"layout=ABC+DAC ", {0, 1, 2}, {3, 0, 2}},  // the shared edge is ACD's v1–v2, opposite its v0
};
constexpr size_t kLayouts = std::size(kQuadLayouts);

struct QuadScene {
  std::vector<vec3> positions;          // 4 per quad: A, B, C, D
  std::vector<std::vector<RayF>> rays;  // per quad
};

// Two triangles per quad in the layout's vertex order: quad q's are primitives 2q and 2q + 1.
std::vector<glm::uvec3> quadTriangles(size_t quads, const QuadLayout& l) {
  std::vector<glm::uvec3> t;
  for (uint32_t base = 0; base < 4 * quads; base += 4) {
    t.push_back({base + l.first[0], base + l.first[1], base + l.first[2]});
    t.push_back({base + l.second[0], base + l.second[1], base + l.second[2]});
  }
  return t;
}

QuadScene makeQuadScene(Rng& rng, double offset, int raysPerQuad, uint64_t& dropped) {
  QuadScene s;
  constexpr int kGrid = 4;
  constexpr double kSpacing = 8;
  for (int gy = 0; gy < kGrid; ++gy)
    for (int gx = 0; gx < kGrid; ++gx) {
      const dvec3 centre = dvec3(offset) + dvec3((gx - 1.5) * kSpacing, (gy - 1.5) * kSpacing, 0);
      const TiltFrame f = randomFrame(rng, 25 * std::numbers::pi / 180);
      const double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      vec3 q[4];
      for (int k = 0; k < 4; ++k) {
        const double x = corner[k][0] + rng.uniform(-0.25, 0.25),
                     y = corner[k][1] + rng.uniform(-0.25, 0.25);
        q[k] = narrow(centre + x * f.u + y * f.v);
      }
      for (const vec3& p : q) s.positions.push_back(p);
      std::vector<RayF> rays;
      rays.reserve(size_t(raysPerQuad));
      const dvec3 a = widen(q[0]), c = widen(q[2]);
      for (int r = 0; r < raysPerQuad; ++r) {
        const double t = rng.uniform(0.1, 0.9);
        const vec3 target = narrow(a + t * (c - a));
        const dvec3 w = capDirection(rng, f, 40 * std::numbers::pi / 180);
        const vec3 o = narrow(widen(target) + rng.uniform(2, 4) * w);
        const vec3 d = narrow(widen(target) - widen(o));
        // Keep the ray only when its line crosses the quad: all four outer edges on one side.
        long double pl[4];
        for (int k = 0; k < 4; ++k) pl[k] = plucker(q[k], q[(k + 1) % 4], o, d);
        const bool positive = pl[0] > 0 && pl[1] > 0 && pl[2] > 0 && pl[3] > 0;
        const bool negative = pl[0] < 0 && pl[1] < 0 && pl[2] < 0 && pl[3] < 0;
        if (positive || negative)
          rays.push_back({o, d});
        else
          ++dropped;
      }
      s.rays.push_back(std::move(rays));
    }
  return s;
}

}  // namespace

std::vector<Result> runSharedEdges(const Options& options) {
  const int scenes = options.quick ? 4 : 16;  // × 16 quads
  const int raysPerQuad = options.quick ? 1024 : 4096;
  std::vector<Result> results;
  Rng rng(options.seed * 0x51ull + 1);
  for (size_t oi = 0; oi < std::size(kOffsets); ++oi) {
    // Per layout × method × precision: leaks, double hits.
    constexpr size_t kTests = std::size(kTriangleTests);
    uint64_t leaks[kLayouts][kTests][2] = {}, doubles[kLayouts][kTests][2] = {},
             embreeLeaks[kLayouts][2] = {}, trials = 0, dropped = 0;
    for (int si = 0; si < scenes; ++si) {
      const QuadScene qs = makeQuadScene(rng, kOffsets[oi], raysPerQuad, dropped);
      trials += [&] {
        uint64_t n = 0;
        for (const auto& r : qs.rays) n += r.size();
        return n;
      }();
      for (size_t li = 0; li < kLayouts; ++li) {
        const QuadLayout& layout = kQuadLayouts[li];
        const Scene scene = meshScene(qs.positions, quadTriangles(qs.rays.size(), layout));
        const EmbreeIntersector embree[2] = {
            EmbreeIntersector(scene, EmbreeOptions{BuildQuality::Medium, false}),
            EmbreeIntersector(scene, EmbreeOptions{BuildQuality::Medium, true})};
        for (size_t qi = 0; qi < qs.rays.size(); ++qi) {
          const vec3* p = &qs.positions[4 * qi];
          const vec3 a1 = p[layout.first[0]], b1 = p[layout.first[1]], c1 = p[layout.first[2]];
          const vec3 a2 = p[layout.second[0]], b2 = p[layout.second[1]], c2 = p[layout.second[2]];
          const dvec3 a1d = widen(a1), b1d = widen(b1), c1d = widen(c1), a2d = widen(a2),
                      b2d = widen(b2), c2d = widen(c2);
          for (const RayF& ray : qs.rays[qi]) {
            const dvec3 od = widen(ray.o), dirD = widen(ray.d);
            for (size_t m = 0; m < kTests; ++m) {
              const TriangleTest test = kTriangleTests[m];
              const bool f1 = hits<float>(test, ray.o, ray.d, a1, b1, c1),
                         f2 = hits<float>(test, ray.o, ray.d, a2, b2, c2);
              const bool d1 = hits<double>(test, od, dirD, a1d, b1d, c1d),
                         d2 = hits<double>(test, od, dirD, a2d, b2d, c2d);
              leaks[li][m][0] += !f1 && !f2;
              doubles[li][m][0] += f1 && f2;
              leaks[li][m][1] += !d1 && !d2;
              doubles[li][m][1] += d1 && d2;
            }
            for (int e = 0; e < 2; ++e) {
              Hit hit;
              const bool found = embree[e].intersect(Ray{ray.o, ray.d}, hit);
              embreeLeaks[li][e] +=
                  !(found && hit.kind == ShapeKind::Triangle && hit.prim / 2 == qi);
            }
          }
        }
      }
    }
    const std::string kept =
        "; " + std::to_string(dropped) + " generated rays not crossing the quad dropped";
    for (size_t li = 0; li < kLayouts; ++li) {
      const std::string parameter =
          std::string(kQuadLayouts[li].prefix) + "offset=" + kOffsetNames[oi];
      for (size_t m = 0; m < kTests; ++m)
        for (int p = 0; p < 2; ++p) {
          const std::string name =
              std::string(triangleTestName(kTriangleTests[m])) + "/" + precisionName(p == 1);
          results.push_back({"S1", name, parameter, leaks[li][m][p], trials, 0.0,
                             "leak: neither triangle hit" + kept});
          results.push_back({"S1", name + "/double-hits", parameter, doubles[li][m][p], trials, 0.0,
                             "both triangles hit (not a leak; breaks parity)"});
        }
      results.push_back({"S1", "embree-default", parameter, embreeLeaks[li][0], trials, 0.0,
                         "leak: no hit on the quad" + kept});
      results.push_back({"S1", "embree-robust", parameter, embreeLeaks[li][1], trials, 0.0,
                         "leak: no hit on the quad" + kept});
    }
  }
  return results;
}

std::vector<Result> runSharedVertices(const Options& options) {
  const int scenes = options.quick ? 2 : 8;  // × 16 fans
  const int raysPerFan = options.quick ? 512 : 2048;
  constexpr int kGrid = 4;
  constexpr double kSpacing = 10;
  std::vector<Result> results;
  Rng rng(options.seed * 0x52ull + 2);
  for (int n : {8, 64}) {
    for (size_t oi = 0; oi < std::size(kOffsets); ++oi) {
      const std::string parameter = "n=" + std::to_string(n) + " offset=" + kOffsetNames[oi];
      constexpr size_t kTests = std::size(kTriangleTests);
      uint64_t leaks[kTests][2] = {}, embreeLeaks[2] = {}, trials = 0, exact = 0;
      for (int si = 0; si < scenes; ++si) {
        std::vector<vec3> positions;
        std::vector<glm::uvec3> triangles;
        std::vector<TiltFrame> frames;
        for (int gy = 0; gy < kGrid; ++gy)
          for (int gx = 0; gx < kGrid; ++gx) {
            const dvec3 centre =
                dvec3(kOffsets[oi]) + dvec3((gx - 1.5) * kSpacing, (gy - 1.5) * kSpacing, 0);
            const TiltFrame f = randomFrame(rng, 20 * std::numbers::pi / 180);
            frames.push_back(f);
            const dvec3 apex = centre + dvec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1),
                                              rng.uniform(-0.1, 0.1));
            const uint32_t base = uint32_t(positions.size());
            positions.push_back(narrow(apex));
            for (int i = 0; i < n; ++i) {
              const double phi = 2 * std::numbers::pi * (i + rng.uniform(-0.3, 0.3)) / n;
              const double r = rng.uniform(0.8, 1.2), h = rng.uniform(0.3, 0.6);
              positions.push_back(
                  narrow(apex - h * f.n + r * (std::cos(phi) * f.u + std::sin(phi) * f.v)));
            }
            for (int i = 0; i < n; ++i)
              triangles.push_back({base, base + 1 + uint32_t(i), base + 1 + uint32_t((i + 1) % n)});
          }
        const Scene scene = meshScene(positions, triangles);
        const EmbreeIntersector embree[2] = {
            EmbreeIntersector(scene, EmbreeOptions{BuildQuality::Medium, false}),
            EmbreeIntersector(scene, EmbreeOptions{BuildQuality::Medium, true})};
        std::vector<dvec3> positionsD;
        for (const vec3& p : positions) positionsD.push_back(widen(p));
        for (int fan = 0; fan < kGrid * kGrid; ++fan) {
          const uint32_t base = uint32_t(fan * (n + 1));
          const vec3 apex = positions[base];
          for (int r = 0; r < raysPerFan; ++r) {
            const dvec3 w = capDirection(rng, frames[size_t(fan)], 35 * std::numbers::pi / 180);
            const vec3 o = narrow(widen(apex) + rng.uniform(2, 4) * w);
            const vec3 d = narrow(widen(apex) - widen(o));
            const dvec3 od = widen(o), dd = widen(d);
            ++trials;
            exact += od + dd == widen(apex);  // the float direction is apex − o without rounding
            for (size_t m = 0; m < kTests; ++m) {
              bool anyF = false, anyD = false;
              for (int i = 0; i < n && !anyF; ++i) {
                const glm::uvec3& t = triangles[size_t(fan * n + i)];
                anyF = hits<float>(kTriangleTests[m], o, d, positions[t.x], positions[t.y],
                                   positions[t.z]);
              }
              for (int i = 0; i < n && !anyD; ++i) {
                const glm::uvec3& t = triangles[size_t(fan * n + i)];
                anyD = hits<double>(kTriangleTests[m], od, dd, positionsD[t.x], positionsD[t.y],
                                    positionsD[t.z]);
              }
              leaks[m][0] += !anyF;
              leaks[m][1] += !anyD;
            }
            for (int e = 0; e < 2; ++e) {
              Hit hit;
              const bool found = embree[e].intersect(Ray{o, d}, hit);
              embreeLeaks[e] += !(found && hit.kind == ShapeKind::Triangle &&
                                  hit.prim / uint32_t(n) == uint32_t(fan));
            }
          }
        }
      }
      const std::string exactNote =
          "; " + std::to_string(exact) + " rays with d = apex - o exactly";
      for (size_t m = 0; m < kTests; ++m)
        for (int p = 0; p < 2; ++p)
          results.push_back(
              {"S2", std::string(triangleTestName(kTriangleTests[m])) + "/" + precisionName(p == 1),
               parameter, leaks[m][p], trials, 0.0,
               "leak: no triangle of the fan hit" + exactNote});
      results.push_back({"S2", "embree-default", parameter, embreeLeaks[0], trials, 0.0,
                         "leak: no hit on the fan" + exactNote});
      results.push_back({"S2", "embree-robust", parameter, embreeLeaks[1], trials, 0.0,
                         "leak: no hit on the fan" + exactNote});
    }
  }
  return results;
}

namespace {

struct Icosphere {
  std::vector<vec3> positions;
  std::vector<glm::uvec3> triangles;
};

Icosphere makeIcosphere(int subdivisions) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<dvec3> p = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                          {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                          {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (dvec3& v : p) v = glm::normalize(v);
  std::vector<glm::uvec3> tris = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                  {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                  {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                  {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    const auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      p.push_back(glm::normalize(p[a] + p[b]));
      const uint32_t index = uint32_t(p.size() - 1);
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<glm::uvec3> next;
    next.reserve(tris.size() * 4);
    for (const glm::uvec3& t : tris) {
      const uint32_t ab = midpoint(t.x, t.y), bc = midpoint(t.y, t.z), ca = midpoint(t.z, t.x);
      next.push_back({t.x, ab, ca});
      next.push_back({t.y, bc, ab});
      next.push_back({t.z, ca, bc});
      next.push_back({ab, bc, ca});
    }
    tris = std::move(next);
  }
  Icosphere sphere;
  for (const dvec3& v : p) sphere.positions.push_back(narrow(v));
  sphere.triangles = std::move(tris);
  return sphere;
}

// Crossings along the ray: sorted hits, runs closer than kMergeUlps ULPs of t merged.
template <class T>
int countCrossings(std::vector<T>& ts) {
  std::sort(ts.begin(), ts.end());
  int crossings = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    const T ulp = std::nextafter(ts[i], std::numeric_limits<T>::infinity()) - ts[i];
    if (i == 0 || ts[i] - ts[i - 1] > T(kMergeUlps) * ulp) ++crossings;
  }
  return crossings;
}

}  // namespace

std::vector<Result> runClosedMeshParity(const Options& options) {
  // Rays per mesh: a budget of ray–triangle tests, at least a floor of rays.
  const double budget = options.quick ? 0x1.0p21 : 0x1.0p25;
  const size_t minRays = options.quick ? 256 : 2048;
  std::vector<Result> results;
  Rng rng(options.seed * 0x53ull + 3);
  struct Method {
    TriangleTest test;
    bool isDouble;
  };
  std::vector<Method> methods;
  for (TriangleTest t : kTriangleTests) methods.push_back({t, false});
  methods.push_back({TriangleTest::Watertight, true});
  for (int s = 1; s <= 6; ++s) {
    const Icosphere sphere = makeIcosphere(s);
    std::vector<dvec3> positionsD;
    for (const vec3& p : sphere.positions) positionsD.push_back(widen(p));
    const size_t rays = std::max(minRays, size_t(budget / double(sphere.triangles.size())));
    std::vector<uint64_t> failures(methods.size(), 0);
    std::vector<int> worst(methods.size(), 0);
    std::vector<float> tf;
    std::vector<double> td;
    for (size_t r = 0; r < rays; ++r) {
      dvec3 o, d;
      do o = dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 0.9;
      while (glm::dot(o, o) > 0.81);
      do d = dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      while (glm::dot(d, d) > 1 || glm::dot(d, d) < 1e-4);
      const vec3 of = narrow(o), df = narrow(glm::normalize(d));
      const dvec3 od = widen(of), dd = widen(df);
      for (size_t m = 0; m < methods.size(); ++m) {
        int crossings;
        if (methods[m].isDouble) {
          td.clear();
          for (const glm::uvec3& t : sphere.triangles) {
            const auto h = intersectTriangle<double>(methods[m].test, od, dd, positionsD[t.x],
                                                     positionsD[t.y], positionsD[t.z], 0.0,
                                                     std::numeric_limits<double>::infinity());
            if (h.hit) td.push_back(h.t);
          }
          crossings = countCrossings(td);
        } else {
          tf.clear();
          for (const glm::uvec3& t : sphere.triangles) {
            const auto h = intersectTriangle<float>(methods[m].test, of, df, sphere.positions[t.x],
                                                    sphere.positions[t.y], sphere.positions[t.z],
                                                    0.0f, std::numeric_limits<float>::infinity());
            if (h.hit) tf.push_back(h.t);
          }
          crossings = countCrossings(tf);
        }
        failures[m] += crossings % 2 == 0;
        worst[m] = std::max(worst[m], crossings);
      }
    }
    for (size_t m = 0; m < methods.size(); ++m)
      results.push_back({"S3",
                         std::string(triangleTestName(methods[m].test)) + "/" +
                             precisionName(methods[m].isDouble),
                         "subdiv=" + std::to_string(s), failures[m], uint64_t(rays),
                         double(worst[m]),
                         "even crossing count (hits merged within " + std::to_string(kMergeUlps) +
                             " ULP of t); worst = most crossings seen"});
  }
  return results;
}

}  // namespace rt::stability
