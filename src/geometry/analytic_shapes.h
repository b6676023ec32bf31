// Every analytic shape of shape_kinds.h behind one world-space interface: the ray goes into the
// shape's object space (when it has a transform), its traits' routine finds the roots, and the
// surface point comes back out. Shared by the Embree user geometry and the naive backend.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_error.h"
#include "scene.h"
#include "shape_kinds.h"

namespace rt {

// Hits of the world-space ray o + t·d with t in (tMin, tMax). An affine map keeps t, so the
// object-space ray needs no renormalisation; it is formed in double and rounded once.
// In precision T (float for rendering, double for a reference).
template <class T, class Shape>
BasicAnalyticHits<T> intersectAnalyticAs(const Shape& shape, const Scene& scene,
                                         const glm::vec<3, T>& o, const glm::vec<3, T>& d, T tMin,
                                         T tMax, const QuadraticForms& forms = {}) {
  if (shape.transform == kNoTransform)
    return ShapeTraits<Shape>::template roots<T>(shape, o, d, tMin, tMax, forms);
  const AffineTransform& m = scene.transforms[shape.transform];
  const glm::vec<3, T> oObj(m.pointToObject(glm::dvec3(o)));
  const glm::vec<3, T> dObj(m.vectorToObject(glm::dvec3(d)));
  return ShapeTraits<Shape>::template roots<T>(shape, oObj, dObj, tMin, tMax, forms);
}

template <class Shape>
AnalyticHits intersectAnalytic(const Shape& shape, const Scene& scene, const glm::vec3& o,
                               const glm::vec3& d, float tMin, float tMax,
                               const QuadraticForms& forms = {}) {
  return intersectAnalyticAs<float>(shape, scene, o, d, tMin, tMax, forms);
}

// World-space bounds, padded by a relative 1e-6 so rounding to float never cuts the shape.
template <class Shape>
void analyticBounds(const Shape& shape, const Scene& scene, glm::vec3& lower, glm::vec3& upper) {
  Bounds3d b = ShapeTraits<Shape>::objectBounds(shape);
  if (shape.transform != kNoTransform)
    b = b.transformed(scene.transforms[shape.transform].worldFromObject());
  const double pad =
      1e-6 * (glm::length(b.hi - b.lo) + std::max(glm::length(b.lo), glm::length(b.hi)));
  lower = glm::vec3(b.lo - pad);
  upper = glm::vec3(b.hi + pad);
}

struct AnalyticSurface {
  // world point, its error bound, unit outward normal, object point
  glm::vec3 p, pError, n, pattern;
  glm::dvec3 nExact;       // n before its rounding to float
  glm::dvec3 objectPoint;  // on the shape in its own coordinates (scene.origin not added back)
};

// The world surface point of a hit at t on `part`: found in object space in double, projected onto
// the shape, carried back to world and rounded once, so its error bound is the rounding's.
template <class Shape>
AnalyticSurface analyticSurface(const Shape& shape, const Scene& scene, const glm::vec3& o,
                                const glm::vec3& d, float t, uint8_t part) {
  const bool moved = shape.transform != kNoTransform;
  static const AffineTransform identity;  // built once: two 4×4 and a 3×3 matrix in double
  const AffineTransform& m = moved ? scene.transforms[shape.transform] : identity;
  const glm::dvec3 oObj = moved ? m.pointToObject(glm::dvec3(o)) : glm::dvec3(o);
  const glm::dvec3 dObj = moved ? m.vectorToObject(glm::dvec3(d)) : glm::dvec3(d);
  const ObjectSpacePoint q = ShapeTraits<Shape>::project(shape, oObj + double(t) * dObj, part);
  const glm::dvec3 p = moved ? m.pointToWorld(q.p) : q.p;
  const glm::dvec3 n = moved ? glm::normalize(m.normalToWorld(q.n)) : q.n;
  AnalyticSurface s;
  s.p = glm::vec3(p);
  // The double work errs relative to the magnitudes it combined; rounding to float dominates.
  const glm::dvec3 objectScale =
      glm::abs(oObj) + std::abs(double(t)) * glm::abs(dObj) + glm::abs(q.p);
  const glm::dvec3 worldScale = moved ? m.magnitude(objectScale) : objectScale;
  s.pError = glm::vec3(double(gamma<float>(2)) * glm::abs(p) + gamma<double>(32) * worldScale);
  s.n = glm::vec3(n);
  s.nExact = n;
  // object space: the file's world when unmoved
  s.pattern = glm::vec3(moved ? q.p : q.p + scene.origin);
  s.objectPoint = q.p;
  return s;
}

}  // namespace rt
