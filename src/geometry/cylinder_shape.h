// The cylinder as an analytic shape (shape_traits.h): the routine of cylinder_intersect.h on
// Scene::cylinders.
#pragma once

#include <algorithm>

#include <glm/geometric.hpp>

#include "cylinder_intersect.h"
#include "shape_traits.h"

namespace rt {

template <>
struct ShapeTraits<Cylinder> {
  static constexpr ShapeKind kind = ShapeKind::Cylinder;
  static constexpr const char* name = "cylinder";
  static constexpr const char* plural = "cylinders";
  static const std::vector<Cylinder>& all(const Scene& scene) { return scene.cylinders; }
  static std::vector<Cylinder>& all(Scene& scene) { return scene.cylinders; }

  template <class T>
  static BasicAnalyticHits<T> roots(const Cylinder& c, const glm::vec<3, T>& o,
                                    const glm::vec<3, T>& d, T tMin, T tMax,
                                    const QuadraticForms& f) {
    const CylinderHits<T> r =
        intersectCylinder<T>(o, d, glm::vec<3, T>(c.base), glm::vec<3, T>(c.top), T(c.radius),
                             c.caps, tMin, tMax, f.cylinder);
    BasicAnalyticHits<T> h;
    h.count = std::min(r.count, 4);
    for (int i = 0; i < h.count; ++i) h.t[i] = r.t[i], h.part[i] = r.part[i];
    return h;
  }

  static Bounds3d objectBounds(const Cylinder& c) {
    // Each end disc extends radius·√(1 − w_i²) along axis i.
    const glm::dvec3 base(c.base), top(c.top);
    const glm::dvec3 w = glm::normalize(top - base);
    const glm::dvec3 e = double(c.radius) * glm::sqrt(glm::max(glm::dvec3(0.0), 1.0 - w * w));
    return {glm::min(base, top) - e, glm::max(base, top) + e};
  }

  static ObjectSpacePoint project(const Cylinder& c, const glm::dvec3& p, uint8_t part) {
    const glm::dvec3 base(c.base), top(c.top);
    const glm::dvec3 q = projectOntoCylinder<double>(p, base, top, double(c.radius), part);
    return {q, cylinderNormal<double>(q, base, top, double(c.radius), part)};
  }
};

}  // namespace rt
