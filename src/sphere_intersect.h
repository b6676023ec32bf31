// Ray/sphere intersection as a plain function: used by Embree's user geometry and by any
// backend without Embree. Templated on the precision (float, or double for a reference).
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_error.h"

namespace rt {

template <class T>
struct SphereRoots {
  int count = 0;  // roots in the accepted interval, in increasing order
  T t[2] = {0, 0};
};

// Roots of |o + t·d − c|² = r² with t in (tMin, tMax), by the cancellation-free form of Ray
// Tracing Gems ch. 7: the discriminant from the closest-approach vector, one root from q, the
// other from c/q. A root within its own error bound of 0 is rejected, so a ray spawned from the
// sphere (origin offset by the hit's error bound) never re-hits it.
template <class T>
SphereRoots<T> intersectSphere(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                               const glm::vec<3, T>& center, T radius, T tMin, T tMax) {
  SphereRoots<T> result;
  const glm::vec<3, T> f = o - center;
  const T a = glm::dot(d, d);
  if (!(a > T(0))) return result;
  const T bHalf = -glm::dot(f, d);                // −b/2
  const glm::vec<3, T> l = f + (bHalf / a) * d;   // centre to the point of closest approach
  const T r2 = radius * radius;
  const T disc = a * (r2 - glm::dot(l, l));       // a·(discriminant/4), no catastrophic b² − ac
  if (disc < T(0)) return result;
  const T c = glm::dot(f, f) - r2;
  const T q = bHalf + std::copysign(std::sqrt(disc), bHalf);
  if (q == T(0)) return result;  // the ray starts at the centre of a zero-radius sphere
  T t0 = c / q;
  T t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  // Bound on a root's error: c carries most of it (|f|² and r² rounded, then subtracted).
  const T cError = gamma<T>(6) * (glm::dot(f, f) + r2);
  const T base = cError / std::abs(q);
  for (T t : {t0, t1}) {
    const T tError = base + gamma<T>(8) * std::abs(t);
    if (t > tMin && t > tError && t < tMax) result.t[result.count++] = t;
  }
  return result;
}

}  // namespace rt
