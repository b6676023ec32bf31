// Texture coordinates of the shapes' natural parameterisations (docs/scene-format.md, "Texture
// coordinates of the shapes"): the sphere's longitude and latitude, the cylinder's angle and
// height, the box's faces, the plane's own 2-D coordinates. In object space and double, for the
// hit point and for its neighbours one footprint step away alike.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "cylinder_intersect.h"
#include "scene.h"
#include "tangent_frame.h"

namespace rt {

// Two unit vectors a, b with (a, w, b) right-handed about the unit w, the double counterpart of
// tangentFrame's (a = t1, b = −t2): for w = +y, a = +x and b = +z.
inline void axisFrame(const glm::dvec3& w, glm::dvec3& a, glm::dvec3& b) {
  tangentFrame(w, a, b);
  b = -b;
}

// u = 0.5 + atan2(x, z) / 2π: 0.5 where x = 0 < z, growing from +z towards +x, the seam (0 and 1)
// where x = 0 > z.
inline double longitudeU(double x, double z) {
  return 0.5 + std::atan2(x, z) * (0.5 * std::numbers::inv_pi);
}

// Sphere: (longitude about the object's y axis, polar angle from +y / π).
inline glm::dvec2 shapeUv(const Sphere& s, const glm::dvec3& p, uint8_t) {
  glm::dvec3 local = p - glm::dvec3(s.center);
  const double len = glm::length(local);
  local = len > 0.0 ? local / len : glm::dvec3(0, 1, 0);
  return {longitudeU(local.x, local.z),
          std::acos(std::clamp(local.y, -1.0, 1.0)) / std::numbers::pi};
}

// Cylinder: on the side (longitude about the axis in axisFrame's a and b, distance from the top
// over the length); on a cap, its disc's coordinates along a and b, [−radius, radius] to [0, 1].
inline glm::dvec2 shapeUv(const Cylinder& c, const glm::dvec3& p, uint8_t part) {
  const glm::dvec3 base(c.base), axis = glm::dvec3(c.top) - base;
  const double length = glm::length(axis);
  if (!(length > 0.0)) return glm::dvec2(0.0);
  const glm::dvec3 w = axis / length, g = p - base;
  glm::dvec3 a, b;
  axisFrame(w, a, b);
  const double x = glm::dot(g, a), z = glm::dot(g, b);
  if (part != kCylinderSide) {
    const double diameter = 2.0 * double(c.radius);
    return {0.5 + x / diameter, 0.5 + z / diameter};
  }
  return {longitudeU(x, z), 1.0 - glm::dot(g, w) / length};
}

// Box: on each face its two in-plane coordinates, each over the face's extent to [0, 1], turned so
// that the face reads the right way round from outside (the side faces upright along +y).
inline glm::dvec2 shapeUv(const Box& box, const glm::dvec3& p, uint8_t face) {
  const glm::dvec3 lo(box.min), size = glm::dvec3(box.max) - lo;
  glm::dvec3 f;  // (p − min) / size per axis, 0 across a flat one
  for (int i = 0; i < 3; ++i) f[i] = size[i] > 0.0 ? (p[i] - lo[i]) / size[i] : 0.0;
  switch (face) {
    case 0: return {f.z, 1.0 - f.y};        // −x
    case 1: return {1.0 - f.z, 1.0 - f.y};  // +x
    case 2: return {f.x, 1.0 - f.z};        // −y
    case 3: return {f.x, f.z};              // +y
    case 4: return {1.0 - f.x, 1.0 - f.y};  // −z
    default: return {f.x, 1.0 - f.y};       // +z
  }
}

// Plane: its pattern coordinates (u, v, 0) along tangentFrame's t1 and t2, as (u, −v), so that the
// image reads the right way round from the side the normal points to.
inline glm::vec2 planeUv(const glm::vec3& pattern) { return {pattern.x, -pattern.y}; }

// Whether u is a longitude, whose differences are taken the short way round the seam.
inline bool periodicU(const Sphere&, uint8_t) { return true; }
inline bool periodicU(const Cylinder&, uint8_t part) { return part == kCylinderSide; }
inline bool periodicU(const Box&, uint8_t) { return false; }

// The change of uv from `from` to `to` on `part`, a longitude's difference wrapped into
// [−0.5, 0.5): the two sides of the seam are neighbours, not a whole image apart.
template <class Shape>
glm::vec2 uvChange(const Shape& shape, uint8_t part, const glm::dvec2& from, const glm::dvec2& to) {
  glm::dvec2 d = to - from;
  if (periodicU(shape, part)) d.x -= std::floor(d.x + 0.5);
  return glm::vec2(d);
}

}  // namespace rt
