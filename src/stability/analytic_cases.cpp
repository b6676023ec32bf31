// Stability cases S5 and S6: far and small spheres, far and thin cylinders. Every ray is generated
// in float (the renderer's precision) and every reference is computed in long double from those
// same float inputs, so a disagreement is the method's, not the generator's.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "cylinder_intersect.h"
#include "long_double_refs.h"
#include "quadratic_form.h"
#include "sphere_intersect.h"
#include "stability_case.h"

namespace rt::stability {
namespace {

// ---------------------------------------------------------------------------------------------
// S5 and S6: far and small quadrics. Each trial is one float ray with a known impact parameter
// h (computed in long double from the float ray); a hit with h > 1.05r or a miss with h < 0.95r is
// a misclassification, and the near root of a correct hit is compared with the reference.

constexpr double kRatios[] = {1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7};
constexpr double kBandLow = 0.95, kBandHigh = 1.05;

struct Tally {
  uint64_t failures = 0, trials = 0, falseHits = 0, falseMisses = 0, nans = 0;
  double worst = 0;
  void add(bool hit, double tNear, LD h, LD r, LD tRef) {
    ++trials;
    if (hit && std::isnan(tNear)) {
      ++nans;
      ++failures;
      return;
    }
    if (hit && h > kBandHigh * r) {
      ++falseHits;
      ++failures;
    } else if (!hit && h < kBandLow * r) {
      ++falseMisses;
      ++failures;
    } else if (hit && h < kBandLow * r) {
      worst = std::max(worst, double(std::abs((LD(tNear) - tRef) / tRef)));
    }
  }
  std::string note(const char* what) const {
    return std::string(what) + "; " + count("false-hits", falseHits) + " " +
           count("false-misses", falseMisses) + " " + count("nan", nans) +
           "; worstError = relative error of the near root";
  }
};

struct QuadricMethod {
  const char* name;
  QuadraticForm form;
  bool useDouble;
};
constexpr QuadricMethod kQuadricMethods[] = {{"stable/float", QuadraticForm::Stable, false},
                                             {"naive/float", QuadraticForm::Naive, false},
                                             {"stable/double", QuadraticForm::Stable, true},
                                             {"naive/double", QuadraticForm::Naive, true}};

}  // namespace

// S5. Sphere of radius 1 centred at c = (0.25, −0.5, 0.125); the origin is c + D·û (û uniform on
// the sphere of directions) rounded to float; the direction aims at c + h·v̂ (v̂ ⊥ û uniform, h
// uniform in [0, 2r]) and is rounded to float. h is then recomputed from the float ray.
std::vector<Result> runFarSpheres(const Options& options) {
  const uint64_t trials = options.quick ? 20000 : 1000000;
  const F3 centre(0.25f, -0.5f, 0.125f);
  const float radius = 1.0f;
  const L3 centreL = widenL(centre);
  std::vector<Result> results;
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 5);
  for (double ratio : kRatios) {
    Tally tally[4];
    for (uint64_t i = 0; i < trials; ++i) {
      const D3 u = rng.unitVector();
      const D3 v = rng.perpendicularTo(u);
      const double hTarget = rng.uniform(0.0, 2.0) * radius;
      const F3 o = narrow(widen(centre) + ratio * double(radius) * u);
      const D3 target = widen(centre) + hTarget * v;
      const F3 d = narrow(glm::normalize(target - widen(o)));
      const L3 oL = widenL(o), dL = widenL(d);
      const L3 f = oL - centreL;
      const L3 l = f - (glm::dot(f, dL) / glm::dot(dL, dL)) * dL;
      const LD h = std::sqrt(glm::dot(l, l));
      LD t0 = 0, t1 = 0;
      const bool refHit = sphereRootsRef(oL, dL, centreL, LD(radius), t0, t1);
      const LD tRef = refHit ? t0 : LD(0);
      for (int m = 0; m < 4; ++m) {
        const QuadricMethod& method = kQuadricMethods[m];
        constexpr float inf = std::numeric_limits<float>::infinity();
        if (method.useDouble) {
          const SphereRoots<double> roots = intersectSphere(
              widen(o), widen(d), widen(centre), double(radius), 0.0, double(inf), method.form);
          tally[m].add(roots.count > 0, roots.t[0], h, radius, tRef);
        } else {
          const SphereRoots<float> roots =
              intersectSphere(o, d, centre, radius, 0.0f, inf, method.form);
          tally[m].add(roots.count > 0, double(roots.t[0]), h, radius, tRef);
        }
      }
    }
    for (int m = 0; m < 4; ++m)
      results.push_back({"S5", kQuadricMethods[m].name, "D/r=" + decade(ratio), tally[m].failures,
                         tally[m].trials, tally[m].worst,
                         tally[m].note("misclassified outside 0.95r<=h<=1.05r")});
  }
  return results;
}

// S6. Cylinder of radius 1 and length 8 centred at c = (0.25, −0.5, 0.125), axis ŵ uniform and
// perpendicular to the view direction û; the origin is c + D·û, the direction aims at
// c + s·ŵ + h·(û × ŵ) with s uniform in [−2, 2] (well inside the caps) and h uniform in [0, 2r];
// all rounded to float, h recomputed as the distance between the float ray and the float axis.
std::vector<Result> runFarCylinders(const Options& options) {
  const uint64_t trials = options.quick ? 20000 : 500000;
  const D3 centre(0.25, -0.5, 0.125);
  const float radius = 1.0f;
  const double halfLength = 4.0;
  std::vector<Result> results;
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 6);
  for (double ratio : kRatios) {
    Tally tally[2][4];  // [open, capped][method]
    for (uint64_t i = 0; i < trials; ++i) {
      const D3 u = rng.unitVector();
      const D3 w = rng.perpendicularTo(u);
      const D3 v = glm::cross(u, w);
      const double s = rng.uniform(-2.0, 2.0), hTarget = rng.uniform(0.0, 2.0) * radius;
      const F3 base = narrow(centre - halfLength * w), top = narrow(centre + halfLength * w);
      const F3 o = narrow(centre + ratio * double(radius) * u);
      const F3 d = narrow(glm::normalize(centre + s * w + hTarget * v - widen(o)));
      const L3 oL = widenL(o), dL = widenL(d), baseL = widenL(base);
      const L3 axis = widenL(top) - baseL;
      const LD length = std::sqrt(glm::dot(axis, axis));
      const L3 wL = axis / length;
      const L3 n = glm::cross(dL, wL);
      const LD h = std::abs(glm::dot(oL - baseL, n)) / std::sqrt(glm::dot(n, n));
      for (int capped = 0; capped < 2; ++capped) {
        const CylinderRef ref = cylinderRef(oL, dL, baseL, wL, 0, length, LD(radius), capped != 0);
        const LD tRef = ref.hit ? ref.t : LD(0);
        for (int m = 0; m < 4; ++m) {
          const QuadricMethod& method = kQuadricMethods[m];
          constexpr float inf = std::numeric_limits<float>::infinity();
          if (method.useDouble) {
            const CylinderHits<double> hits =
                intersectCylinder(widen(o), widen(d), widen(base), widen(top), double(radius),
                                  capped != 0, 0.0, double(inf), method.form);
            tally[capped][m].add(hits.count > 0, hits.t[0], h, radius, tRef);
          } else {
            const CylinderHits<float> hits =
                intersectCylinder(o, d, base, top, radius, capped != 0, 0.0f, inf, method.form);
            tally[capped][m].add(hits.count > 0, double(hits.t[0]), h, radius, tRef);
          }
        }
      }
    }
    for (int capped = 1; capped >= 0; --capped)
      for (int m = 0; m < 4; ++m)
        results.push_back(
            {"S6", std::string(kQuadricMethods[m].name) + (capped ? "/capped" : "/open"),
             "D/r=" + decade(ratio), tally[capped][m].failures, tally[capped][m].trials,
             tally[capped][m].worst,
             tally[capped][m].note("misclassified outside 0.95r<=h<=1.05r from the axis")});
  }
  return results;
}

}  // namespace rt::stability
