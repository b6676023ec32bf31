#include "naive_intersector.h"

#include <stdexcept>
#include <string>

#include <tbb/task_arena.h>

#include "analytic_shapes.h"
#include "coverage.h"
#include "plane_intersect.h"
#include "shadow_accumulator.h"

namespace rt {

namespace {

template <class T>
using V3 = glm::vec<3, T>;

// Closest-hit bookkeeping in the query's precision; t shrinks as hits are found.
template <class T>
struct Closest {
  T t;
  Hit hit;
};

template <class T, class Shape>
void closestAnalytic(const std::vector<Shape>& shapes, ShapeKind kind, const Scene& scene, const V3<T>& o,
                     const V3<T>& d, const QuadraticForms& forms, Closest<T>& best, uint64_t& tests) {
  for (size_t i = 0; i < shapes.size(); ++i) {
    ++tests;
    const BasicAnalyticHits<T> hits = intersectAnalyticAs<T>(shapes[i], scene, o, d, T(0), best.t, forms);
    if (hits.count == 0) continue;
    best.t = hits.t[0];
    best.hit = Hit{float(hits.t[0]), kind, uint32_t(i), hits.part[0], 0.0f, 0.0f};
  }
}

// Any-hit over one kind of analytic shape: false as soon as an opaque one blocks; translucent
// crossings go to the accumulator, each root its own candidate.
template <class T, class Shape>
bool shadowAnalytic(const std::vector<Shape>& shapes, const Scene& scene, const V3<T>& o, const V3<T>& d, T tMax,
                    const QuadraticForms& forms, ShadowAccumulator& crossings, uint64_t& tests) {
  for (const Shape& shape : shapes) {
    ++tests;
    const BasicAnalyticHits<T> hits = intersectAnalyticAs<T>(shape, scene, o, d, T(0), tMax, forms);
    if (hits.count == 0) continue;
    const Material& m = scene.materials[shape.material];
    if (!m.translucent()) return false;
    for (int k = 0; k < hits.count; ++k) crossings.add(shape.objectId, 0, uint32_t(k), float(hits.t[k]), m.transmit);
  }
  return true;
}

// Closest hit over one mesh's triangles with the given vertex positions (the mesh's own, or an
// instance's world-space copy); hits report the mesh, the triangle and the instance.
template <class T, class Positions>
void closestTriangles(const Scene& scene, const TriangleMesh& mesh, uint32_t meshIndex, const Positions& positions,
                      uint32_t instance, TriangleTest test, const V3<T>& o, const V3<T>& d, Closest<T>& best,
                      uint64_t& tests) {
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    ++tests;
    const glm::uvec3 tri = mesh.triangles[i];
    const TriangleHit<T> h = intersectTriangle<T>(test, o, d, V3<T>(positions[tri.x]), V3<T>(positions[tri.y]),
                                                  V3<T>(positions[tri.z]), T(0), best.t);
    if (!h.hit || !acceptsHit(scene, mesh, uint32_t(i), float(h.u), float(h.v))) continue;
    best.t = h.t;
    best.hit = Hit{float(h.t), ShapeKind::Triangle, meshIndex, uint32_t(i), float(h.u), float(h.v), instance};
  }
}

// Any-hit over one mesh's triangles, crossings counted under objectId: false when an opaque
// triangle blocks. Cut-out candidates the coverage rejects are not there for shadow rays either.
template <class T, class Positions>
bool shadowTriangles(const Scene& scene, const TriangleMesh& mesh, const Positions& positions, uint32_t objectId,
                     uint32_t placement,
                     TriangleTest test, const V3<T>& o, const V3<T>& d, T tMax, ShadowAccumulator& crossings,
                     uint64_t& tests) {
  const bool translucent = scene.materials[mesh.material].translucent();
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    ++tests;
    const glm::uvec3 tri = mesh.triangles[i];
    const TriangleHit<T> h = intersectTriangle<T>(test, o, d, V3<T>(positions[tri.x]), V3<T>(positions[tri.y]),
                                                  V3<T>(positions[tri.z]), T(0), tMax);
    if (!h.hit) continue;
    const float u = float(h.u), v = float(h.v);
    if (!acceptsHit(scene, mesh, uint32_t(i), u, v)) continue;
    if (!translucent) return false;
    crossings.add(objectId, uint32_t(i), placement, float(h.t), transmitAt(scene, mesh, uint32_t(i), u, v));
  }
  return true;
}

}  // namespace

NaiveIntersector::NaiveIntersector(const Scene& scene, const NaiveOptions& options, const QuadraticForms& forms)
    : scene_(scene), options_(options), forms_(forms) {
  placed_.reserve(scene.instances.size());
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const MeshInstance& instance = scene.instances[i];
    if (instance.mesh >= scene.meshes.size())
      throw std::runtime_error("instance " + std::to_string(i) + " refers to mesh " + std::to_string(instance.mesh) +
                               ", which does not exist");
    const TriangleMesh& mesh = scene.meshes[instance.mesh];
    PlacedInstance p{uint32_t(i), {}};
    p.positions.reserve(mesh.positions.size());
    // In double, rounded once: the vertices a loader baking this placement would have written.
    for (const glm::vec3& v : mesh.positions) p.positions.push_back(glm::vec3(instance.transform.pointToWorld(glm::dvec3(v))));
    placed_.push_back(std::move(p));
  }
  // Counted once every instance's mesh index is known to be valid.
  primitives_ = scene.spheres.size() + scene.cylinders.size() + scene.boxes.size() + scene.planes.size() +
                scene.triangleCount();
}

template <class T>
bool NaiveIntersector::closest(const Ray& ray, Hit& hit) const {
  const V3<T> o(ray.origin), d(ray.direction);
  Closest<T> best{T(ray.tMax), Hit{}};
  const QuadraticForms& forms = forms_;
  uint64_t tests = 0;  // counted as made, so the count shows that nothing was skipped
  closestAnalytic<T>(scene_.spheres, ShapeKind::Sphere, scene_, o, d, forms, best, tests);
  closestAnalytic<T>(scene_.cylinders, ShapeKind::Cylinder, scene_, o, d, forms, best, tests);
  closestAnalytic<T>(scene_.boxes, ShapeKind::Box, scene_, o, d, forms, best, tests);
  for (size_t m = 0; m < scene_.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene_.meshes[m];
    if (mesh.instanced) continue;  // placed only by its instances
    closestTriangles<T>(scene_, mesh, uint32_t(m), mesh.positions, kNoInstance, options_.triangleTest, o, d, best, tests);
  }
  for (const PlacedInstance& p : placed_) {
    const uint32_t m = scene_.instances[p.instance].mesh;
    closestTriangles<T>(scene_, scene_.meshes[m], m, p.positions, p.instance, options_.triangleTest, o, d, best, tests);
  }
  // Planes in double, as in every backend.
  for (size_t i = 0; i < scene_.planes.size(); ++i) {
    ++tests;
    const double t = intersectPlane(scene_.planes[i], ray.origin, ray.direction, double(best.t));
    if (t > 0.0 && float(t) > 0.0f) {
      best.t = T(t);
      best.hit = Hit{float(t), ShapeKind::Plane, uint32_t(i), 0, 0.0f, 0.0f};
    }
  }
  countTests(tests);
  hit = best.hit;
  return hit.found();
}

template <class T>
Color NaiveIntersector::shadow(const Ray& ray) const {
  const V3<T> o(ray.origin), d(ray.direction);
  const T tMax = T(ray.tMax);
  ShadowAccumulator crossings;
  uint64_t tests = 0;
  const auto blocked = [&] {
    countTests(tests);
    return Color(0.0f);
  };
  for (const Plane& plane : scene_.planes) {
    ++tests;
    const double t = intersectPlane(plane, ray.origin, ray.direction, double(ray.tMax));
    if (t <= 0.0) continue;
    const Material& m = scene_.materials[plane.material];
    if (!m.translucent()) return blocked();
    crossings.add(plane.objectId, 0, 0, float(t), m.transmit);
  }
  const QuadraticForms& forms = forms_;
  if (!shadowAnalytic<T>(scene_.spheres, scene_, o, d, tMax, forms, crossings, tests)) return blocked();
  if (!shadowAnalytic<T>(scene_.cylinders, scene_, o, d, tMax, forms, crossings, tests)) return blocked();
  if (!shadowAnalytic<T>(scene_.boxes, scene_, o, d, tMax, forms, crossings, tests)) return blocked();
  for (size_t m = 0; m < scene_.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene_.meshes[m];
    if (mesh.instanced) continue;
    if (!shadowTriangles<T>(scene_, mesh, mesh.positions, mesh.objectId, trianglePlacement(uint32_t(m), kNoInstance),
                            options_.triangleTest, o, d, tMax, crossings, tests))
      return blocked();
  }
  for (const PlacedInstance& p : placed_) {
    const MeshInstance& instance = scene_.instances[p.instance];
    if (!shadowTriangles<T>(scene_, scene_.meshes[instance.mesh], p.positions, instance.objectId,
                            trianglePlacement(instance.mesh, uint32_t(p.instance)), options_.triangleTest, o, d, tMax,
                            crossings, tests))
      return blocked();
  }
  countTests(tests);
  return crossings.product();
}

void NaiveIntersector::countTests(uint64_t n) const {
  const int index = tbb::this_task_arena::current_thread_index();
  const int slot = index < 0 ? 0 : index % kCounterSlots;
  tests_[slot].value.fetch_add(n, std::memory_order_relaxed);
}

uint64_t NaiveIntersector::primitiveTests() const {
  uint64_t total = 0;
  for (const Counter& c : tests_) total += c.value.load(std::memory_order_relaxed);
  return total;
}

bool NaiveIntersector::intersect(const Ray& ray, Hit& hit) const {
  return options_.precision == Precision::Double ? closest<double>(ray, hit) : closest<float>(ray, hit);
}

Color NaiveIntersector::transmittance(const Ray& ray) const {
  return options_.precision == Precision::Double ? shadow<double>(ray) : shadow<float>(ray);
}

}  // namespace rt
