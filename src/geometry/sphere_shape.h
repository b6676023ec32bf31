// The sphere as an analytic shape (shape_traits.h): the routine of sphere_intersect.h on
// Scene::spheres.
#pragma once

#include <glm/geometric.hpp>

#include "shape_traits.h"
#include "sphere_intersect.h"

namespace rt {

// A sphere's roots as an analytic shape's hits (part 0).
template <class T>
BasicAnalyticHits<T> sphereHits(const SphereRoots<T>& r) {
  BasicAnalyticHits<T> h;
  h.count = r.count;
  for (int i = 0; i < r.count; ++i) h.t[i] = r.t[i];
  return h;
}

template <>
struct ShapeTraits<Sphere> {
  static constexpr ShapeKind kind = ShapeKind::Sphere;
  static constexpr const char* name = "sphere";
  static constexpr const char* plural = "spheres";
  static const std::vector<Sphere>& all(const Scene& scene) { return scene.spheres; }
  static std::vector<Sphere>& all(Scene& scene) { return scene.spheres; }

  template <class T>
  static BasicAnalyticHits<T> roots(const Sphere& s, const glm::vec<3, T>& o,
                                    const glm::vec<3, T>& d, T tMin, T tMax,
                                    const QuadraticForms& f) {
    return sphereHits(
        intersectSphere<T>(o, d, glm::vec<3, T>(s.center), T(s.radius), tMin, tMax, f.sphere));
  }

  static Bounds3d objectBounds(const Sphere& s) {
    return {glm::dvec3(s.center) - double(s.radius), glm::dvec3(s.center) + double(s.radius)};
  }

  static ObjectSpacePoint project(const Sphere& s, const glm::dvec3& p, uint8_t) {
    const glm::dvec3 c(s.center);
    glm::dvec3 local = p - c;
    const double len = glm::length(local);
    local = len > 0.0 ? local / len : glm::dvec3(0, 1, 0);
    return {c + double(s.radius) * local, local};
  }
};

// ShapeTraits<Sphere>::project on each lane (std::experimental::simd of doubles): the point on
// the sphere nearest p and its unit normal, in project's operations and order.
template <class Lanes>
void projectOnSphereLanes(const Lanes p[3], const Lanes c[3], const Lanes& radius, Lanes q[3],
                          Lanes n[3]) {
  Lanes local[3];
  for (int a = 0; a < 3; ++a) local[a] = p[a] - c[a];
  const Lanes len = sqrt(local[0] * local[0] + local[1] * local[1] + local[2] * local[2]);
  const auto positive = len > 0.0;
  for (int a = 0; a < 3; ++a) {
    n[a] = a == 1 ? 1.0 : 0.0;  // a zero-length offset: (0, 1, 0)
    where(positive, n[a]) = local[a] / len;
    q[a] = c[a] + radius * n[a];
  }
}

}  // namespace rt
