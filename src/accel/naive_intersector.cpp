#include "naive_intersector.h"

#include <tbb/task_arena.h>

#include "analytic_shapes.h"
#include "backend_rules.h"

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
void closestAnalytic(const Scene& scene, const V3<T>& o, const V3<T>& d,
                     const QuadraticForms& forms, Closest<T>& best, uint64_t& tests) {
  const std::vector<Shape>& shapes = shapesOf<Shape>(scene);
  for (size_t i = 0; i < shapes.size(); ++i) {
    ++tests;
    const BasicAnalyticHits<T> hits =
        intersectAnalyticAs<T>(shapes[i], scene, o, d, T(0), best.t, forms);
    if (hits.count == 0) continue;
    best.t = hits.t[0];
    best.hit = Hit{.t = float(hits.t[0]),
                   .kind = ShapeTraits<Shape>::kind,
                   .shape = uint32_t(i),
                   .prim = hits.part[0]};
  }
}

// Any-hit over one kind of analytic shape: false as soon as an opaque one blocks; translucent
// crossings go to the accumulator, each root its own candidate.
template <class T, class Shape>
bool shadowAnalytic(const Scene& scene, const Ray& ray, const V3<T>& o, const V3<T>& d, T tMax,
                    const QuadraticForms& forms, ShadowAccumulator& crossings, uint64_t& tests) {
  const std::vector<Shape>& shapes = shapesOf<Shape>(scene);
  for (size_t i = 0; i < shapes.size(); ++i) {
    ++tests;
    const BasicAnalyticHits<T> hits =
        intersectAnalyticAs<T>(shapes[i], scene, o, d, T(0), tMax, forms);
    for (int k = 0; k < hits.count; ++k)
      if (offerAnalytic(scene, shapes[i], uint32_t(i), uint32_t(k), hits.part[k], float(hits.t[k]),
                        ray, crossings) == Offer::Blocks)
        return false;
  }
  return true;
}

// Closest hit over one mesh's triangles with the given vertex positions (the mesh's own, or an
// instance's world-space copy); hits report the mesh, the triangle and the instance.
template <class T, class Positions>
void closestTriangles(const Scene& scene, const TriangleMesh& mesh, uint32_t meshIndex,
                      const Positions& positions, uint32_t instance, TriangleTest test,
                      const V3<T>& o, const V3<T>& d, Closest<T>& best, uint64_t& tests) {
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    ++tests;
    const glm::uvec3 tri = mesh.triangles[i];
    const TriangleHit<T> h =
        intersectTriangle<T>(test, o, d, V3<T>(positions[tri.x]), V3<T>(positions[tri.y]),
                             V3<T>(positions[tri.z]), T(0), best.t);
    if (!h.hit || !acceptsHit(scene, mesh, uint32_t(i), float(h.u), float(h.v))) continue;
    best.t = h.t;
    best.hit = Hit{.t = float(h.t),
                   .kind = ShapeKind::Triangle,
                   .shape = meshIndex,
                   .prim = uint32_t(i),
                   .u = float(h.u),
                   .v = float(h.v),
                   .instance = instance};
  }
}

// Any-hit over one mesh's triangles, crossings counted under objectId: false when an opaque
// triangle blocks. Cut-out candidates the coverage rejects are not there for shadow rays either.
template <class T, class Positions>
bool shadowTriangles(const Scene& scene, const TriangleMesh& mesh, const Positions& positions,
                     uint32_t objectId, uint32_t placement, TriangleTest test, const Ray& ray,
                     const V3<T>& o, const V3<T>& d, T tMax, ShadowAccumulator& crossings,
                     uint64_t& tests) {
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    ++tests;
    const glm::uvec3 tri = mesh.triangles[i];
    const TriangleHit<T> h =
        intersectTriangle<T>(test, o, d, V3<T>(positions[tri.x]), V3<T>(positions[tri.y]),
                             V3<T>(positions[tri.z]), T(0), tMax);
    if (h.hit && offerTriangle(scene, mesh, uint32_t(i), float(h.u), float(h.v), objectId,
                               placement, float(h.t), ray, crossings) == Offer::Blocks)
      return false;
  }
  return true;
}

}  // namespace

NaiveIntersector::NaiveIntersector(const Scene& scene, const NaiveOptions& options,
                                   const QuadraticForms& forms)
    : scene_(scene), options_(options), forms_(forms) {
  validateForBackends(scene);
  placed_.reserve(scene.instances.size());
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const MeshInstance& instance = scene.instances[i];
    const TriangleMesh& mesh = scene.meshes[instance.mesh];
    PlacedInstance p{uint32_t(i), {}};
    p.positions.reserve(mesh.positions.size());
    // In double, rounded once: the vertices a loader baking this placement would have written.
    const AffineTransform transform = scene.instanceTransform(instance);
    for (const glm::vec3& v : mesh.positions)
      p.positions.push_back(glm::vec3(transform.pointToWorld(glm::dvec3(v))));
    placed_.push_back(std::move(p));
  }
  primitives_ = scene.planes.size() + scene.triangleCount();
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    primitives_ += shapesOf<Shape>(scene).size();
  });
}

template <class T>
bool NaiveIntersector::closest(const Ray& ray, Hit& hit) const {
  const V3<T> o(ray.origin), d(ray.direction);
  Closest<T> best{T(ray.tMax), Hit{}};
  uint64_t tests = 0;  // counted as made, so the count shows that nothing was skipped
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    closestAnalytic<T, Shape>(scene_, o, d, forms_, best, tests);
  });
  for (size_t m = 0; m < scene_.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene_.meshes[m];
    if (mesh.instanced) continue;  // placed only by its instances
    closestTriangles<T>(scene_, mesh, uint32_t(m), mesh.positions, kNoInstance,
                        options_.triangleTest, o, d, best, tests);
  }
  for (const PlacedInstance& p : placed_) {
    const uint32_t m = scene_.instances[p.instance].mesh;
    closestTriangles<T>(scene_, scene_.meshes[m], m, p.positions, p.instance, options_.triangleTest,
                        o, d, best, tests);
  }
  tests += scene_.planes.size();
  closestPlane(scene_, ray, best.t, best.hit);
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
  if (planesBlock(scene_, ray, crossings, &tests)) return blocked();
  bool open = true;
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    open = open && shadowAnalytic<T, Shape>(scene_, ray, o, d, tMax, forms_, crossings, tests);
  });
  if (!open) return blocked();
  for (size_t m = 0; m < scene_.meshes.size(); ++m) {
    const TriangleMesh& mesh = scene_.meshes[m];
    if (mesh.instanced) continue;
    if (!shadowTriangles<T>(scene_, mesh, mesh.positions, mesh.objectId,
                            trianglePlacement(uint32_t(m), kNoInstance), options_.triangleTest, ray,
                            o, d, tMax, crossings, tests))
      return blocked();
  }
  for (const PlacedInstance& p : placed_) {
    const MeshInstance& instance = scene_.instances[p.instance];
    if (!shadowTriangles<T>(scene_, scene_.meshes[instance.mesh], p.positions, instance.objectId,
                            trianglePlacement(instance.mesh, uint32_t(p.instance)),
                            options_.triangleTest, ray, o, d, tMax, crossings, tests))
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
  return options_.precision == Precision::Double ? closest<double>(ray, hit)
                                                 : closest<float>(ray, hit);
}

Color NaiveIntersector::transmittance(const Ray& ray) const {
  return options_.precision == Precision::Double ? shadow<double>(ray) : shadow<float>(ray);
}

}  // namespace rt
