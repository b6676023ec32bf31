// The rules both backends apply alike, so that Embree and the naive reference differ only in how
// they find candidates: the scene checks before building, the planes (tested beside any
// traversal, in double), and what a shadow ray does with each surface it meets.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "absorption.h"
#include "analytic_shapes.h"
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

// What crossing a surface of material m, whose geometric normal is ng (as the surface interaction
// finds it: any length), adds to the ray's absorption (scene/absorption.h): the side from ng·d as
// the integrator decides it, the rate from the world-space ray's direction.
inline Absorption absorptionAt(const Material& m, const glm::dvec3& ng, const Ray& ray) {
  if (!m.absorbs()) return {};
  const glm::dvec3 d(ray.direction);
  const double cosine = glm::dot(ng, d);
  if (cosine == 0.0) return {};  // grazing: no stretch inside begins or ends here
  // finite in float, so that an entry's and its exit's terms (±rate·t) never make ∞ − ∞
  constexpr double kLargest = std::numeric_limits<float>::max();
  const glm::dvec3 rate = glm::min(absorptionCoefficient(m) * glm::length(d), glm::dvec3(kLargest));
  return {Color(rate), int8_t(cosine < 0.0 ? 1 : -1)};
}

// A candidate on plane `index`, `t` along the ray.
inline Offer offerPlane(const Scene& scene, uint32_t index, float t, const Ray& ray,
                        ShadowAccumulator& crossings) {
  const Plane& plane = scene.planes[index];
  const Material& m = scene.materials[plane.material];
  if (!m.translucent()) return Offer::Blocks;
  crossings.add(plane.objectId, 0, 0, t, m.transmit,
                absorptionAt(m, glm::dvec3(plane.normal), ray));
  return Offer::Crossed;
}

// Planes first, per shadow ray: true when an opaque one settles it without the traversal.
// `tests`, when given, counts the planes tested.
inline bool planesBlock(const Scene& scene, const Ray& ray, ShadowAccumulator& crossings,
                        uint64_t* tests = nullptr) {
  for (size_t i = 0; i < scene.planes.size(); ++i) {
    if (tests) ++*tests;
    const double t = intersectPlane(scene.planes[i], ray.origin, ray.direction, ray.tMax);
    if (t > 0.0 && offerPlane(scene, uint32_t(i), float(t), ray, crossings) == Offer::Blocks)
      return true;
  }
  return false;
}

// Root `root` of analytic shape `prim` (its index in the scene's list of that kind), on `part`
// (the cylinder's side or cap, the box's face), of the world-space shadow ray `ray`.
template <class Shape>
Offer offerAnalytic(const Scene& scene, const Shape& shape, uint32_t prim, uint32_t root,
                    uint8_t part, float t, const Ray& ray, ShadowAccumulator& crossings) {
  const Material& m = scene.materials[shape.material];
  if (!m.translucent()) return Offer::Blocks;
  Absorption absorption;
  if (m.absorbs()) {
    const AnalyticSurface surface =
        analyticSurface(shape, scene, ray.origin, ray.direction, t, part);
    absorption = absorptionAt(m, surface.nExact, ray);
  }
  crossings.add(shape.objectId, prim, root, t, m.transmit, absorption);
  return Offer::Crossed;
}

// The geometric normal of triangle `prim` of `mesh` as the surface interaction finds it: by the
// winding, carried to the world by the instance's normal transform for a placement.
inline glm::dvec3 triangleNormal(const Scene& scene, const TriangleMesh& mesh, uint32_t prim,
                                 uint32_t placement) {
  const glm::uvec3 tri = mesh.triangles[prim];
  const glm::dvec3 p0(mesh.positions[tri.x]), p1(mesh.positions[tri.y]), p2(mesh.positions[tri.z]);
  const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
  const uint32_t instance = placementInstance(placement);
  return instance == kNoInstance ? n : scene.instanceTransform(instance).normalToWorld(n);
}

// Triangle `prim` of `mesh` at barycentrics (u, v), counted under `objectId` (the mesh's, or its
// placement's) and `placement` (trianglePlacement), of the world-space shadow ray `ray`.
inline Offer offerTriangle(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u,
                           float v, uint32_t objectId, uint32_t placement, float t, const Ray& ray,
                           ShadowAccumulator& crossings) {
  if (!acceptsHit(scene, mesh, prim, u, v)) return Offer::Ignored;
  const Material& m = scene.materials[mesh.material];
  if (!m.translucent()) return Offer::Blocks;
  const Absorption absorption =
      m.absorbs() ? absorptionAt(m, triangleNormal(scene, mesh, prim, placement), ray)
                  : Absorption{};
  crossings.add(objectId, prim, placement, t, transmitAt(scene, mesh, prim, u, v), absorption);
  return Offer::Crossed;
}

}  // namespace rt
