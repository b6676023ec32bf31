// What every analytic shape provides, as ShapeTraits<Shape> in its own *_shape.h: how the scene
// holds it, what it is called, and its intersection, bounds and surface in object space.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "bounds3d.h"
#include "quadratic_form.h"
#include "scene.h"

namespace rt {

template <class T>
struct BasicAnalyticHits {
  int count = 0;  // in increasing t
  T t[4] = {0, 0, 0, 0};
  uint8_t part[4] = {0, 0, 0, 0};  // the cylinder's side or cap, the box's face; 0 for spheres
};
using AnalyticHits = BasicAnalyticHits<float>;

// The surface point of a hit in object space, in double: on the surface, with its outward normal.
struct ObjectSpacePoint {
  glm::dvec3 p;
  glm::dvec3 n;  // unit
};

// Specialised for each analytic shape with these members:
//   static constexpr ShapeKind kind;
//   static constexpr const char* name;    // "sphere": the ray tree's word for it
//   static constexpr const char* plural;  // "spheres": its count's key in --stats
//   static const std::vector<Shape>& all(const Scene&);  // and the same for a Scene&
//   template <class T> static BasicAnalyticHits<T> roots(const Shape&, const glm::vec<3, T>& o,
//       const glm::vec<3, T>& d, T tMin, T tMax, const QuadraticForms&);  // object space
//   static Bounds3d objectBounds(const Shape&);
//   static ObjectSpacePoint project(const Shape&, const glm::dvec3& p, uint8_t part);
template <class Shape>
struct ShapeTraits;

}  // namespace rt
