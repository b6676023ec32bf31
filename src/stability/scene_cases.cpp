// Stability cases S10 and S11: analytic radiance, backend agreement.
//
// S10 (analytic radiance). A diffuse plane y = 0 under a point light at height h with
// f_att = 1/(a + b·d + c·d²) (clamped to 1 as the shader does), seen straight down by a 1-pixel
// camera (the ray is exact, so the point is known) and by a 5×5 camera whose rays are intersected
// with the plane in long double: each pixel must equal k_d·I·cosθ·f_att(d). A diffuse sphere seen
// from its centre with the light there: every pixel must equal k_d·I·f_att(r). Heights and radii up
// to 1e6. Failure: relative error above 1e-5 in any channel.
//
// S11 (backend agreement). A displaced sphere of 20448 triangles (a latitude-longitude grid with
// pole fans, radius 1 + 0.08·sin 5x·sin 7y·sin 3z, rounded to float once) hit by rays from distance
// 3–5, aimed at a uniform point of a random triangle (half the rays) or at a point of one of its
// edges (the other half), through Embree default, Embree robust and the naive watertight float
// test. A ray is kept when the surface it hits (by the naive test) is more than 1e-2 rad from
// parallel to it. Failures against naive watertight: a different primitive (or a miss) except where
// the ray passes within 2 float ULPs of an edge of either triangle ("…/edge" rows count those), and
// a relative t difference above 1e-5. "…/leaks" rows count misses of the closed mesh.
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
using LD = long double;
using L3 = glm::vec<3, long double>;
constexpr float kInf = std::numeric_limits<float>::infinity();

std::string sci(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// S10

namespace {

LD attenuationRef(const glm::vec3& abc, LD d) {
  const LD denominator = LD(abc.x) + LD(abc.y) * d + LD(abc.z) * d * d;
  return denominator <= 1 ? LD(1) : 1 / denominator;
}

LD relativeError(const Color& got, const L3& want) {
  LD worst = 0;
  for (int i = 0; i < 3; ++i) {
    const LD g = LD(got[i]);
    const LD e = want[i] == 0 ? std::abs(g) : std::abs(g - want[i]) / std::abs(want[i]);
    worst = std::isnan(e) ? std::numeric_limits<LD>::infinity() : std::max(worst, e);
  }
  return worst;
}

struct RadianceScene {
  Scene scene;
  std::vector<L3> expected;  // per pixel
};

const Color kKd(0.8f, 0.5f, 0.3f);
const Color kIntensity(1.0f, 2.0f, 0.5f);

Scene baseScene(int w, int h) {
  Scene s;
  s.name = "radiance";
  s.image.width = w;
  s.image.height = h;
  s.render.maxDepth = 1;
  Material m;
  m.diffuse = kKd;
  m.specular = Color(0.0f);
  s.materials.push_back(m);
  return s;
}

// One S10 scene and the long-double radiance expected at each of its pixels.
struct AnalyticRun {
  std::string parameter;
  Scene scene;
  std::vector<L3> expected;
};

// The attenuation coefficients (a, b, c) every S10 scene is rendered with.
const glm::vec3 kAttenuations[] = {{1, 0, 0},        {1, 0.5f, 0}, {0, 0, 1},
                                   {1, 0.1f, 0.01f}, {0.5f, 2, 3}, {0, 1e-6f, 1e-12f}};

std::string attenuationName(const glm::vec3& abc) {
  return "abc=" + sci(abc.x) + "," + sci(abc.y) + "," + sci(abc.z);
}

// k_d·I times f, per channel, in long double.
L3 diffuseRadiance(LD f) {
  return L3(LD(kKd.x) * kIntensity.x, LD(kKd.y) * kIntensity.y, LD(kKd.z) * kIntensity.z) * f;
}

// Plane y = 0 under a point light at height h, offset sideways by up to h.
void addPlaneRuns(Rng& rng, int placements, std::vector<AnalyticRun>& runs) {
  const double heights[] = {0.5, 1, 10, 1e3, 1e6};
  for (double h : heights) {
    for (const glm::vec3& abc : kAttenuations) {
      for (int cam = 0; cam < 2; ++cam) {
        const int w = cam == 0 ? 1 : 5;
        AnalyticRun run{
            "plane/h=" + sci(h) + "/" + attenuationName(abc) + (cam == 0 ? "/1px" : "/5x5"),
            baseScene(w, w),
            {}};
        Plane plane;
        run.scene.planes.push_back(plane);
        for (int p = 0; p < placements; ++p) {
          AnalyticRun r = run;
          const vec3 target = narrow(dvec3(rng.uniform(-2, 2), 0.0, rng.uniform(-2, 2)));
          r.scene.camera.from = target + vec3(0.0f, float(std::min(h, 10.0) * 0.5 + 0.25), 0.0f);
          r.scene.camera.to = target;
          r.scene.camera.up = {0, 0, 1};
          r.scene.camera.fovY = 30.0f;
          PointLight light;
          light.position = narrow(widen(target) + dvec3(rng.uniform(-h, h), h, rng.uniform(-h, h)));
          light.intensity = kIntensity;
          light.attenuation = abc;
          r.scene.lights.push_back(light);
          const PinholeCamera camera(r.scene.camera, w, w);
          for (int y = 0; y < w; ++y)
            for (int x = 0; x < w; ++x) {
              const Ray ray = camera.ray(x + 0.5, y + 0.5);
              const L3 o(ray.origin.x, ray.origin.y, ray.origin.z),
                  d(ray.direction.x, ray.direction.y, ray.direction.z);
              const L3 q = o + (-o.y / d.y) * d;
              const L3 toLight = L3(light.position.x, light.position.y, light.position.z) - q;
              const LD dist = std::sqrt(glm::dot(toLight, toLight));
              const LD cosine = toLight.y / dist;
              const LD f = attenuationRef(abc, dist) * cosine;
              r.expected.push_back(diffuseRadiance(f));
            }
          runs.push_back(std::move(r));
        }
      }
    }
  }
}

// A sphere seen from its centre, the light there.
void addSphereRuns(Rng& rng, int placements, std::vector<AnalyticRun>& runs) {
  const double radii[] = {0.01, 1, 100, 1e4, 1e6};
  for (double radius : radii) {
    for (const glm::vec3& abc : kAttenuations) {
      for (int p = 0; p < placements; ++p) {
        AnalyticRun r{"sphere/r=" + sci(radius) + "/" + attenuationName(abc), baseScene(6, 6), {}};
        Sphere sphere;
        sphere.center = vec3(0.5f, -0.25f, 0.75f);
        sphere.radius = float(radius);
        r.scene.spheres.push_back(sphere);
        r.scene.camera.from = sphere.center;
        r.scene.camera.to = narrow(widen(sphere.center) + rng.unitVector());
        r.scene.camera.up = narrow(rng.unitVector());
        r.scene.camera.fovY = 90.0f;
        PointLight light;
        light.position = sphere.center;
        light.intensity = kIntensity;
        light.attenuation = abc;
        r.scene.lights.push_back(light);
        const LD f = attenuationRef(abc, LD(sphere.radius));
        r.expected.assign(36, diffuseRadiance(f));
        runs.push_back(std::move(r));
      }
    }
  }
}

}  // namespace

std::vector<Result> runAnalyticRadiance(const Options& options) {
  std::vector<Result> results;
  Rng rng(options.seed * 0x2545f4914f6cdd1dull + 10);
  constexpr double kTolerance = 1e-5;
  const int placements = options.quick ? 4 : 40;
  std::vector<AnalyticRun> runs;
  addPlaneRuns(rng, placements, runs);
  addSphereRuns(rng, placements, runs);

  // Group rows by parameter with the camera-shape suffix folded into the parameter.
  struct Row {
    std::string parameter;
    uint64_t failures[2] = {0, 0}, trials[2] = {0, 0};
    double worst[2] = {0, 0};
  };
  std::vector<Row> rows;
  for (const AnalyticRun& run : runs) {
    if (rows.empty() || rows.back().parameter != run.parameter) rows.push_back({run.parameter});
    Row& row = rows.back();
    const EmbreeIntersector embree(run.scene);
    const NaiveIntersector naive(run.scene);
    const Intersector* backends[2] = {&embree, &naive};
    for (int b = 0; b < 2; ++b) {
      const RenderResult result = render(run.scene, *backends[b]);
      for (size_t i = 0; i < result.image.pixels.size(); ++i) {
        const LD e = relativeError(result.image.pixels[i], run.expected[i]);
        ++row.trials[b];
        row.failures[b] += e > kTolerance ? 1 : 0;
        row.worst[b] = std::max(row.worst[b], double(e));
      }
    }
  }
  const char* names[2] = {"embree", "naive"};
  for (const Row& row : rows)
    for (int b = 0; b < 2; ++b)
      results.push_back(
          {"S10", names[b], row.parameter, row.failures[b], row.trials[b], row.worst[b],
           "pixel off the closed form k_d·I·cosθ·f_att(d) by more than 1e-5 relative"});
  return results;
}

// ---------------------------------------------------------------------------------------------
// S11

namespace {

// A displaced latitude-longitude sphere: rings 1..n−1, m vertices each, plus the two poles.
TriangleMesh displacedSphere(int n, int m) {
  TriangleMesh mesh;
  mesh.name = "displaced-sphere";
  auto displaced = [](dvec3 u) {
    const double r = 1.0 + 0.08 * std::sin(5 * u.x) * std::sin(7 * u.y) * std::sin(3 * u.z);
    return narrow(r * u);
  };
  mesh.positions.push_back(displaced({0, 0, 1}));
  for (int i = 1; i < n; ++i) {
    const double theta = std::numbers::pi * i / n;
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * std::numbers::pi * j / m;
      mesh.positions.push_back(displaced(
          {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)}));
    }
  }
  mesh.positions.push_back(displaced({0, 0, -1}));
  const uint32_t south = uint32_t(1 + (n - 1) * m);
  auto at = [m](int ring, int j) { return uint32_t(1 + (ring - 1) * m + (j % m)); };
  for (int j = 0; j < m; ++j) mesh.triangles.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i + 1 < n; ++i)
    for (int j = 0; j < m; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  for (int j = 0; j < m; ++j) mesh.triangles.push_back({south, at(n - 1, j + 1), at(n - 1, j)});
  return mesh;
}

// Whether the ray passes within 2 float ULPs of an edge (or a vertex) of triangle (a, b, c),
// measured where both the watertight and Embree's Plücker tests decide: perpendicular to the ray,
// with the vertices taken relative to the origin (each backend rounds v − o, and its edge
// functions are 2-D cross products of those projected coordinates). The ULP is that of the
// largest |v − o| component. Measuring in the triangle's plane instead inflates the distance by
// up to 1/sinθ for a ray at angle θ to the plane, so near-grazing rays within a fraction of an
// ULP of an edge were counted as far from it.
bool nearEdge(const dvec3& o, const dvec3& d, const dvec3& a, const dvec3& b, const dvec3& c) {
  const dvec3 v[3] = {a - o, b - o, c - o};
  double big = 0.0;
  for (const dvec3& p : v) big = std::max({big, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  const float fb = float(big);
  const double ulp = double(std::nextafter(fb, kInf)) - double(fb);
  const dvec3 dn = glm::normalize(d);
  dvec3 w[3];
  for (int k = 0; k < 3; ++k) w[k] = v[k] - glm::dot(v[k], dn) * dn;  // projected along the ray
  for (int e = 0; e < 3; ++e) {
    const dvec3 p = w[e], q = w[(e + 1) % 3], pq = q - p;
    const double len2 = glm::dot(pq, pq);
    const double s = len2 > 0.0 ? std::clamp(-glm::dot(p, pq) / len2, 0.0, 1.0) : 0.0;
    // distance from the ray to the edge segment
    if (glm::length(p + s * pq) <= 2.0 * ulp) return true;
  }
  return false;
}

// A backend's disagreements with naive/watertight on the rays S11 keeps.
struct AgreementTally {
  uint64_t failures = 0, edge = 0, leaks = 0, tDiff = 0;
  double worst = 0;
  std::vector<std::string> edgeExamples;
};

dvec3 vertexOf(const TriangleMesh& mesh, uint32_t tri, int k) {
  return widen(mesh.positions[mesh.triangles[tri][k]]);
}

// The sine of the angle between triangle `tri` and the direction d.
double sineTo(const TriangleMesh& mesh, uint32_t tri, const dvec3& d) {
  const dvec3 a = vertexOf(mesh, tri, 0);
  const dvec3 n = glm::cross(vertexOf(mesh, tri, 1) - a, vertexOf(mesh, tri, 2) - a);
  return std::abs(glm::dot(n, d)) / (glm::length(n) * glm::length(d));
}

// The point a ray aims at: uniform in the triangle (interior), or on one of its edges.
dvec3 aimPoint(Rng& rng, bool interior, const dvec3& a, const dvec3& b, const dvec3& c) {
  if (interior) {
    double u = rng.uniform(), v = rng.uniform();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    return a + u * (b - a) + v * (c - a);
  }
  const int e = int(rng.next() % 3);
  const dvec3 p = e == 0 ? a : e == 1 ? b : c, q = e == 0 ? b : e == 1 ? c : a;
  return p + rng.uniform(0.05, 0.95) * (q - p);
}

// One kept ray through one backend, against the naive hit `ref`.
void compareWithNaive(const Intersector& backend, const char* name, const Ray& ray, const Hit& ref,
                      const TriangleMesh& mesh, AgreementTally& t) {
  const dvec3 od = widen(ray.origin), dd = widen(ray.direction);
  Hit hit;
  const bool found = backend.intersect(ray, hit);
  if (!found) ++t.leaks;
  if (!found || hit.prim != ref.prim) {
    // A different primitive (or a miss) is allowed only at an edge; then t is not compared
    // either: a ray grazing a ridge within an ULP of its edge may clip the two triangles
    // there or slip past both to a farther surface, and either is a correct rounding.
    const auto near = [&](uint32_t tri) {
      return nearEdge(od, dd, vertexOf(mesh, tri, 0), vertexOf(mesh, tri, 1),
                      vertexOf(mesh, tri, 2));
    };
    if (!(near(ref.prim) || (found && near(hit.prim)))) {
      ++t.failures;
      return;
    }
    ++t.edge;
    if (t.edgeExamples.size() < 3) {
      char buffer[160];
      std::snprintf(buffer, sizeof buffer,
                    " [o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g) naive=%u %s=%s]", ray.origin.x,
                    ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z,
                    ref.prim, name, found ? std::to_string(hit.prim).c_str() : "miss");
      t.edgeExamples.push_back(buffer);
    }
    return;
  }
  const double rel = std::abs(double(hit.t) - double(ref.t)) / double(ref.t);
  t.worst = std::max(t.worst, rel);
  if (!(rel <= 1e-5)) ++t.tDiff, ++t.failures;
}

void addAgreementRows(const std::string& name, const AgreementTally& t, uint64_t kept,
                      const std::string& counts, std::vector<Result>& results) {
  results.push_back({"S11", name, "vs-naive/watertight", t.failures, kept, t.worst,
                     "different primitive away from edges, or relative t difference > 1e-5 (" +
                         std::to_string(t.tDiff) + ")" + counts});
  std::string examples;
  for (const std::string& e : t.edgeExamples) examples += e;
  results.push_back(
      {"S11", name + "/edge", "vs-naive/watertight", t.edge, kept, 0.0,
       "different primitive (or a miss) within 2 ULP of an edge, not a failure" + examples});
  results.push_back({"S11", name + "/leaks", "vs-naive/watertight", t.leaks, kept, 0.0,
                     "miss of the closed mesh where naive/watertight hits"});
}

}  // namespace

std::vector<Result> runBackendAgreement(const Options& options) {
  std::vector<Result> results;
  Rng rng(options.seed * 0x9e3779b97f4a7c15ull + 11);
  Scene scene;
  scene.name = "displaced-sphere";
  scene.materials.push_back(Material{});
  scene.meshes.push_back(displacedSphere(72, 144));
  const TriangleMesh& mesh = scene.meshes[0];
  const uint64_t rays = options.quick ? 4000 : 100000;
  const double minSine = std::sin(1e-2);

  const EmbreeIntersector embreeDefault(scene, EmbreeOptions{.robust = false});
  const EmbreeIntersector embreeRobust(scene, EmbreeOptions{.robust = true});
  const NaiveIntersector naive(scene);
  const Intersector* backends[2] = {&embreeDefault, &embreeRobust};
  const char* names[2] = {"embree-default", "embree-robust"};
  AgreementTally tally[2];
  uint64_t kept = 0, grazing = 0, naiveLeaks = 0, naiveEdgeMisses = 0, interiorAimed = 0;
  for (uint64_t i = 0; i < rays; ++i) {
    const uint32_t tri = uint32_t(rng.next() % mesh.triangles.size());
    const dvec3 target = aimPoint(rng, i % 2 == 0, vertexOf(mesh, tri, 0), vertexOf(mesh, tri, 1),
                                  vertexOf(mesh, tri, 2));
    const vec3 o = narrow(rng.uniform(3.0, 5.0) * rng.unitVector());
    Ray ray;
    ray.origin = o;
    ray.direction = narrow(target - widen(o));
    const dvec3 dd = widen(ray.direction);
    if (sineTo(mesh, tri, dd) <= minSine) {  // aimed at a triangle seen edge-on: a silhouette ray
      ++grazing;
      continue;
    }
    interiorAimed += i % 2 == 0;
    Hit ref;
    if (!naive.intersect(ray, ref)) {
      // A ray aimed at an interior point of a closed mesh must hit it. One aimed at an edge may
      // touch the surface only there, where the edge is on the silhouette (its two triangles face
      // opposite ways along the ray): a miss then is no leak, so those are kept apart.
      if (i % 2 == 0)
        ++naiveLeaks;
      else
        ++naiveEdgeMisses;
      continue;
    }
    if (sineTo(mesh, ref.prim, dd) <= minSine) {
      ++grazing;
      continue;
    }
    ++kept;
    for (int bi = 0; bi < 2; ++bi)
      compareWithNaive(*backends[bi], names[bi], ray, ref, mesh, tally[bi]);
  }
  const std::string counts = " (" + std::to_string(kept) + " of " + std::to_string(rays) +
                             " rays kept, " + std::to_string(grazing) + " grazing dropped, " +
                             std::to_string(naiveLeaks + naiveEdgeMisses) +
                             " naive misses dropped)";
  for (int bi = 0; bi < 2; ++bi) addAgreementRows(names[bi], tally[bi], kept, counts, results);
  results.push_back({"S11", "naive/watertight/leaks", "closed-mesh interior-aimed", naiveLeaks,
                     interiorAimed, 0.0,
                     "miss of the closed mesh by a ray aimed at an interior point of a triangle"});
  results.push_back(
      {"S11", "naive/watertight/edge-misses", "closed-mesh edge-aimed", naiveEdgeMisses,
       rays - interiorAimed, 0.0,
       "miss by a ray aimed at an edge: the edge can be on the silhouette, where touching nothing "
       "else is legitimate; not a failure"});
  return results;
}

}  // namespace rt::stability
