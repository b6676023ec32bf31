// Few analytic shapes of a kind tested in a loop beside the BVH, as the planes are, instead of as
// Embree user geometry. Each ray first meets every looped shape's box (the padded bounds Embree
// would have built its BVH over, slabs in double with a relative margin), and only a ray through
// the box runs the shape's own test: the same routine on the same interval as the Embree
// callbacks (analyticIntersect, analyticOccluded), so a hit is the one the BVH would have found.
// bench/results/shape_loop.md charts the two against the count. Private to the Embree backend.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "analytic_shapes.h"
#include "backend_rules.h"
#include "shadow_accumulator.h"

namespace rt {

class AnalyticLoop {
 public:
  // The shapes of every kind with at most `upTo` in the scene; kinds() has a bit per such kind.
  AnalyticLoop(const Scene& scene, size_t upTo) {
    forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
      const std::vector<Shape>& shapes = shapesOf<Shape>(scene);
      if (shapes.empty() || shapes.size() > upTo) return;
      kinds_ |= 1u << unsigned(ShapeTraits<Shape>::kind);
      for (size_t i = 0; i < shapes.size(); ++i) {
        glm::vec3 lo, hi;
        analyticBounds(shapes[i], scene, lo, hi);
        boxes_.push_back({glm::dvec3(lo), glm::dvec3(hi), ShapeTraits<Shape>::kind, uint32_t(i)});
      }
    });
  }

  uint32_t kinds() const { return kinds_; }
  bool loops(ShapeKind kind) const { return kinds_ & (1u << unsigned(kind)); }

  // The closest hit with t in (tNear, the current hit's t or ray.tMax), which becomes `hit`: its
  // part in prim and, as the callback carries it, in u.
  // Out of line, as is blocks(): the common scene has nothing looped and pays one test per ray.
  [[gnu::noinline]] void closest(const Scene& scene, const Ray& ray, float tNear,
                                 const QuadraticForms& forms, Hit& hit) const {
    const Slabs slabs(ray);
    for (const Box& box : boxes_) {
      const float tMax = hit.found() ? hit.t : ray.tMax;
      if (!slabs.meets(box, tMax)) continue;
      visitAnalyticShape(scene, box.kind, box.index, [&](const auto& shape) {
        const AnalyticHits hits =
            intersectAnalytic(shape, scene, ray.origin, ray.direction, tNear, tMax, forms);
        if (hits.count == 0) return;
        hit = Hit{.t = hits.t[0],
                  .kind = box.kind,
                  .shape = box.index,
                  .prim = hits.part[0],
                  .u = float(hits.part[0]),
                  .v = 0.0f};
      });
    }
  }

  // Whether an opaque looped shape blocks the shadow ray; translucent roots join `crossings`.
  [[gnu::noinline]] bool blocks(const Scene& scene, const Ray& ray, float tNear,
                                const QuadraticForms& forms, ShadowAccumulator& crossings) const {
    const Slabs slabs(ray);
    bool blocked = false;
    for (const Box& box : boxes_) {
      if (!slabs.meets(box, ray.tMax)) continue;
      visitAnalyticShape(scene, box.kind, box.index, [&](const auto& shape) {
        const AnalyticHits hits =
            intersectAnalytic(shape, scene, ray.origin, ray.direction, tNear, ray.tMax, forms);
        for (int k = 0; k < hits.count && !blocked; ++k)
          blocked = offerAnalytic(scene, shape, box.index, uint32_t(k), hits.part[k], hits.t[k],
                                  ray, crossings) == Offer::Blocks;
      });
      if (blocked) return true;
    }
    return false;
  }

 private:
  struct Box {
    glm::dvec3 lo, hi;
    ShapeKind kind;
    uint32_t index;
  };

  // A ray's slab test in double: its origin and reciprocal direction once per ray.
  struct Slabs {
    glm::dvec3 o, inv;
    explicit Slabs(const Ray& ray) : o(ray.origin), inv(1.0 / glm::dvec3(ray.direction)) {}
    // Whether the ray may meet the box at t in [0, tMax], widened by a relative 1e-9 (the
    // divisions' and subtractions' rounding is 1e-16): false only for a ray that misses it.
    bool meets(const Box& b, float tMax) const {
      double enter = 0.0, exit = double(tMax);
      for (int k = 0; k < 3; ++k) {
        if (std::isinf(inv[k])) {  // parallel to the slab: inside it or never
          if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
          continue;
        }
        double t0 = (b.lo[k] - o[k]) * inv[k], t1 = (b.hi[k] - o[k]) * inv[k];
        if (t0 > t1) std::swap(t0, t1);
        enter = std::max(enter, t0);
        exit = std::min(exit, t1);
      }
      return enter <= exit + 1e-9 * (std::abs(exit) + std::abs(enter));
    }
  };

  std::vector<Box> boxes_;
  uint32_t kinds_ = 0;
};

}  // namespace rt
