// Stability case S13: closed surfaces left nearly tangentially. A shadow ray spawned from a hit on
// the inside of a sphere or a capped cylinder must find its exit crossing (else an outside light
// lights the inside); one spawned from the outside, moving away, must find nothing (else the
// surface shadows itself). The hit points, their error bounds and the spawned origins come from
// the renderer's own code (analyticSurface, offsetRayOrigin); the references are computed in long
// double from the same float rays.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "analytic_shapes.h"
#include "cylinder_intersect.h"
#include "float_error.h"
#include "long_double_refs.h"
#include "quadratic_form.h"
#include "scene.h"
#include "sphere_intersect.h"
#include "stability_case.h"

namespace rt::stability {
namespace {

struct ClosedMethod {
  const char* name;
  QuadraticForm form;
  bool useDouble;
};
constexpr ClosedMethod kClosedMethods[] = {{"stable/float", QuadraticForm::Stable, false},
                                           {"naive/float", QuadraticForm::Naive, false},
                                           {"stable/double", QuadraticForm::Stable, true},
                                           {"naive/double", QuadraticForm::Naive, true}};
constexpr int kClosedMethodCount = 4;
constexpr int kClosedBands = 7;  // sin θ in [1e-k, 1e-(k−1)) for k = 1 … 7
constexpr float kClosedRadius = 6.0f;
constexpr double kLightDistance = 20.0;  // from the hit point: outside either shape
constexpr float kClosedFar = std::numeric_limits<float>::infinity();

// One spawned shadow ray (origin, the vector to the light, reached at t = 1) and whether the
// long double reference crosses the surface in (0, 1).
struct ShadowTrial {
  F3 o, d;
  bool crosses = false;
  LD tRef = 0;
};

struct ClosedTally {
  uint64_t failures = 0, trials = 0, missedExits = 0, falseHits = 0;
  double worst = 0;
  void add(bool hit, double t, const ShadowTrial& trial) {
    ++trials;
    if (hit != trial.crosses) {
      ++failures;
      ++(hit ? falseHits : missedExits);
    } else if (hit) {
      worst = std::max(worst, double(std::abs((LD(t) - trial.tRef) / trial.tRef)));
    }
  }
  std::string note(bool inside) const {
    return std::string(inside ? "shadow ray from the inside must cross the surface"
                              : "shadow ray from the outside, moving away, must not") +
           "; " + count("missed-exits", missedExits) + " " + count("false-hits", falseHits) +
           "; worstError = relative error of the crossing's t";
  }
};

// The direction at angle θ (sin θ = sine) to the tangent plane of the unit normal n, into the
// surface (inside) or away from it, along a random tangent.
D3 tangentialDirection(EngineRng& rng, const D3& n, double sine, bool inside) {
  const D3 tangent = rng.perpendicularTo(n);
  const double cosine = std::sqrt(1.0 - sine * sine);
  return cosine * tangent + (inside ? -sine : sine) * n;
}

// The renderer's shadow ray from a surface point toward a light kLightDistance away along w.
template <class Shape>
ShadowTrial spawnShadow(const Shape& shape, const F3& camera, const F3& toHit, float t,
                        uint8_t part, EngineRng& rng, double sine, bool inside) {
  const Scene scene;
  const AnalyticSurface s = analyticSurface(shape, scene, camera, toHit, t, part);
  const D3 w = tangentialDirection(rng, s.nExact, sine, inside);
  const F3 target = narrow(widen(s.p) + kLightDistance * w);
  ShadowTrial trial;
  trial.o = offsetRayOrigin(s.p, s.pError, s.n, glm::normalize(target - s.p));
  trial.d = target - trial.o;
  return trial;
}

// A camera ray to the exact surface point p with outward normal n: from inside, or from outside
// within 60° of the normal.
void cameraRay(EngineRng& rng, const D3& p, const D3& n, bool inside, F3& o, F3& d) {
  const D3 aside = rng.perpendicularTo(n);
  const D3 from = inside ? p - double(kClosedRadius) * (n + 0.5 * aside)
                         : p + double(kClosedRadius) * (n + 0.5 * aside);
  o = narrow(from);
  d = narrow(p - widen(o));
}

double bandSine(EngineRng& rng, int band) {
  return std::pow(10.0, -double(band) + rng.uniform());  // log-uniform in [1e-band, 1e-(band−1))
}

template <class Intersect>
void tallyMethods(const ShadowTrial& trial, ClosedTally* tally, Intersect&& intersect) {
  for (int m = 0; m < kClosedMethodCount; ++m) {
    double t = 0;
    const bool hit = intersect(kClosedMethods[m], t);
    tally[m].add(hit, t, trial);
  }
}

void appendRows(std::vector<Result>& results, const char* shape, bool inside, int band,
                const ClosedTally* tally) {
  for (int m = 0; m < kClosedMethodCount; ++m)
    results.push_back(
        {"S13", std::string(kClosedMethods[m].name) + "/" + shape,
         std::string(inside ? "inside" : "outside") + " sin=1e-" + std::to_string(band),
         tally[m].failures, tally[m].trials, tally[m].worst, tally[m].note(inside)});
}

void sphereBand(EngineRng& rng, uint64_t trials, int band, bool inside,
                std::vector<Result>& results) {
  Sphere sphere;
  sphere.center = F3(0.25f, -0.5f, 0.125f);
  sphere.radius = kClosedRadius;
  const L3 centreL = widenL(sphere.center);
  ClosedTally tally[kClosedMethodCount];
  for (uint64_t i = 0; i < trials; ++i) {
    const D3 n = rng.unitVector();
    const D3 p = widen(sphere.center) + double(kClosedRadius) * n;
    F3 o, d;
    cameraRay(rng, p, n, inside, o, d);
    const SphereRoots<float> seen =
        intersectSphere(o, d, sphere.center, kClosedRadius, 0.0f, kClosedFar);
    if (seen.count == 0) continue;  // not reached: every camera ray is aimed at the surface
    ShadowTrial trial = spawnShadow(sphere, o, d, seen.t[0], 0, rng, bandSine(rng, band), inside);
    LD t0 = 0, t1 = 0;
    if (sphereRootsRef(widenL(trial.o), widenL(trial.d), centreL, LD(kClosedRadius), t0, t1))
      for (LD t : {t0, t1})
        if (!trial.crosses && t > 0 && t < 1) trial.crosses = true, trial.tRef = t;
    tallyMethods(trial, tally, [&](const ClosedMethod& method, double& t) {
      if (method.useDouble) {
        const SphereRoots<double> r =
            intersectSphere(widen(trial.o), widen(trial.d), widen(sphere.center),
                            double(kClosedRadius), 0.0, 1.0, method.form);
        t = r.t[0];
        return r.count > 0;
      }
      const SphereRoots<float> r =
          intersectSphere(trial.o, trial.d, sphere.center, kClosedRadius, 0.0f, 1.0f, method.form);
      t = r.t[0];
      return r.count > 0;
    });
  }
  appendRows(results, "sphere", inside, band, tally);
}

void cylinderBand(EngineRng& rng, uint64_t trials, int band, bool inside,
                  std::vector<Result>& results) {
  const D3 centre(0.25, -0.5, 0.125);
  ClosedTally tally[kClosedMethodCount];
  for (uint64_t i = 0; i < trials; ++i) {
    Cylinder cyl;
    const D3 axis = rng.unitVector();
    cyl.base = narrow(centre - double(kClosedRadius) * axis);
    cyl.top = narrow(centre + double(kClosedRadius) * axis);
    cyl.radius = kClosedRadius;
    const D3 base = widen(cyl.base), w = glm::normalize(widen(cyl.top) - base);
    const D3 n = rng.perpendicularTo(w);
    // on the side, at least 2 from either cap
    const D3 p =
        0.5 * (base + widen(cyl.top)) + rng.uniform(-4.0, 4.0) * w + double(kClosedRadius) * n;
    F3 o, d;
    cameraRay(rng, p, n, inside, o, d);
    const CylinderHits<float> seen =
        intersectCylinder(o, d, cyl.base, cyl.top, kClosedRadius, true, 0.0f, kClosedFar);
    if (seen.count == 0) continue;  // not reached: every camera ray is aimed at the surface
    ShadowTrial trial =
        spawnShadow(cyl, o, d, seen.t[0], seen.part[0], rng, bandSine(rng, band), inside);
    const L3 baseL = widenL(cyl.base), axisL = widenL(cyl.top) - baseL;
    const LD length = std::sqrt(glm::dot(axisL, axisL));
    const CylinderRef ref = cylinderRef(widenL(trial.o), widenL(trial.d), baseL, axisL / length, 0,
                                        length, LD(kClosedRadius), true);
    trial.crosses = ref.hit && ref.t < 1;
    trial.tRef = ref.t;
    tallyMethods(trial, tally, [&](const ClosedMethod& method, double& t) {
      if (method.useDouble) {
        const CylinderHits<double> h =
            intersectCylinder(widen(trial.o), widen(trial.d), widen(cyl.base), widen(cyl.top),
                              double(kClosedRadius), true, 0.0, 1.0, method.form);
        t = h.t[0];
        return h.count > 0;
      }
      const CylinderHits<float> h = intersectCylinder(trial.o, trial.d, cyl.base, cyl.top,
                                                      kClosedRadius, true, 0.0f, 1.0f, method.form);
      t = h.t[0];
      return h.count > 0;
    });
  }
  appendRows(results, "capped", inside, band, tally);
}

}  // namespace

// S13. Per shape, side and band of sin θ: a camera ray (from the side the shading point is seen
// from) hits a sphere of radius 6 or a capped cylinder of radius 6 and length 12 (random axis) at a
// random point (on the side, at least 2 from the caps); the shadow ray leaves at angle θ to the
// tangent plane, along a random tangent, toward a light 20 away: into the surface from the inside,
// away from it from the outside.
std::vector<Result> runClosedSurfaceExits(const Options& options) {
  const uint64_t trials = options.quick ? 2000 : 50000;
  std::vector<Result> results;
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 13);
  for (bool inside : {true, false})
    for (int band = 1; band <= kClosedBands; ++band) sphereBand(rng, trials, band, inside, results);
  for (bool inside : {true, false})
    for (int band = 1; band <= kClosedBands; ++band)
      cylinderBand(rng, trials, band, inside, results);
  return results;
}

}  // namespace rt::stability
