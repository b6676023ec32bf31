// An axis-aligned box in double: around points, around other boxes, around a box moved by a
// transform.
#pragma once

#include <limits>

#include <glm/common.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace rt {

struct Bounds3d {
  // Empty until extended: every point is below lo and above hi.
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};

  // Min and max are exact, so a box does not depend on the precision it is built in.
  void extend(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Bounds3d& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return !(lo.x <= hi.x); }
  // halves first: no overflow near the range's end
  glm::dvec3 center() const { return 0.5 * lo + 0.5 * hi; }
  // Corner i of 0..7: bit 0 takes x from hi, bit 1 y, bit 2 z.
  glm::dvec3 corner(int i) const {
    return {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
  }
  // The box around the 8 corners moved by the affine worldFromObject, with the bits of moving
  // each corner as glm does, ((m0·x + m1·y) + (m2·z + m3)), and taking the least and greatest:
  // rounding is monotonic in each operand, so per row the least corner sums the least products
  // (and so on up), in the same order. Only a zero coordinate's sign may differ.
  Bounds3d transformed(const glm::dmat4& worldFromObject) const {
    if (empty()) return {};
    const glm::dmat4& m = worldFromObject;
    Bounds3d out;
    for (int r = 0; r < 3; ++r) {
      double least[3], greatest[3];
      for (int axis = 0; axis < 3; ++axis) {
        const double a = m[axis][r] * lo[axis], b = m[axis][r] * hi[axis];
        least[axis] = glm::min(a, b);
        greatest[axis] = glm::max(a, b);
      }
      out.lo[r] = (least[0] + least[1]) + (least[2] + m[3][r]);
      out.hi[r] = (greatest[0] + greatest[1]) + (greatest[2] + m[3][r]);
    }
    return out;
  }
};

}  // namespace rt
