// What the analytic stability cases (S5, S6, S7, S9) share: long double references computed from
// the same float inputs the methods see, a portable generator, and parameter names.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_error.h"

namespace rt::stability {

using F3 = glm::vec3;
using D3 = glm::dvec3;
using L3 = glm::vec<3, long double>;
using LD = long double;

constexpr float kFloatEps = std::numeric_limits<float>::epsilon();

// Exact widening to long double, out of line like widen() and narrow() in float_error.h.
[[gnu::noinline]] inline L3 widenL(const F3& v) { return L3(LD(v.x), LD(v.y), LD(v.z)); }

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

inline std::string decade(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "1e%d", int(std::lround(std::log10(value))));
  return buffer;
}

inline std::string count(const char* name, uint64_t n) {
  return std::string(name) + "=" + std::to_string(n);
}

// ---------------------------------------------------------------------------------------------
// Long double references.

// Roots of |o + t·d − c|² = r² by the closest-approach form; false when the line misses.
inline bool sphereRootsRef(const L3& o, const L3& d, const L3& c, LD r, LD& t0, LD& t1) {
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
// as intersectCylinder; slabLo/slabHi are the cap planes' axial coordinates (0 and |axis|
// nominally) so that a caller can shrink or grow the solid; sinIncidence is the sine of the angle
// between the ray and the surface it enters.
struct CylinderRef {
  bool hit = false;
  LD t = 0;
  LD sinIncidence = 1;
};

inline CylinderRef cylinderRef(const L3& o, const L3& d, const L3& base, const L3& w, LD slabLo,
                               LD slabHi, LD r, bool caps) {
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

// A rotation taking (x, y, z) to a random orthonormal frame, applied in double.
struct Frame {
  D3 x, y, z;
  D3 apply(const D3& p) const { return p.x * x + p.y * y + p.z * z; }
};
inline Frame randomFrame(EngineRng& rng) {
  const D3 z = rng.unitVector();
  const D3 x = rng.perpendicularTo(z);
  return {x, glm::cross(z, x), z};
}

}  // namespace rt::stability
