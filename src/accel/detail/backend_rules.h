// The rules both backends apply alike, so that Embree and the naive reference differ only in how
// they find candidates: the scene checks before building, the planes (tested beside any
// traversal, in double), and what a shadow ray does with each surface it meets.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "coverage.h"
#include "plane_intersect.h"
#include "ray.h"
#include "scene.h"
#include "shadow_accumulator.h"

namespace rt {

// What a backend checks before it builds anything: every instance names a mesh that exists (so a
// bad index cannot reach a callback). Throws std::runtime_error naming the instance.
inline void validateForBackends(const Scene& scene) {
  for (size_t i = 0; i < scene.instances.size(); ++i)
    if (scene.instances[i].mesh >= scene.meshes.size())
      throw std::runtime_error("instance " + std::to_string(i) + " refers to mesh " +
                               std::to_string(scene.instances[i].mesh) + ", which does not exist");
}

// The closest plane hit with t in (0, tMax), which it lowers: `hit` becomes that plane's. tMax
// is in the query's precision (float for Embree and naive float, double for naive double).
template <class T>
void closestPlane(const Scene& scene, const Ray& ray, T& tMax, Hit& hit) {
  for (size_t i = 0; i < scene.planes.size(); ++i) {
    const double t = intersectPlane(scene.planes[i], ray.origin, ray.direction, double(tMax));
    if (t > 0.0 && float(t) > 0.0f) {
      tMax = T(t);
      hit = Hit{.t = float(t), .kind = ShapeKind::Plane, .shape = uint32_t(i)};
    }
  }
}

// What a shadow ray does with one candidate surface.
enum class Offer {
  Ignored,  // not there for this ray: a cut-out's transparent part
  Blocks,   // opaque: the light is hidden
  Crossed,  // translucent: its k_t joins the accumulator, and the ray goes on
};

// A candidate on plane `index`, `t` along the ray.
inline Offer offerPlane(const Scene& scene, uint32_t index, float t, ShadowAccumulator& crossings) {
  const Plane& plane = scene.planes[index];
  const Material& m = scene.materials[plane.material];
  if (!m.translucent()) return Offer::Blocks;
  crossings.add(plane.objectId, 0, 0, t, m.transmit);
  return Offer::Crossed;
}

// Planes first, per shadow ray: true when an opaque one settles it without the traversal.
// `tests`, when given, counts the planes tested.
inline bool planesBlock(const Scene& scene, const Ray& ray, ShadowAccumulator& crossings,
                        uint64_t* tests = nullptr) {
  for (size_t i = 0; i < scene.planes.size(); ++i) {
    if (tests) ++*tests;
    const double t = intersectPlane(scene.planes[i], ray.origin, ray.direction, ray.tMax);
    if (t > 0.0 && offerPlane(scene, uint32_t(i), float(t), crossings) == Offer::Blocks)
      return true;
  }
  return false;
}

// Root `root` of analytic shape `prim` (its index in the scene's list of that kind).
template <class Shape>
Offer offerAnalytic(const Scene& scene, const Shape& shape, uint32_t prim, uint32_t root, float t,
                    ShadowAccumulator& crossings) {
  const Material& m = scene.materials[shape.material];
  if (!m.translucent()) return Offer::Blocks;
  crossings.add(shape.objectId, prim, root, t, m.transmit);
  return Offer::Crossed;
}

// Triangle `prim` of `mesh` at barycentrics (u, v), counted under `objectId` (the mesh's, or its
// placement's) and `placement` (trianglePlacement).
inline Offer offerTriangle(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u,
                           float v, uint32_t objectId, uint32_t placement, float t,
                           ShadowAccumulator& crossings) {
  if (!acceptsHit(scene, mesh, prim, u, v)) return Offer::Ignored;
  if (!scene.materials[mesh.material].translucent()) return Offer::Blocks;
  crossings.add(objectId, prim, placement, t, transmitAt(scene, mesh, prim, u, v));
  return Offer::Crossed;
}

}  // namespace rt
