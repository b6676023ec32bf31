// Stability case S7: grazing rays and needle triangles for every triangle test, rays parallel to
// box faces and along cylinder axes; references in long double from the same float inputs.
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

#include "box_intersect.h"
#include "cylinder_intersect.h"
#include "long_double_refs.h"
#include "stability_case.h"
#include "triangle_tests.h"

namespace rt::stability {
namespace {

// ---------------------------------------------------------------------------------------------
// S7 helpers: a failure tally that keeps the four kinds apart (the note lists them).

struct GrazeTally {
  uint64_t trials = 0, spurious = 0, missed = 0, nans = 0, tErrors = 0;
  double worst = 0;  // largest relative t error divided by its bound (> 1 is a failure)
  // refState: +1 the reference hits robustly, −1 it misses robustly, 0 ambiguous (within the
  // margin).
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
    return what + "; " + count("spurious", spurious) + " " + count("missed", missed) + " " +
           count("nan", nans) + " " + count("t-error", tErrors) +
           "; worstError = max relative t error / (8 eps/sin theta)";
  }
};

// Reference for a float triangle and ray: plane crossing and signed barycentrics in long double.
struct TriangleRef {
  int state = -1;  // +1 robust hit, −1 robust miss, 0 within margin of an edge
  LD t = 0, sinTheta = 1;
};
TriangleRef triangleRef(const F3& o, const F3& d, const F3& a, const F3& b, const F3& c,
                        LD margin) {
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
  if (ref.t <= 0 || lowest < -margin)
    ref.state = -1;
  else if (lowest > margin)
    ref.state = 1;
  else
    ref.state = 0;
  return ref;
}

// Runs every triangle test (float) and the watertight test in double on one ray.
constexpr int kTriangleMethodCount = 7;
std::string triangleMethodName(int m) {
  return m < 6 ? std::string(triangleTestName(kTriangleTests[m])) + "/float"
               : std::string("watertight/double");
}
void runTriangleMethods(GrazeTally* tally, const F3& o, const F3& d, const F3& a, const F3& b,
                        const F3& c, const TriangleRef& ref) {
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

// A target point inside a triangle (every barycentric at least 0.2)...
D3 sampleInterior(EngineRng& rng, const D3& a, const D3& b, const D3& c) {
  double s = rng.uniform(), t = rng.uniform();
  if (s + t > 1) s = 1 - s, t = 1 - t;
  const double lb = 0.2 + 0.4 * s, lc = 0.2 + 0.4 * t, la = 1 - lb - lc;
  return la * a + lb * b + lc * c;
}

// ... or outside it (its smallest barycentric in [−0.6, −0.2]).
D3 sampleOutside(EngineRng& rng, const D3& a, const D3& b, const D3& c) {
  const double outside = rng.uniform(-0.6, -0.2), share = rng.uniform();
  const double l[3] = {outside, (1 - outside) * share, (1 - outside) * (1 - share)};
  const int k = int(rng.engine() % 3);  // which vertex's barycentric is negative
  return l[k % 3] * a + l[(k + 1) % 3] * b + l[(k + 2) % 3] * c;
}

const D3 kOffset(0.3, 0.2, -0.1);

// Rays at angle θ to a unit-size triangle's plane, half aimed inside, half outside.
void grazingTriangles(EngineRng& rng, uint64_t trials, std::vector<Result>& results) {
  const D3 offset = kOffset;
  for (double theta : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
    GrazeTally tally[kTriangleMethodCount];
    for (uint64_t i = 0; i < trials; ++i) {
      const Frame frame = randomFrame(rng);
      const D3 a = offset + frame.apply({0, 0, 0}), b = offset + frame.apply({1.3, 0.1, 0}),
               c = offset + frame.apply({0.4, 1.1, 0});
      const F3 af = narrow(a), bf = narrow(b), cf = narrow(c);
      // Every other ray aims outside (the smallest barycentric in [−0.6, −0.2]): a hit there is
      // spurious.
      const D3 p = (i & 1) ? sampleOutside(rng, widen(af), widen(bf), widen(cf))
                           : sampleInterior(rng, widen(af), widen(bf), widen(cf));
      const double phi = rng.uniform(0, 2 * M_PI), side = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const D3 dir = frame.apply({std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
                                  side * std::sin(theta)});
      const F3 o = narrow(p - dir), d = narrow(dir);
      runTriangleMethods(tally, o, d, af, bf, cf, triangleRef(o, d, af, bf, cf, 0.05L));
    }
    for (int m = 0; m < kTriangleMethodCount; ++m)
      results.push_back({"S7", triangleMethodName(m), "graze theta=" + decade(theta),
                         tally[m].failures(), tally[m].trials, tally[m].worst,
                         tally[m].note("barycentric margin 0.05")});
  }
}

// Rays at needles of aspect 1e2 … 1e5, aimed inside.
void needleTriangles(EngineRng& rng, uint64_t trials, std::vector<Result>& results) {
  const D3 offset = kOffset;
  for (double aspect : {1e2, 1e3, 1e4, 1e5}) {
    GrazeTally tally[kTriangleMethodCount];
    for (uint64_t i = 0; i < trials; ++i) {
      const Frame frame = randomFrame(rng);
      const D3 a = offset + frame.apply({0, 0, 0}), b = offset + frame.apply({1, 0, 0}),
               c = offset + frame.apply({0.5, 1 / aspect, 0});
      const F3 af = narrow(a), bf = narrow(b), cf = narrow(c);
      const D3 p = sampleInterior(rng, widen(af), widen(bf), widen(cf));
      const double elevation = rng.uniform(0.3, M_PI / 2), phi = rng.uniform(0, 2 * M_PI);
      const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
      const D3 dir = frame.apply({std::cos(elevation) * std::cos(phi),
                                  std::cos(elevation) * std::sin(phi), side * std::sin(elevation)});
      const F3 o = narrow(p - 2.0 * dir), d = narrow(dir);
      runTriangleMethods(tally, o, d, af, bf, cf, triangleRef(o, d, af, bf, cf, 0.05L));
    }
    for (int m = 0; m < kTriangleMethodCount; ++m)
      results.push_back({"S7", triangleMethodName(m), "needle aspect=" + decade(aspect),
                         tally[m].failures(), tally[m].trials, tally[m].worst,
                         tally[m].note("barycentric margin 0.05")});
  }
}

// Boxes: rays parallel, or nearly, to their faces.
void boxRays(EngineRng& rng, uint64_t trials, std::vector<Result>& results) {
  constexpr float inf = std::numeric_limits<float>::infinity();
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
          o[k] = float(fromBelow ? double(lo[k]) - rng.uniform(0.5, 3.0)
                                 : double(hi[k]) + rng.uniform(0.5, 3.0));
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
      tally.add(hits.count > 0, nan ? double(NAN) : double(hits.t[0]), 0, 0, ref.hit ? 1 : -1,
                ref.t, ref.sinTheta);
    }
    results.push_back({"S7", "box/float", names[kind], tally.failures(), tally.trials, tally.worst,
                       tally.note("exact agreement with the long double slab test")});
  }
}

// Cylinders: rays along (or nearly along) the axis.
void cylinderAxisRays(EngineRng& rng, uint64_t trials, std::vector<Result>& results) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  const D3 offset = kOffset;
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
        const F3 d = tiltValues[k] == 0
                         ? narrow(wf / length)
                         : narrow(glm::normalize(glm::normalize(wf) + tiltValues[k] * perp));
        const L3 oL = widenL(o), dL = widenL(d);
        for (int capped = 0; capped < 2; ++capped) {
          const CylinderRef nominal =
              cylinderRef(oL, dL, baseL, wL, 0, lengthL, LD(radius), capped != 0);
          const CylinderRef shrunk = cylinderRef(oL, dL, baseL, wL, 0.01L * lengthL,
                                                 0.99L * lengthL, 0.99L * LD(radius), capped != 0);
          const CylinderRef grown = cylinderRef(oL, dL, baseL, wL, -0.01L * lengthL,
                                                1.01L * lengthL, 1.01L * LD(radius), capped != 0);
          const int state = (shrunk.hit && nominal.hit) ? 1 : (!grown.hit && !nominal.hit) ? -1 : 0;
          const CylinderHits<float> hits =
              intersectCylinder(o, d, base, top, radius, capped != 0, 0.0f, inf);
          tally[capped].add(hits.count > 0, double(hits.t[0]), 0, 0, state, nominal.t,
                            nominal.sinIncidence);
        }
      }
      for (int capped = 1; capped >= 0; --capped)
        results.push_back(
            {"S7", capped ? "cylinder/float/capped" : "cylinder/float/open",
             std::string(oblique ? "cylinder oblique-axis" : "cylinder z-axis") +
                 " tilt=" + tilts[k],
             tally[capped].failures(), tally[capped].trials, tally[capped].worst,
             tally[capped].note("robust when the solid shrunk and grown by 1% agree")});
    }
  }
}

}  // namespace

// S7. Triangles (every test in float, watertight in double), boxes and cylinders (float routines).
//  - graze θ: a triangle with vertices (0,0,0), (1.3,0.1,0), (0.4,1.1,0) (size ~1) in a random
//  frame
//    offset by (0.3, 0.2, −0.1); the target point has barycentrics ≥ 0.2 (even rays) or its
//    smallest barycentric in [−0.6, −0.2] (odd rays); the ray comes from 1 unit away at angle θ to
//    the plane (random azimuth, either side). Reference: long double plane and barycentrics on the
//    float inputs; "robust" hit/miss when the smallest barycentric is beyond ±0.05, rays in between
//    count only for NaN.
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
  std::vector<Result> results;
  // one sequence through all four, in order
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 7);
  grazingTriangles(rng, trials, results);
  needleTriangles(rng, trials, results);
  boxRays(rng, trials, results);
  cylinderAxisRays(rng, trials, results);
  return results;
}

}  // namespace rt::stability
