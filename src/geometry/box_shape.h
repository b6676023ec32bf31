// The axis-aligned box as an analytic shape (shape_traits.h): the slab routine of
// box_intersect.h on Scene::boxes.
#pragma once

#include "box_intersect.h"
#include "shape_traits.h"

namespace rt {

template <>
struct ShapeTraits<Box> {
  static constexpr ShapeKind kind = ShapeKind::Box;
  static constexpr const char* name = "box";
  static constexpr const char* plural = "boxes";
  static const std::vector<Box>& all(const Scene& scene) { return scene.boxes; }
  static std::vector<Box>& all(Scene& scene) { return scene.boxes; }

  template <class T>
  static BasicAnalyticHits<T> roots(const Box& b, const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                    T tMin, T tMax, const QuadraticForms&) {
    const BoxHits<T> r =
        intersectBox<T>(o, d, glm::vec<3, T>(b.min), glm::vec<3, T>(b.max), tMin, tMax);
    BasicAnalyticHits<T> h;
    h.count = r.count;
    for (int i = 0; i < r.count; ++i) h.t[i] = r.t[i], h.part[i] = r.face[i];
    return h;
  }

  static Bounds3d objectBounds(const Box& b) { return {glm::dvec3(b.min), glm::dvec3(b.max)}; }

  static ObjectSpacePoint project(const Box& b, const glm::dvec3& p, uint8_t face) {
    return {projectOntoBox<double>(p, glm::dvec3(b.min), glm::dvec3(b.max), face),
            boxNormal<double>(face)};
  }
};

}  // namespace rt
