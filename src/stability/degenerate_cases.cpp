// Stability case S8: degenerate input.
//
// S8 (degenerate input). A mesh of 32 good triangles (a 4×4 grid of quads in z = 0) with, in front
// of it (z = 0.5), zero-area, collinear and duplicate-index triangles and triangles with a NaN,
// ±Inf or 1e30 vertex, passed through removeInvalidTriangles as the loaders do. Rendered (32×32,
// one point light) by Embree and by the naive watertight backend, filtered and unfiltered: failures
// are NaN or Inf pixels, hits on a dropped triangle, pixels whose first hit (kind, mesh, original
// triangle index) differs between the backends, and a warning that does not name the dropped count.
// At the routine level, every triangle test (float) against the degenerate triangles with rays
// aimed at their vertices and midpoints, intersectSphere and intersectCylinder with r = 0 and rays
// aimed at the centre or axis, and every intersect routine with zero-length and NaN ray directions:
// failures are hits and NaN t values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "box_intersect.h"
#include "camera.h"
#include "cylinder_intersect.h"
#include "embree_intersector.h"
#include "mesh_validation.h"
#include "naive_intersector.h"
#include "plane_intersect.h"
#include "renderer.h"
#include "scene.h"
#include "sphere_intersect.h"
#include "stability_case.h"
#include "stability_util.h"
#include "triangle_tests.h"

namespace rt::stability {

namespace {

using glm::dvec3;
using glm::vec3;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kFloatInfinity = std::numeric_limits<float>::infinity();

bool finite(const Color& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

// ---------------------------------------------------------------------------------------------
// S8

// The scene: one mesh, the `good` triangles first, then the degenerate ones.
struct DegenerateScene {
  Scene scene;
  std::vector<glm::uvec3> original;  // the mesh's triangles before filtering
  size_t good = 0;
};

DegenerateScene degenerateScene() {
  DegenerateScene out;
  Scene& s = out.scene;
  s.name = "degenerate";
  s.image.width = 32;
  s.image.height = 32;
  s.render.ambient = Color(0.1f);
  s.materials.push_back(Material{});
  s.camera.from = {0.1f, 0.2f, 4.0f};
  s.camera.to = {0.0f, 0.0f, 0.0f};
  s.camera.fovY = 40.0f;
  PointLight light;
  light.position = {1.0f, 2.0f, 3.0f};
  s.lights.push_back(light);
  TriangleMesh mesh;
  mesh.name = "degenerate";
  // Good: a 4×4 grid of quads over [−1, 1]² at z = 0 (vertex rows of 5).
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i)
      mesh.positions.push_back(vec3(-1.0f + 0.5f * float(i), -1.0f + 0.5f * float(j), 0.0f));
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t a = j * 5 + i, b = a + 1, c = a + 6, d = a + 5;
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  out.good = mesh.triangles.size();
  // Degenerate, at z = 0.5 in front of the grid.
  auto add = [&](vec3 p, vec3 q, vec3 r) {
    const uint32_t base = uint32_t(mesh.positions.size());
    mesh.positions.push_back(p);
    mesh.positions.push_back(q);
    mesh.positions.push_back(r);
    mesh.triangles.push_back({base, base + 1, base + 2});
  };
  const float z = 0.5f;
  add({0.25f, 0.25f, z}, {0.25f, 0.25f, z}, {0.25f, 0.25f, z});  // a point
  add({-0.5f, -0.5f, z}, {0.0f, 0.0f, z}, {0.5f, 0.5f, z});      // collinear
  // collinear, out of order
  add({-0.75f, 0.5f, z}, {0.25f, 0.5f, z}, {-0.25f, 0.5f, z});
  add({-0.5f, 0.25f, z}, {-0.5f, 0.25f, z}, {0.5f, -0.25f, z});         // two equal vertices
  add({-0.5f, -0.5f, z}, {kNaN, 0.0f, z}, {0.5f, -0.5f, z});            // a NaN coordinate
  add({-0.5f, -0.5f, z}, {0.5f, 0.5f, z}, {kFloatInfinity, 0.0f, z});   // +Inf
  add({-0.5f, 0.5f, z}, {0.5f, -0.5f, z}, {0.0f, -kFloatInfinity, z});  // −Inf
  add({-0.5f, -0.25f, z}, {0.5f, -0.25f, z}, {0.0f, 1e30f, z});         // beyond kMaxCoordinate
  add({kNaN, kNaN, kNaN}, {kNaN, kNaN, kNaN}, {kNaN, kNaN, kNaN});      // all NaN
  // Duplicate indices into the good grid: (a, a, b) and (a, b, a).
  mesh.triangles.push_back({6, 6, 12});
  mesh.triangles.push_back({7, 13, 7});
  out.original = mesh.triangles;
  s.meshes.push_back(std::move(mesh));
  return out;
}

// A hit as (kind, shape, original triangle index); ~0u for a miss.
struct HitId {
  int kind = 0;
  uint32_t shape = 0, prim = ~0u;
  bool operator==(const HitId&) const = default;
};

// The 1e30 triangle's position among the degenerate ones.
constexpr size_t k1e30Index = 7;

struct Render8 {
  uint64_t nonFinite = 0, droppedHits = 0, hugeHits = 0, pixels = 0;
  std::vector<HitId> ids;
};

// Renders the scene and traces its camera rays; `kept[i]` is the original index of triangle i.
Render8 render8(const Scene& scene, const Intersector& intersector,
                const std::vector<uint32_t>& kept, size_t good) {
  Render8 out;
  const RenderResult result = render(scene, intersector);
  for (const Color& c : result.image.pixels) out.nonFinite += finite(c) ? 0 : 1;
  out.pixels = result.image.pixels.size();
  const PinholeCamera camera(scene.camera, scene.image.width, scene.image.height);
  for (int y = 0; y < scene.image.height; ++y)
    for (int x = 0; x < scene.image.width; ++x) {
      const Ray ray = camera.ray(x + 0.5, y + 0.5);
      Hit hit;
      HitId id;
      if (intersector.intersect(ray, hit)) {
        id = {int(hit.kind), hit.shape,
              hit.kind == ShapeKind::Triangle ? kept[hit.prim] : hit.prim};
        if (hit.kind == ShapeKind::Triangle && id.prim >= good) {
          if (id.prim == good + k1e30Index)
            ++out.hugeHits;
          else
            ++out.droppedHits;
        }
        if (!std::isfinite(hit.t)) ++out.nonFinite;
      }
      out.ids.push_back(id);
    }
  return out;
}

struct FailureTally {
  uint64_t failures = 0, trials = 0;
  void add(bool failed) {
    ++trials;
    failures += failed ? 1 : 0;
  }
};

const QuadraticForm kForms[] = {QuadraticForm::Stable, QuadraticForm::Naive};
const char* const kFormNames[] = {"stable", "naive"};

// The scene filtered as the loaders filter it: the warning, and both backends' images and hits.
void degenerateScenes(const DegenerateScene& base, std::vector<Result>& results) {
  const size_t bad = base.original.size() - base.good;
  Scene filtered = base.scene;
  std::vector<std::string> warnings;
  removeInvalidTriangles(filtered.meshes[0], warnings);
  const size_t dropped = base.original.size() - filtered.meshes[0].triangles.size();
  const bool warned = warnings.size() == 1 &&
                      warnings[0].find("dropped " + std::to_string(bad) + " ") != std::string::npos;
  results.push_back({"S8", "removeInvalidTriangles", "warning",
                     (warned && dropped == bad) ? 0u : 1u, 1, double(dropped),
                     "the warning must name the " + std::to_string(bad) + " dropped triangles" +
                         (warnings.empty() ? std::string(" (no warning)") : ": " + warnings[0])});

  std::vector<uint32_t> keptFiltered, keptAll;
  for (const glm::uvec3& t : filtered.meshes[0].triangles)
    for (uint32_t i = 0; i < base.original.size(); ++i)
      if (base.original[i] == t) {
        keptFiltered.push_back(i);
        break;
      }
  for (uint32_t i = 0; i < base.original.size(); ++i) keptAll.push_back(i);

  // Backends on the filtered scene, and the naive one on the unfiltered scene too.
  const EmbreeIntersector embree(filtered);
  const NaiveIntersector naive(filtered);
  const NaiveIntersector naiveRaw(base.scene);
  const Render8 e = render8(filtered, embree, keptFiltered, base.good);
  const Render8 n = render8(filtered, naive, keptFiltered, base.good);
  const Render8 raw = render8(base.scene, naiveRaw, keptAll, base.good);
  auto disagreements = [](const Render8& a, const Render8& b) {
    uint64_t d = 0;
    for (size_t i = 0; i < a.ids.size(); ++i) d += a.ids[i] == b.ids[i] ? 0 : 1;
    return d;
  };
  const uint64_t px = e.pixels;
  for (auto [name, r] : {std::pair<const char*, const Render8*>{"embree", &e},
                         {"naive/watertight", &n},
                         {"naive/watertight/unfiltered", &raw}}) {
    results.push_back({"S8", name, "image", r->nonFinite, px, 0.0, "NaN or Inf pixel (or hit t)"});
    results.push_back({"S8", name, "dropped-hits", r->droppedHits, px, 0.0,
                       "first hit on a dropped degenerate triangle (" +
                           std::to_string(r->hugeHits) +
                           " pixels on the valid but dropped 1e30 triangle, not counted)"});
  }
  results.push_back({"S8", "embree", "hit-id-vs-naive", disagreements(e, n), px, 0.0,
                     "pixel whose first hit differs from naive/watertight's"});
}

// Every triangle test on the degenerate triangles, rays aimed at their points.
void degenerateTriangleRays(Rng& rng, const Options& options, const DegenerateScene& base,
                            std::vector<Result>& results) {
  const int raysPerPoint = options.quick ? 20 : 500;
  const TriangleMesh& rawMesh = base.scene.meshes[0];
  // Kinds of the degenerate triangles, in the order degenerateScene adds them. The 1e30 one is a
  // proper triangle (dropped because Embree would drop it silently): only a NaN t fails there.
  const char* kinds[] = {
      "point", "collinear", "collinear",       "duplicate-vertex", "nan", "inf", "inf",
      "1e30",  "nan",       "duplicate-index", "duplicate-index"};
  const std::string kindOrder[] = {
      "point", "collinear", "duplicate-vertex", "duplicate-index", "nan", "inf", "1e30"};
  for (TriangleTest method : kTriangleTests) {
    for (const std::string& kind : kindOrder) {
      FailureTally tally;
      for (size_t i = base.good; i < base.original.size(); ++i) {
        if (kind != kinds[i - base.good]) continue;
        const glm::uvec3 tri = base.original[i];
        const vec3 a = rawMesh.positions[tri.x], b = rawMesh.positions[tri.y],
                   c = rawMesh.positions[tri.z];
        const vec3 targets[] = {
            a, b, c, 0.5f * (a + b), 0.5f * (b + c), 0.5f * (c + a), (a + b + c) / 3.0f};
        for (const vec3& target : targets)
          for (int k = 0; k < raysPerPoint; ++k) {
            const dvec3 w = rng.unitVector();
            const vec3 o = narrow(dvec3(0.0, 0.0, 0.5) + rng.uniform(1.0, 3.0) * w);
            const vec3 d = (kind == "1e30" ? vec3(0.0f, 0.0f, 0.5f) : target) - o;
            const TriangleHit<float> h =
                intersectTriangle(method, o, d, a, b, c, 0.0f, kFloatInfinity);
            const bool nan = h.hit && (std::isnan(h.t) || std::isnan(h.u) || std::isnan(h.v));
            tally.add(kind == "1e30" ? nan : (h.hit || nan));
          }
      }
      results.push_back(
          {"S8", std::string(triangleTestName(method)) + "/float", "triangle=" + kind,
           tally.failures, tally.trials, 0.0,
           kind == "1e30"
               ? "NaN t, u or v on a triangle with a 1e30 vertex (hits allowed)"
               : "hit on a degenerate triangle, rays aimed at its vertices and midpoints"});
    }
  }
}

// Zero-radius spheres and cylinders, rays aimed at the centre or a point of the axis.
void zeroRadiusQuadrics(Rng& rng, const Options& options, std::vector<Result>& results) {
  const int zeroRays = options.quick ? 2000 : 100000;
  for (int f = 0; f < 2; ++f) {
    FailureTally sphere, cylinder[2];
    uint64_t nans = 0;
    for (int k = 0; k < zeroRays; ++k) {
      const vec3 centre = narrow(dvec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
      const vec3 o = narrow(widen(centre) + rng.uniform(0.5, 5.0) * rng.unitVector());
      const vec3 d = centre - o;
      const SphereRoots<float> s =
          intersectSphere(o, d, centre, 0.0f, 0.0f, kFloatInfinity, kForms[f]);
      for (int r = 0; r < s.count; ++r) nans += std::isnan(s.t[r]) ? 1 : 0;
      sphere.add(s.count > 0);
      const vec3 top = narrow(widen(centre) + rng.uniform(0.5, 2.0) * rng.unitVector());
      const vec3 onAxis =
          narrow(widen(centre) + rng.uniform(0.0, 1.0) * (widen(top) - widen(centre)));
      const vec3 d2 = onAxis - o;
      for (int caps = 0; caps < 2; ++caps) {
        const CylinderHits<float> c =
            intersectCylinder(o, d2, centre, top, 0.0f, caps == 1, 0.0f, kFloatInfinity, kForms[f]);
        for (int r = 0; r < c.count; ++r) nans += std::isnan(c.t[r]) ? 1 : 0;
        cylinder[caps].add(c.count > 0);
      }
    }
    results.push_back({"S8", std::string("intersectSphere/") + kFormNames[f], "r=0",
                       sphere.failures, sphere.trials, 0.0,
                       "hit on a zero-radius sphere (ray through its centre)"});
    results.push_back({"S8", std::string("intersectCylinder/") + kFormNames[f], "r=0/open",
                       cylinder[0].failures, cylinder[0].trials, 0.0,
                       "hit on a zero-radius tube (ray through its axis)"});
    results.push_back({"S8", std::string("intersectCylinder/") + kFormNames[f], "r=0/capped",
                       cylinder[1].failures, cylinder[1].trials, 0.0,
                       "hit on a zero-radius capped cylinder (ray through its axis)"});
    results.push_back({"S8", std::string("intersectSphere+Cylinder/") + kFormNames[f], "r=0/nan",
                       nans, sphere.trials + cylinder[0].trials + cylinder[1].trials, 0.0,
                       "NaN t reported"});
  }
}

// Zero-length and NaN directions through every routine, from random origins near the shapes.
void directionlessRays(Rng& rng, const Options& options, std::vector<Result>& results) {
  const int dirRays = options.quick ? 500 : 20000;
  const vec3 directions[] = {vec3(0.0f), vec3(-0.0f, 0.0f, -0.0f), vec3(kNaN),
                             vec3(kNaN, 0.0f, 1.0f), vec3(0.0f, kNaN, -1.0f)};
  const char* directionNames[] = {"d=0", "d=-0", "d=NaN", "d=(NaN,0,1)", "d=(0,NaN,-1)"};
  for (size_t di = 0; di < std::size(directions); ++di) {
    const vec3 d = directions[di];
    std::vector<std::pair<std::string, FailureTally>> tallies;
    auto tally = [&](const std::string& name) -> FailureTally& {
      for (auto& [n2, t] : tallies)
        if (n2 == name) return t;
      tallies.push_back({name, FailureTally{}});
      return tallies.back().second;
    };
    for (int k = 0; k < dirRays; ++k) {
      const vec3 o =
          narrow(dvec3(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)));
      const vec3 a(-1, -1, 0), b(1, -1, 0.2f), c(0, 1, -0.1f);
      for (TriangleTest method : kTriangleTests) {
        const TriangleHit<float> h = intersectTriangle(method, o, d, a, b, c, 0.0f, kFloatInfinity);
        tally(std::string(triangleTestName(method)) + "/float").add(h.hit);
      }
      for (int f = 0; f < 2; ++f) {
        const SphereRoots<float> s =
            intersectSphere(o, d, vec3(0.1f, 0.0f, 0.0f), 1.0f, 0.0f, kFloatInfinity, kForms[f]);
        tally(std::string("intersectSphere/") + kFormNames[f]).add(s.count > 0);
        for (int caps = 0; caps < 2; ++caps) {
          const CylinderHits<float> cy =
              intersectCylinder(o, d, vec3(0, -1, 0), vec3(0, 1, 0), 0.8f, caps == 1, 0.0f,
                                kFloatInfinity, kForms[f]);
          tally(std::string("intersectCylinder/") + kFormNames[f] + (caps ? "/capped" : "/open"))
              .add(cy.count > 0);
        }
      }
      const BoxHits<float> bx = intersectBox(o, d, vec3(-1.0f), vec3(1.0f), 0.0f, kFloatInfinity);
      tally("intersectBox").add(bx.count > 0);
      Plane plane;
      plane.point = vec3(0.0f, 0.3f, 0.0f);
      const double tp = intersectPlane(plane, o, d, kFloatInfinity);
      tally("intersectPlane").add(tp > 0.0 || std::isnan(tp));
    }
    for (auto& [name, t] : tallies)
      results.push_back(
          {"S8", name, directionNames[di], t.failures, t.trials, 0.0,
           "hit (or NaN t) for a ray with no direction; origins inside and around the shape"});
  }
}

}  // namespace

std::vector<Result> runDegenerateInput(const Options& options) {
  std::vector<Result> results;
  Rng rng(options.seed * 0x8a5cd789635d2dffull + 8);  // one sequence, in this order
  const DegenerateScene base = degenerateScene();
  degenerateScenes(base, results);
  degenerateTriangleRays(rng, options, base, results);
  zeroRadiusQuadrics(rng, options, results);
  directionlessRays(rng, options, results);
  return results;
}

}  // namespace rt::stability
