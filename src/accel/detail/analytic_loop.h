// Few analytic shapes of a kind tested in a loop beside the BVH, as the planes are, instead of as
// Embree user geometry. Each ray first meets every looped shape's box (the padded bounds Embree
// would have built its BVH over, slabs in double with a relative margin), and only a ray through
// the box runs the shape's own test: the same routine on the same interval as the Embree
// callbacks (analyticIntersect, analyticOccluded), so a hit is the one the BVH would have found.
// A packet's rays meet the untransformed spheres eight at a time (sphere_intersect_lanes.h), the
// routine itself in SIMD lanes with the scalar one's bits and no box first.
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
#include "sphere_intersect_lanes.h"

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

  // What closest() gives each of rays[0, n), the untransformed spheres eight rays at a time.
  [[gnu::noinline]] void closestLanes(const Scene& scene, const Ray* rays, size_t n, float tNear,
                                      const QuadraticForms& forms, Hit* hits) const {
    for (size_t first = 0; first < n; first += kLanes) {
      const size_t m = std::min(kLanes, n - first);
      if (forms.sphere != QuadraticForm::Stable || m < 2) {
        for (size_t k = 0; k < m; ++k)
          closest(scene, rays[first + k], tNear, forms, hits[first + k]);
        continue;
      }
      const RayLanes lanes = load(rays + first, m);
      alignas(32) float tMax[kLanes];
      for (size_t k = 0; k < kLanes; ++k) {
        const size_t i = first + std::min(k, m - 1);
        tMax[k] = hits[i].found() ? hits[i].t : rays[i].tMax;
      }
      for (const Box& box : boxes_) {
        if (!inLanes(scene, box)) {
          for (size_t k = 0; k < m; ++k) {
            Hit& hit = hits[first + k];
            closestIn(scene, box, rays[first + k], tNear, forms, Slabs(rays[first + k]), hit);
            if (hit.found()) tMax[k] = hit.t;
          }
          continue;
        }
        const Sphere& sphere = scene.spheres[box.index];
        const SphereLaneRoots roots = sphereRoots(sphere, lanes, tNear, tMax);
        if (none_of(roots.one || roots.rescue)) continue;
        for (size_t k = 0; k < m; ++k) {
          float t = roots.first[k];
          if (!roots.one[k]) {
            if (!roots.rescue[k]) continue;
            const Ray& ray = rays[first + k];
            const AnalyticHits h =
                intersectAnalytic(sphere, scene, ray.origin, ray.direction, tNear, tMax[k], forms);
            if (h.count == 0) continue;
            t = h.t[0];
          }
          hits[first + k] = Hit{.t = t, .kind = ShapeKind::Sphere, .shape = box.index};
          tMax[k] = t;
        }
      }
    }
  }

  // What blocks() answers for each of rays[0, n) not yet blocked[k], into blocked[k]; the
  // untransformed spheres eight rays at a time.
  [[gnu::noinline]] void blocksLanes(const Scene& scene, const Ray* rays, size_t n, float tNear,
                                     const QuadraticForms& forms, ShadowAccumulator* crossings,
                                     bool* blocked) const {
    for (size_t first = 0; first < n; first += kLanes) {
      const size_t m = std::min(kLanes, n - first);
      if (forms.sphere != QuadraticForm::Stable || m < 2) {
        for (size_t k = first; k < first + m; ++k)
          blocked[k] = blocked[k] || blocks(scene, rays[k], tNear, forms, crossings[k]);
        continue;
      }
      const RayLanes lanes = load(rays + first, m);
      alignas(32) float tMax[kLanes];
      for (size_t k = 0; k < kLanes; ++k) tMax[k] = rays[first + std::min(k, m - 1)].tMax;
      for (const Box& box : boxes_) {
        if (!inLanes(scene, box)) {
          for (size_t k = first; k < first + m; ++k)
            if (!blocked[k])
              blocked[k] =
                  blocksIn(scene, box, rays[k], tNear, forms, Slabs(rays[k]), crossings[k]);
          continue;
        }
        const Sphere& sphere = scene.spheres[box.index];
        const SphereLaneRoots roots = sphereRoots(sphere, lanes, tNear, tMax);
        if (none_of(roots.one || roots.rescue)) continue;
        for (size_t k = 0; k < m; ++k) {
          const size_t i = first + k;
          if (blocked[i] || !(roots.one[k] || roots.rescue[k])) continue;
          AnalyticHits h;
          h.count = laneRoots(roots, int(k), h.t);
          if (roots.rescue[k])
            h = intersectAnalytic(sphere, scene, rays[i].origin, rays[i].direction, tNear,
                                  rays[i].tMax, forms);
          for (int r = 0; r < h.count && !blocked[i]; ++r)
            blocked[i] = offerAnalytic(scene, sphere, box.index, uint32_t(r), h.part[r], h.t[r],
                                       rays[i], crossings[i]) == Offer::Blocks;
        }
      }
    }
  }
  bool loops(ShapeKind kind) const { return kinds_ & (1u << unsigned(kind)); }

  // The closest hit with t in (tNear, the current hit's t or ray.tMax), which becomes `hit`: its
  // part in prim and, as the callback carries it, in u.
  // Out of line, as is blocks(): the common scene has nothing looped and pays one test per ray.
  [[gnu::noinline]] void closest(const Scene& scene, const Ray& ray, float tNear,
                                 const QuadraticForms& forms, Hit& hit) const {
    const Slabs slabs(ray);
    for (const Box& box : boxes_) closestIn(scene, box, ray, tNear, forms, slabs, hit);
  }

  // Whether an opaque looped shape blocks the shadow ray; translucent roots join `crossings`.
  [[gnu::noinline]] bool blocks(const Scene& scene, const Ray& ray, float tNear,
                                const QuadraticForms& forms, ShadowAccumulator& crossings) const {
    const Slabs slabs(ray);
    for (const Box& box : boxes_)
      if (blocksIn(scene, box, ray, tNear, forms, slabs, crossings)) return true;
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

  static constexpr size_t kLanes = kFloatLanes;

  // Whether the box's shape goes through the lanes: an untransformed sphere.
  static bool inLanes(const Scene& scene, const Box& box) {
    return box.kind == ShapeKind::Sphere && scene.spheres[box.index].transform == kNoTransform;
  }

  // An untransformed sphere's roots on eight rays with t in (tNear, tMax[k]).
  static SphereLaneRoots sphereRoots(const Sphere& sphere, const RayLanes& lanes, float tNear,
                                     const float* tMax) {
    return intersectSphereLanes(lanes, sphere.center, sphere.radius, FloatLanes(tNear),
                                FloatLanes(tMax, std::experimental::vector_aligned));
  }

  // Rays [0, m) into lanes; the lanes past m repeat the last ray (their answers are not read).
  static RayLanes load(const Ray* rays, size_t m) {
    alignas(32) float v[6][kLanes];
    for (size_t k = 0; k < kLanes; ++k) {
      const Ray& r = rays[std::min(k, m - 1)];
      for (int c = 0; c < 3; ++c) {
        v[c][k] = r.origin[c];
        v[3 + c][k] = r.direction[c];
      }
    }
    const auto lane = [&](int c) { return FloatLanes(v[c], std::experimental::vector_aligned); };
    return {lane(0), lane(1), lane(2), lane(3), lane(4), lane(5)};
  }

  // One box's part of closest(): the hit becomes its shape's when nearer.
  static void closestIn(const Scene& scene, const Box& box, const Ray& ray, float tNear,
                        const QuadraticForms& forms, const Slabs& slabs, Hit& hit) {
    const float tMax = hit.found() ? hit.t : ray.tMax;
    if (!slabs.meets(box, tMax)) return;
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

  // One box's part of blocks().
  static bool blocksIn(const Scene& scene, const Box& box, const Ray& ray, float tNear,
                       const QuadraticForms& forms, const Slabs& slabs,
                       ShadowAccumulator& crossings) {
    if (!slabs.meets(box, ray.tMax)) return false;
    bool blocked = false;
    visitAnalyticShape(scene, box.kind, box.index, [&](const auto& shape) {
      const AnalyticHits hits =
          intersectAnalytic(shape, scene, ray.origin, ray.direction, tNear, ray.tMax, forms);
      for (int k = 0; k < hits.count && !blocked; ++k)
        blocked = offerAnalytic(scene, shape, box.index, uint32_t(k), hits.part[k], hits.t[k], ray,
                                crossings) == Offer::Blocks;
    });
    return blocked;
  }

  std::vector<Box> boxes_;
  uint32_t kinds_ = 0;
};

}  // namespace rt
