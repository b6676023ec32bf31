// Stability cases S5, S6, S7 and S9: far and small spheres, far and thin cylinders, grazing rays
// and needles, Fresnel and total internal reflection. Every ray is generated in float (the
// renderer's precision) and every reference is computed in long double from those same float
// inputs, so a disagreement is the method's, not the generator's.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "box_intersect.h"
#include "cylinder_intersect.h"
#include "fresnel.h"
#include "quadratic_form.h"
#include "refraction.h"
#include "sphere_intersect.h"
#include "stability_case.h"
#include "stability_util.h"
#include "triangle_tests.h"

namespace rt::stability {
namespace {

using F3 = glm::vec3;
using D3 = glm::dvec3;
using L3 = glm::vec<3, long double>;
using LD = long double;

constexpr float kFloatEps = std::numeric_limits<float>::epsilon();

// Exact widening to long double, out of line like widen() and narrow() in float_error.h.
[[gnu::noinline]] L3 widenL(const F3& v) { return L3(LD(v.x), LD(v.y), LD(v.z)); }

// Uniform doubles in [0, 1) from mt19937_64 (portable, unlike std::uniform_*_distribution); its
// own sequence, which these cases' recorded results follow, not stability_util.h's SplitMix64.
struct EngineRng {
  std::mt19937_64 engine;
  explicit EngineRng(uint64_t seed) : engine(seed) {}
  double uniform() { return double(engine() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  D3 unitVector() {
    const double z = uniform(-1.0, 1.0), phi = uniform(0.0, 2.0 * M_PI);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }
  // A unit vector perpendicular to the unit vector w.
  D3 perpendicularTo(const D3& w) {
    for (;;) {
      const D3 v = unitVector();
      const D3 p = v - glm::dot(v, w) * w;
      const double len = glm::length(p);
      if (len > 0.1) return p / len;
    }
  }
};

std::string decade(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "1e%d", int(std::lround(std::log10(value))));
  return buffer;
}

std::string count(const char* name, uint64_t n) { return std::string(name) + "=" + std::to_string(n); }

// ---------------------------------------------------------------------------------------------
// Long double references.

// Roots of |o + t·d − c|² = r² by the closest-approach form; false when the line misses.
bool sphereRootsRef(const L3& o, const L3& d, const L3& c, LD r, LD& t0, LD& t1) {
  const L3 f = o - c;
  const LD a = glm::dot(d, d);
  const LD bHalf = -glm::dot(f, d);
  const L3 l = f + (bHalf / a) * d;
  const LD disc = a * (r * r - glm::dot(l, l));
  if (disc < 0) return false;
  const LD q = bHalf + std::copysign(std::sqrt(disc), bHalf);
  t0 = (glm::dot(f, f) - r * r) / q;
  t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

// First hit (t > 0) of a cylinder, capped or open, in long double, with the same closed-solid rules
// as intersectCylinder; slabLo/slabHi are the cap planes' axial coordinates (0 and |axis| nominally)
// so that a caller can shrink or grow the solid; sinIncidence is the sine of the angle between the ray and the surface it enters.
struct CylinderRef {
  bool hit = false;
  LD t = 0;
  LD sinIncidence = 1;
};

CylinderRef cylinderRef(const L3& o, const L3& d, const L3& base, const L3& w, LD slabLo, LD slabHi, LD r,
                        bool caps) {
  constexpr LD inf = std::numeric_limits<LD>::infinity();
  CylinderRef ref;
  const L3 g = o - base;
  const LD s0 = glm::dot(g, w), ds = glm::dot(d, w);
  LD slabIn = -inf, slabOut = inf;
  if (ds != 0) {
    slabIn = (slabLo - s0) / ds;
    slabOut = (slabHi - s0) / ds;
    if (slabIn > slabOut) std::swap(slabIn, slabOut);
  } else if (!(s0 >= slabLo && s0 <= slabHi)) {
    return ref;
  }
  const L3 gp = g - s0 * w, dp = d - ds * w;
  const LD a = glm::dot(dp, dp);
  LD radIn = -inf, radOut = inf;
  bool sideRoots = false;
  if (a > 0) {
    LD t0, t1;
    if (!sphereRootsRef(gp, dp, L3(0), r, t0, t1)) return ref;
    radIn = t0;
    radOut = t1;
    sideRoots = true;
  } else if (glm::dot(gp, gp) > r * r) {
    return ref;
  }
  const LD dLen = std::sqrt(glm::dot(d, d));
  auto sideSine = [&](LD t) {
    const L3 radial = gp + t * dp;
    const LD len = std::sqrt(glm::dot(radial, radial));
    return len > 0 ? std::abs(glm::dot(radial, d)) / (len * dLen) : LD(1);
  };
  const LD capSine = std::abs(ds) / dLen;
  if (caps) {
    const bool entryIsCap = slabIn > radIn;
    const LD entry = entryIsCap ? slabIn : radIn;
    const bool exitIsCap = slabOut < radOut;
    const LD exit = exitIsCap ? slabOut : radOut;
    if (!(entry <= exit)) return ref;
    if (entry > 0) {
      ref = {true, entry, entryIsCap ? capSine : sideSine(entry)};
    } else if (exit > 0) {
      ref = {true, exit, exitIsCap ? capSine : sideSine(exit)};
    }
  } else if (sideRoots) {
    for (LD t : {radIn, radOut})
      if (t >= slabIn && t <= slabOut && t > 0) return {true, t, sideSine(t)};
  }
  return ref;
}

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
    return std::string(what) + "; " + count("false-hits", falseHits) + " " + count("false-misses", falseMisses) +
           " " + count("nan", nans) + "; worstError = relative error of the near root";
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
          const SphereRoots<double> roots = intersectSphere(widen(o), widen(d), widen(centre), double(radius), 0.0,
                                                            double(inf), method.form);
          tally[m].add(roots.count > 0, roots.t[0], h, radius, tRef);
        } else {
          const SphereRoots<float> roots = intersectSphere(o, d, centre, radius, 0.0f, inf, method.form);
          tally[m].add(roots.count > 0, double(roots.t[0]), h, radius, tRef);
        }
      }
    }
    for (int m = 0; m < 4; ++m)
      results.push_back({"S5", kQuadricMethods[m].name, "D/r=" + decade(ratio), tally[m].failures, tally[m].trials,
                         tally[m].worst, tally[m].note("misclassified outside 0.95r<=h<=1.05r")});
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
            const CylinderHits<double> hits = intersectCylinder(widen(o), widen(d), widen(base), widen(top),
                                                                double(radius), capped != 0, 0.0, double(inf),
                                                                method.form);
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
        results.push_back({"S6", std::string(kQuadricMethods[m].name) + (capped ? "/capped" : "/open"),
                           "D/r=" + decade(ratio), tally[capped][m].failures, tally[capped][m].trials,
                           tally[capped][m].worst,
                           tally[capped][m].note("misclassified outside 0.95r<=h<=1.05r from the axis")});
  }
  return results;
}

namespace {

// ---------------------------------------------------------------------------------------------
// S7 helpers: a failure tally that keeps the four kinds apart (the note lists them).

struct GrazeTally {
  uint64_t trials = 0, spurious = 0, missed = 0, nans = 0, tErrors = 0;
  double worst = 0;  // largest relative t error divided by its bound (> 1 is a failure)
  // refState: +1 the reference hits robustly, −1 it misses robustly, 0 ambiguous (within the margin).
  void add(bool hit, double t, double u, double v, int refState, LD tRef, LD sinTheta) {
    ++trials;
    if (hit && (std::isnan(t) || std::isnan(u) || std::isnan(v))) {
      ++nans;
      return;
    }
    if (hit && refState < 0) {
      ++spurious;
    } else if (!hit && refState > 0) {
      ++missed;
    } else if (hit && refState > 0) {
      const double bound = 8.0 * double(kFloatEps) / double(sinTheta);
      const double error = double(std::abs((LD(t) - tRef) / tRef));
      worst = std::max(worst, error / bound);
      if (error > bound) ++tErrors;
    }
  }
  uint64_t failures() const { return spurious + missed + nans + tErrors; }
  std::string note(const std::string& what) const {
    return what + "; " + count("spurious", spurious) + " " + count("missed", missed) + " " + count("nan", nans) +
           " " + count("t-error", tErrors) + "; worstError = max relative t error / (8 eps/sin theta)";
  }
};

// A rotation taking (x, y, z) to a random orthonormal frame, applied in double.
struct Frame {
  D3 x, y, z;
  D3 apply(const D3& p) const { return p.x * x + p.y * y + p.z * z; }
};
Frame randomFrame(EngineRng& rng) {
  const D3 z = rng.unitVector();
  const D3 x = rng.perpendicularTo(z);
  return {x, glm::cross(z, x), z};
}

// Reference for a float triangle and ray: plane crossing and signed barycentrics in long double.
struct TriangleRef {
  int state = -1;  // +1 robust hit, −1 robust miss, 0 within margin of an edge
  LD t = 0, sinTheta = 1;
};
TriangleRef triangleRef(const F3& o, const F3& d, const F3& a, const F3& b, const F3& c, LD margin) {
  const L3 oL = widenL(o), dL = widenL(d), aL = widenL(a), bL = widenL(b), cL = widenL(c);
  const L3 n = glm::cross(bL - aL, cL - aL);
  const LD nn = glm::dot(n, n), nd = glm::dot(n, dL);
  TriangleRef ref;
  if (nd == 0 || nn == 0) return ref;
  ref.t = glm::dot(aL - oL, n) / nd;
  ref.sinTheta = std::abs(nd) / std::sqrt(nn * glm::dot(dL, dL));
  const L3 q = oL + ref.t * dL;
  const LD la = glm::dot(glm::cross(cL - bL, q - bL), n) / nn;
  const LD lb = glm::dot(glm::cross(aL - cL, q - cL), n) / nn;
  const LD lc = glm::dot(glm::cross(bL - aL, q - aL), n) / nn;
  const LD lowest = std::min({la, lb, lc});
  if (ref.t <= 0 || lowest < -margin) ref.state = -1;
  else if (lowest > margin) ref.state = 1;
  else ref.state = 0;
  return ref;
}

// Runs every triangle test (float) and the watertight test in double on one ray.
constexpr int kTriangleMethodCount = 7;
std::string triangleMethodName(int m) {
  return m < 6 ? std::string(triangleTestName(kTriangleTests[m])) + "/float" : std::string("watertight/double");
}
void runTriangleMethods(GrazeTally* tally, const F3& o, const F3& d, const F3& a, const F3& b, const F3& c,
                        const TriangleRef& ref) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  for (int m = 0; m < 6; ++m) {
    const TriangleHit<float> hit = intersectTriangle(kTriangleTests[m], o, d, a, b, c, 0.0f, inf);
    tally[m].add(hit.hit, hit.t, hit.u, hit.v, ref.state, ref.t, ref.sinTheta);
  }
  const TriangleHit<double> hit =
      intersectWatertight(widen(o), widen(d), widen(a), widen(b), widen(c), 0.0, double(inf));
  tally[6].add(hit.hit, hit.t, hit.u, hit.v, ref.state, ref.t, ref.sinTheta);
}

// Long double slab test with intersectBox's rules (exact ±0 components decide by comparison).
struct BoxRef {
  bool hit = false;
  LD t = 0, sinTheta = 1;
};
BoxRef boxRef(const L3& o, const L3& d, const L3& lo, const L3& hi) {
  constexpr LD inf = std::numeric_limits<LD>::infinity();
  LD tEnter = -inf, tExit = inf;
  int enterAxis = -1, exitAxis = -1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (!(o[i] >= lo[i] && o[i] <= hi[i])) return {};
      continue;
    }
    LD tNear = (lo[i] - o[i]) / d[i], tFar = (hi[i] - o[i]) / d[i];
    if (tNear > tFar) std::swap(tNear, tFar);
    if (tNear > tEnter) tEnter = tNear, enterAxis = i;
    if (tFar < tExit) tExit = tFar, exitAxis = i;
  }
  if (!(tEnter <= tExit)) return {};
  const LD dLen = std::sqrt(glm::dot(d, d));
  if (tEnter > 0) return {true, tEnter, std::abs(d[enterAxis]) / dLen};
  if (tExit > 0) return {true, tExit, std::abs(d[exitAxis]) / dLen};
  return {};
}

}  // namespace

// S7. Triangles (every test in float, watertight in double), boxes and cylinders (float routines).
//  - graze θ: a triangle with vertices (0,0,0), (1.3,0.1,0), (0.4,1.1,0) (size ~1) in a random frame
//    offset by (0.3, 0.2, −0.1); the target point has barycentrics ≥ 0.2 (even rays) or its smallest
//    barycentric in [−0.6, −0.2] (odd rays); the ray comes from 1 unit
//    away at angle θ to the plane (random azimuth, either side). Reference: long double plane and
//    barycentrics on the float inputs; "robust" hit/miss when the smallest barycentric is beyond
//    ±0.05, rays in between count only for NaN.
//  - needle aspect: (0,0,0), (1,0,0), (0.5, 1/aspect, 0) in a random frame; target barycentrics
//    ≥ 0.2; direction at angle uniform in [0.3, π/2] to the plane, origin 2 units away.
//  - box: [(-1,−0.5,−2), (1.5,0.75,1)], rays with one or two direction components exactly 0
//    (parallel), the same with the origin exactly in a face plane, and with those components
//    ±1e-30 or ±1e-40 (a float denormal); the reference is the same rules in long double.
//  - cylinder: radius 0.5, length 3, axis along z or in a random direction, rays from 2 units
//    behind the base at distance h ∈ [0, 2r] from the axis, along the axis (the float axis vector
//    itself) or tilted by α = 1e-3, 1e-5, 1e-7; robust when the long double reference agrees for
//    the solid shrunk and grown by 1% (radius and length).
std::vector<Result> runGrazingRays(const Options& options) {
  const uint64_t trials = options.quick ? 4000 : 200000;
  constexpr float inf = std::numeric_limits<float>::infinity();
  std::vector<Result> results;
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 7);
  const D3 offset(0.3, 0.2, -0.1);

  auto sampleInterior = [&](const D3& a, const D3& b, const D3& c) {
    double s = rng.uniform(), t = rng.uniform();
    if (s + t > 1) s = 1 - s, t = 1 - t;
    const double lb = 0.2 + 0.4 * s, lc = 0.2 + 0.4 * t, la = 1 - lb - lc;
    return la * a + lb * b + lc * c;
  };

  auto sampleOutside = [&](const D3& a, const D3& b, const D3& c) {
    const double outside = rng.uniform(-0.6, -0.2), share = rng.uniform();
    const double l[3] = {outside, (1 - outside) * share, (1 - outside) * (1 - share)};
    const int k = int(rng.engine() % 3);  // which vertex's barycentric is negative
    return l[k % 3] * a + l[(k + 1) % 3] * b + l[(k + 2) % 3] * c;
  };

  for (double theta : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
    GrazeTally tally[kTriangleMethodCount];
    for (uint64_t i = 0; i < trials; ++i) {
      const Frame frame = randomFrame(rng);
      const D3 a = offset + frame.apply({0, 0, 0}), b = offset + frame.apply({1.3, 0.1, 0}),
               c = offset + frame.apply({0.4, 1.1, 0});
      const F3 af = narrow(a), bf = narrow(b), cf = narrow(c);
      // Every other ray aims outside (the smallest barycentric in [−0.6, −0.2]): a hit there is spurious.
      const D3 p = (i & 1) ? sampleOutside(widen(af), widen(bf), widen(cf))
                           : sampleInterior(widen(af), widen(bf), widen(cf));
      const double phi = rng.uniform(0, 2 * M_PI), side = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const D3 dir = frame.apply({std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
                                  side * std::sin(theta)});
      const F3 o = narrow(p - dir), d = narrow(dir);
      runTriangleMethods(tally, o, d, af, bf, cf, triangleRef(o, d, af, bf, cf, 0.05L));
    }
    for (int m = 0; m < kTriangleMethodCount; ++m)
      results.push_back({"S7", triangleMethodName(m), "graze theta=" + decade(theta), tally[m].failures(),
                         tally[m].trials, tally[m].worst, tally[m].note("barycentric margin 0.05")});
  }

  for (double aspect : {1e2, 1e3, 1e4, 1e5}) {
    GrazeTally tally[kTriangleMethodCount];
    for (uint64_t i = 0; i < trials; ++i) {
      const Frame frame = randomFrame(rng);
      const D3 a = offset + frame.apply({0, 0, 0}), b = offset + frame.apply({1, 0, 0}),
               c = offset + frame.apply({0.5, 1 / aspect, 0});
      const F3 af = narrow(a), bf = narrow(b), cf = narrow(c);
      const D3 p = sampleInterior(widen(af), widen(bf), widen(cf));
      const double elevation = rng.uniform(0.3, M_PI / 2), phi = rng.uniform(0, 2 * M_PI);
      const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const D3 dir = frame.apply({std::cos(elevation) * std::cos(phi), std::cos(elevation) * std::sin(phi),
                                  side * std::sin(elevation)});
      const F3 o = narrow(p - 2.0 * dir), d = narrow(dir);
      runTriangleMethods(tally, o, d, af, bf, cf, triangleRef(o, d, af, bf, cf, 0.05L));
    }
    for (int m = 0; m < kTriangleMethodCount; ++m)
      results.push_back({"S7", triangleMethodName(m), "needle aspect=" + decade(aspect), tally[m].failures(),
                         tally[m].trials, tally[m].worst, tally[m].note("barycentric margin 0.05")});
  }

  // Boxes.
  {
    const F3 lo(-1.0f, -0.5f, -2.0f), hi(1.5f, 0.75f, 1.0f);
    const L3 loL = widenL(lo), hiL = widenL(hi);
    const char* names[] = {"box parallel", "box in-face-plane", "box near-parallel 1e-30",
                           "box near-parallel 1e-40"};
    for (int kind = 0; kind < 4; ++kind) {
      GrazeTally tally;
      for (uint64_t i = 0; i < trials; ++i) {
        const int axis = int(rng.engine() % 3);  // the axis the ray travels along
        const bool twoZero = rng.uniform() < 0.5;
        F3 o, d;
        for (int k = 0; k < 3; ++k) {
          const double size = double(hi[k]) - double(lo[k]);
          if (k == axis) {
            const bool fromBelow = rng.uniform() < 0.5;
            o[k] = float(fromBelow ? double(lo[k]) - rng.uniform(0.5, 3.0) : double(hi[k]) + rng.uniform(0.5, 3.0));
            d[k] = fromBelow ? 1.0f : -1.0f;
          } else {
            o[k] = float(rng.uniform(double(lo[k]) - 0.2 * size, double(hi[k]) + 0.2 * size));
            const bool zero = twoZero || k == (axis + 1) % 3;
            d[k] = zero ? 0.0f : float(rng.uniform(-0.3, 0.3));
            if (zero) {
              if (kind == 1) o[k] = rng.uniform() < 0.5 ? lo[k] : hi[k];
              if (kind == 2) d[k] = rng.uniform() < 0.5 ? -1e-30f : 1e-30f;
              if (kind == 3) d[k] = rng.uniform() < 0.5 ? -1e-40f : 1e-40f;
              if (kind == 0 && rng.uniform() < 0.5) d[k] = -0.0f;
            }
          }
        }
        const BoxRef ref = boxRef(widenL(o), widenL(d), loL, hiL);
        const BoxHits<float> hits = intersectBox(o, d, lo, hi, 0.0f, inf);
        const bool nan = hits.count > 0 && std::isnan(hits.t[0]);
        tally.add(hits.count > 0, nan ? double(NAN) : double(hits.t[0]), 0, 0, ref.hit ? 1 : -1, ref.t,
                  ref.sinTheta);
      }
      results.push_back({"S7", "box/float", names[kind], tally.failures(), tally.trials, tally.worst,
                         tally.note("exact agreement with the long double slab test")});
    }
  }

  // Cylinders: rays along (or nearly along) the axis.
  {
    const float radius = 0.5f;
    const double length = 3.0;
    const char* tilts[] = {"0", "1e-3", "1e-5", "1e-7"};
    const double tiltValues[] = {0, 1e-3, 1e-5, 1e-7};
    for (int oblique = 0; oblique < 2; ++oblique) {
      for (int k = 0; k < 4; ++k) {
        GrazeTally tally[2];  // open, capped
        for (uint64_t i = 0; i < trials; ++i) {
          const D3 w = oblique ? rng.unitVector() : D3(0, 0, 1);
          const F3 base = narrow(offset), top = narrow(offset + length * w);
          const L3 baseL = widenL(base), axisL = widenL(top) - baseL;
          const LD lengthL = std::sqrt(glm::dot(axisL, axisL));
          const L3 wL = axisL / lengthL;
          const D3 wf = widen(top) - widen(base);  // the float axis, exactly
          const D3 v = rng.perpendicularTo(glm::normalize(wf));
          const double h = rng.uniform(0.0, 2.0) * radius;
          const F3 o = narrow(widen(base) - 2.0 * glm::normalize(wf) + h * v);
          const D3 perp = rng.perpendicularTo(glm::normalize(wf));
          const F3 d = tiltValues[k] == 0 ? narrow(wf / length)
                                          : narrow(glm::normalize(glm::normalize(wf) + tiltValues[k] * perp));
          const L3 oL = widenL(o), dL = widenL(d);
          for (int capped = 0; capped < 2; ++capped) {
            const CylinderRef nominal = cylinderRef(oL, dL, baseL, wL, 0, lengthL, LD(radius), capped != 0);
            const CylinderRef shrunk = cylinderRef(oL, dL, baseL, wL, 0.01L * lengthL, 0.99L * lengthL,
                                                   0.99L * LD(radius), capped != 0);
            const CylinderRef grown = cylinderRef(oL, dL, baseL, wL, -0.01L * lengthL, 1.01L * lengthL,
                                                  1.01L * LD(radius), capped != 0);
            const int state = (shrunk.hit && nominal.hit) ? 1 : (!grown.hit && !nominal.hit) ? -1 : 0;
            const CylinderHits<float> hits = intersectCylinder(o, d, base, top, radius, capped != 0, 0.0f, inf);
            tally[capped].add(hits.count > 0, double(hits.t[0]), 0, 0, state, nominal.t, nominal.sinIncidence);
          }
        }
        for (int capped = 1; capped >= 0; --capped)
          results.push_back({"S7", capped ? "cylinder/float/capped" : "cylinder/float/open",
                             std::string(oblique ? "cylinder oblique-axis" : "cylinder z-axis") + " tilt=" + tilts[k],
                             tally[capped].failures(), tally[capped].trials, tally[capped].worst,
                             tally[capped].note("robust when the solid shrunk and grown by 1% agree")});
      }
    }
  }
  return results;
}

namespace {

// ---------------------------------------------------------------------------------------------
// S9 reference: Fresnel transmittance from the amplitude transmission coefficients, in long double.

struct FresnelRef {
  bool tir = false;
  LD transmittance = 0;
};
FresnelRef fresnelRef(float cosThetaI, float etaI, float etaT) {
  const LD c = LD(cosThetaI), ei = LD(etaI), et = LD(etaT);
  const LD sin2T = (ei / et) * (ei / et) * (1 - c * c);
  if (sin2T >= 1) return {true, 0};
  if (c <= 0) return {false, 0};  // grazing incidence: nothing is transmitted
  const LD cosT = std::sqrt(1 - sin2T);
  const LD ts = 2 * ei * c / (ei * c + et * cosT);
  const LD tp = 2 * ei * c / (et * c + ei * cosT);
  return {false, (et * cosT) / (ei * c) * (ts * ts + tp * tp) / 2};
}

// Schlick on the incidence angle whichever side the ray is on (no switch to θ_t, no TIR branch).
float schlickInsideAngle(float cosThetaI, float etaI, float etaT) {
  const float r = (etaI - etaT) / (etaI + etaT), r0 = r * r, m = 1.0f - cosThetaI;
  return r0 + (1.0f - r0) * (m * m * m * m * m);
}

bool anyNan(const F3& v) { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }
bool anyNan(const D3& v) { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }

// The weak method for the slab: Snell's law worked in float on unit vectors,
// η·d + (η·cos θ_i − cos θ_t)·n normalised, with cos θ_t from 1 − η²(1 − cos²θ_i).
std::optional<F3> refractFloat(const F3& d, const F3& n, double etaRatio) {
  const float eta = float(etaRatio);
  const float cosI = -glm::dot(d, n);
  const float sin2T = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
  if (sin2T > 1.0f) return std::nullopt;
  const float cosT = std::sqrt(std::max(0.0f, 1.0f - sin2T));
  return glm::normalize(eta * d + (eta * cosI - cosT) * n);
}

// shade::refract (double) with its result rounded to float, as it would be if the direction
// between the faces were kept only in the float Ray.
std::optional<F3> refractRounded(const F3& d, const F3& n, double eta) {
  const std::optional<D3> t = shade::refract(widen(d), widen(n), eta);
  if (!t) return std::nullopt;
  return narrow(*t);
}

LD angleBetween(const F3& a, const F3& b) {
  const L3 al = widenL(a), bl = widenL(b);
  const L3 cr = glm::cross(al, bl);
  return std::atan2(std::sqrt(glm::dot(cr, cr)), glm::dot(al, bl));
}

}  // namespace

// S9. For η ∈ {1.333, 1.5, 2.4}, entering (η_i = 1, η_t = η) and leaving (η_i = η, η_t = 1),
// incidence angles θ = 90°·k/(N − 1), k = 0 … N − 1, cos θ rounded to float. Per angle: NaN in R
// or the refracted ray; past the critical angle (long double sin²θ_t ≥ 1 + 1e-6) R must be 1
// and refract() empty; below it (≤ 1 − 1e-6) refract() must give a ray and |R + T − 1| ≤ 1e-6, T
// from t_s, t_p. worstError: the largest |R − R_ref|/R_ref with R_ref = 1 − T. Then a glass slab
// (η = 1.5, entry angles uniform in bands, random normal; exit direction within 1e-6 rad of the
// entry) and a 45° prism (η = 1.5, rays entering a leg within ±4° of its normal: TIR at the
// hypotenuse).
std::vector<Result> runFresnelAndTir(const Options& options) {
  const uint64_t steps = options.quick ? 9001 : 900001;
  const uint64_t rays = options.quick ? 20000 : 1000000;
  std::vector<Result> results;
  const float etas[] = {1.333f, 1.5f, 2.4f};
  const char* etaNames[] = {"1.333", "1.5", "2.4"};
  const char* models[] = {"exact", "schlick", "schlick-inside-angle"};
  for (int e = 0; e < 3; ++e) {
    for (int leaving = 0; leaving < 2; ++leaving) {
      const float etaI = leaving ? etas[e] : 1.0f, etaT = leaving ? 1.0f : etas[e];
      for (int model = 0; model < 3; ++model) {
        if (model == 2 && !leaving) continue;  // the same as Schlick on the way in
        uint64_t failures = 0, nans = 0, tirFailures = 0, sumFailures = 0, trials = 0;
        double worst = 0, worstSum = 0;
        for (uint64_t k = 0; k < steps; ++k) {
          const double theta = 0.5 * M_PI * double(k) / double(steps - 1);
          const float cosI = k == steps - 1 ? 0.0f : float(std::cos(theta));
          const float sinI = float(std::sin(theta));
          const F3 d(sinI, 0.0f, -cosI), n(0.0f, 0.0f, 1.0f);  // -dot(d, n) == cosI exactly
          const float R = model == 0   ? shade::fresnelExact(cosI, etaI, etaT)
                          : model == 1 ? shade::fresnelSchlick(cosI, etaI, etaT)
                                       : schlickInsideAngle(cosI, etaI, etaT);
          const std::optional<D3> refracted = shade::refract(widen(d), widen(n), double(etaI) / double(etaT));
          const FresnelRef ref = fresnelRef(cosI, etaI, etaT);
          const LD sin2T = LD(etaI / etaT) * LD(etaI / etaT) * (1 - LD(cosI) * LD(cosI));
          ++trials;
          bool fail = false;
          if (std::isnan(R) || (refracted && anyNan(*refracted))) {
            ++nans;
            fail = true;
          } else if (sin2T >= 1 + 1e-6L) {
            if (R != 1.0f || refracted) ++tirFailures, fail = true;
          } else if (sin2T <= 1 - 1e-6L) {
            if (!refracted) ++tirFailures, fail = true;
            const double sum = double(std::abs(LD(R) + ref.transmittance - 1));
            worstSum = std::max(worstSum, sum);
            const LD rRef = 1 - ref.transmittance;
            if (rRef > 0) worst = std::max(worst, double(std::abs(LD(R) - rRef) / rRef));
            if (sum > 1e-6) ++sumFailures, fail = true;
          }
          if (fail) ++failures;
        }
        char note[256];
        std::snprintf(note, sizeof note,
                      "%s; nan=%llu tir=%llu sum=%llu; max |R+T-1| = %.3g; worstError = max |R-R_ref|/R_ref",
                      leaving ? "leaving the denser medium" : "entering the denser medium",
                      (unsigned long long)nans, (unsigned long long)tirFailures, (unsigned long long)sumFailures,
                      worstSum);
        results.push_back({"S9", models[model],
                           std::string(leaving ? "leaving" : "entering") + " eta=" + etaNames[e], failures, trials,
                           worst, note});
      }
    }
  }

  // Glass slab, η = 1.5: refract in through the top face (outward normal n), out through the
  // bottom face (normal facing the ray: n again); the exit must be parallel to the entry. Three
  // methods: the all-float formula; shade::refract with the direction between the faces rounded to
  // float; and shade::refract carrying it in double, as the integrator does (the default).
  {
    EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 9);
    const float eta = 1.5f;
    const double bands[][2] = {{0, 60}, {60, 80}, {80, 86}, {86, 89}};
    const char* methods[] = {"refract/float", "refract/double-rounded-inside", "refract/double"};
    for (const auto& band : bands) {
      uint64_t failures[3] = {}, nans[3] = {}, lost[3] = {};
      double worst[3] = {};
      for (uint64_t i = 0; i < rays; ++i) {
        const D3 nD = rng.unitVector();
        const D3 tangent = rng.perpendicularTo(nD);
        const double angle = rng.uniform(band[0], band[1]) * M_PI / 180;
        const F3 n = narrow(nD);
        const F3 d = narrow(glm::normalize(std::sin(angle) * tangent - std::cos(angle) * nD));
        for (int m = 0; m < 3; ++m) {
          std::optional<F3> out;
          bool nan = false;
          if (m < 2) {
            const auto bend = m == 0 ? refractFloat : refractRounded;
            const std::optional<F3> inside = bend(d, n, 1.0 / double(eta));
            nan = inside && anyNan(*inside);
            if (inside && !nan) out = bend(*inside, n, double(eta));
          } else {
            const std::optional<D3> inside = shade::refract(widen(d), widen(n), 1.0 / double(eta));
            nan = inside && anyNan(*inside);
            if (inside && !nan) {
              const std::optional<D3> exit = shade::refract(*inside, widen(n), double(eta));
              if (exit) out = narrow(*exit);
            }
          }
          if (nan || (out && anyNan(*out))) {
            ++nans[m], ++failures[m];
            continue;
          }
          if (!out) {
            ++lost[m], ++failures[m];  // TIR on the way out cannot happen in exact arithmetic
            continue;
          }
          const double error = double(angleBetween(*out, d));
          worst[m] = std::max(worst[m], error);
          if (error > 1e-6) ++failures[m];
        }
      }
      char parameter[64];
      std::snprintf(parameter, sizeof parameter, "slab eta=1.5 entry %g-%g deg", band[0], band[1]);
      for (int m = 0; m < 3; ++m) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "exit direction more than 1e-6 rad from the entry; nan=%llu lost=%llu; worstError = max "
                      "angle (rad)",
                      (unsigned long long)nans[m], (unsigned long long)lost[m]);
        results.push_back({"S9", methods[m], parameter, failures[m], rays, worst[m], note});
      }
    }
  }

  // 45° prism, η = 1.5: rays enter a leg (normal (0, 0, 1) in the prism's frame) within ±4° of the
  // normal, refract, and meet the hypotenuse (normal (−1, 0, 1)/√2 facing the ray) at 45° ± 2.7°,
  // beyond the critical angle 41.8°: refract() must be empty and R = 1 under both models.
  {
    EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 10);
    const float eta = 1.5f;
    uint64_t failures[2] = {0, 0};
    for (uint64_t i = 0; i < rays; ++i) {
      const Frame frame = randomFrame(rng);
      const double ax = rng.uniform(-4.0, 4.0) * M_PI / 180, ay = rng.uniform(-4.0, 4.0) * M_PI / 180;
      const F3 legNormal = narrow(frame.apply({0, 0, 1}));
      const F3 hypNormal = narrow(frame.apply(glm::normalize(D3(-1, 0, 1))));
      const F3 d = narrow(frame.apply(glm::normalize(D3(std::tan(ax), std::tan(ay), -1))));
      const std::optional<D3> inside = shade::refract(widen(d), widen(legNormal), 1.0 / double(eta));
      for (int model = 0; model < 2; ++model) {
        bool fail = !inside || anyNan(*inside);
        if (!fail) {
          const float cosH = -glm::dot(narrow(*inside), hypNormal);
          const float R = model == 0 ? shade::fresnelExact(cosH, eta, 1.0f) : shade::fresnelSchlick(cosH, eta, 1.0f);
          fail = R != 1.0f || shade::refract(*inside, widen(hypNormal), double(eta)).has_value() || std::isnan(R);
        }
        if (fail) ++failures[model];
      }
    }
    for (int model = 0; model < 2; ++model)
      results.push_back({"S9", models[model], "prism 45deg eta=1.5", failures[model], rays, 0,
                         "no TIR at the hypotenuse (R != 1 or a transmitted ray) or NaN"});
  }
  return results;
}

}  // namespace rt::stability
