// Ray/axis-aligned-box intersection as plain functions, in the box's object space: used by
// Embree's user geometry (per ray lane) and by any backend without Embree. Templated on the
// precision (float, or double for a reference). No allocation, no virtual calls, no exceptions.
//
// The box [min, max] (min < max componentwise) is a closed solid, intersected by the slab method.
// Boundary decisions:
//  - A direction component equal to ±0 makes the ray parallel to that slab: it is inside the slab
//    for all t when min ≤ o ≤ max on that axis, and never otherwise. This case is decided by that
//    comparison, never by (plane − o)/0, so neither 0/0 nor 0·∞ can produce a NaN. In particular
//    a ray lying exactly in the plane of a face, parallel to it, is inside that slab (the face
//    belongs to the box) and hits the box where it crosses the faces adjoining that one.
//  - Ties go to the lowest axis: a ray entering (or leaving) exactly through an edge or corner
//    reports the face of the first of the tied slabs, in the order x, y, z.
//  - A ray touching the box in a single point (along an edge or at a corner, from outside)
//    returns that t twice, as entry and exit, as a tangent ray does for the sphere.
// Plane distances are divided by d rather than multiplied by 1/d, so a tiny d overflows the
// quotient to a correctly signed infinity instead of turning a zero numerator into 0·∞.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/vec3.hpp>

#include "float_error.h"

namespace rt {

template <class T>
struct BoxHits {
  int count = 0;  // hits in the accepted interval, in increasing order
  T t[2] = {0, 0};
  uint8_t face[2] = {0, 0};  // 0..5 = −x, +x, −y, +y, −z, +z
};

// Entry and exit of o + t·d through the box, those with t in (tMin, tMax), in increasing order.
// Each t = (plane − o)/d is two roundings from exact, with an exact sign: its error is at most
// γ₂·|t|, so rejecting a root within its own error of 0 (as intersectSphere does) amounts to
// rejecting t ≤ 0, and a ray spawned from a face with its origin offset off it never re-hits it.
template <class T>
BoxHits<T> intersectBox(const glm::vec<3, T>& o, const glm::vec<3, T>& d, const glm::vec<3, T>& min,
                        const glm::vec<3, T>& max, T tMin, T tMax) {
  constexpr T inf = std::numeric_limits<T>::infinity();
  BoxHits<T> result;
  T tEnter = -inf, tExit = inf;
  uint8_t enterFace = 0, exitFace = 0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == T(0)) {
      if (!(o[i] >= min[i] && o[i] <= max[i])) return result;  // parallel, outside the slab
      continue;
    }
    const bool negative = d[i] < T(0);
    const T tNear = ((negative ? max[i] : min[i]) - o[i]) / d[i];
    const T tFar = ((negative ? min[i] : max[i]) - o[i]) / d[i];
    if (!(tNear <= tFar)) return result;  // only for NaN input
    if (tNear > tEnter) {
      tEnter = tNear;
      enterFace = uint8_t(2 * i + (negative ? 1 : 0));
    }
    if (tFar < tExit) {
      tExit = tFar;
      exitFace = uint8_t(2 * i + (negative ? 0 : 1));
    }
  }
  if (!(tEnter <= tExit)) return result;
  const T tEnd[2] = {tEnter, tExit};
  const uint8_t faces[2] = {enterFace, exitFace};
  for (int k = 0; k < 2; ++k) {
    const T t = tEnd[k];
    const T tError = gamma<T>(2) * std::abs(t);
    if (t > tMin && t > tError && t < tMax) {
      result.t[result.count] = t;
      result.face[result.count] = faces[k];
      ++result.count;
    }
  }
  return result;
}

// Outward unit normal of a face (0..5 = −x, +x, −y, +y, −z, +z).
template <class T>
glm::vec<3, T> boxNormal(uint8_t face) {
  glm::vec<3, T> n(0);
  n[face / 2] = (face & 1) ? T(1) : T(-1);
  return n;
}

// Moves a computed hit point back onto its face: the face's coordinate is set exactly to the
// face's plane and the other two are clamped into the face, so the result lies exactly on the box.
template <class T>
glm::vec<3, T> projectOntoBox(const glm::vec<3, T>& p, const glm::vec<3, T>& min,
                              const glm::vec<3, T>& max, uint8_t face) {
  glm::vec<3, T> q(std::clamp(p.x, min.x, max.x), std::clamp(p.y, min.y, max.y),
                   std::clamp(p.z, min.z, max.z));
  const int axis = face / 2;
  q[axis] = (face & 1) ? max[axis] : min[axis];
  return q;
}

}  // namespace rt
