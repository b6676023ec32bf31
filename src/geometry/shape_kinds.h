// The one list of analytic shapes. Every dispatch over them (Embree's user geometry and filters,
// the naive backend's loops, surface interaction, the ray tree, the stats) folds over
// AnalyticShapes, so a new shape is its own *_shape.h plus one entry here (docs/architecture.md).
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

#include "box_shape.h"
#include "cylinder_shape.h"
#include "sphere_shape.h"

namespace rt {

template <class... Shapes>
struct ShapeList {
  static constexpr size_t size = sizeof...(Shapes);
};

// In this order the backends attach and test them (ties between equal t keep the first).
using AnalyticShapes = ShapeList<Sphere, Cylinder, Box>;

template <class Shape>
const std::vector<Shape>& shapesOf(const Scene& scene) {
  return ShapeTraits<Shape>::all(scene);
}
template <class Shape>
std::vector<Shape>& shapesOf(Scene& scene) {
  return ShapeTraits<Shape>::all(scene);
}

// f(std::type_identity<Shape>{}) for each analytic shape, in list order.
template <class F>
void forEachAnalyticShape(F&& f) {
  [&]<class... Shapes>(ShapeList<Shapes...>) {
    (f(std::type_identity<Shapes>{}), ...);
  }(AnalyticShapes{});
}

// f(shape) for the analytic shape of `kind` at `index` in the scene; false (f not called) when
// `kind` is no analytic shape's.
template <class F>
bool visitAnalyticShape(const Scene& scene, ShapeKind kind, uint32_t index, F&& f) {
  bool found = false;
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    if (!found && kind == ShapeTraits<Shape>::kind) {
      found = true;
      f(shapesOf<Shape>(scene)[index]);
    }
  });
  return found;
}

}  // namespace rt
