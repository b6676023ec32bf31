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
  // The box around the 8 corners moved by the affine worldFromObject.
  Bounds3d transformed(const glm::dmat4& worldFromObject) const {
    Bounds3d out;
    for (int i = 0; i < 8; ++i)
      out.extend(glm::dvec3(worldFromObject * glm::dvec4(corner(i), 1.0)));
    return out;
  }
};

}  // namespace rt
