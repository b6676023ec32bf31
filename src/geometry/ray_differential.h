// Ray differentials (Igehy 1999): how a ray and the surface point it finds change from one pixel to
// the next. They give each texture lookup and checker its footprint, carried from the camera
// through mirror reflection and refraction. First-order: the neighbouring rays are the ray plus its
// derivatives, met on the hit's tangent plane.
#pragma once

#include <algorithm>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "ray.h"
#include "scene.h"
#include "surface_interaction.h"

namespace rt {

// ∂origin/∂x, ∂origin/∂y and ∂direction/∂x, ∂direction/∂y of a ray with a unit direction, per pixel
// step (x to the right, y down the image). Left uninitialised by default (RayDifferential{} is
// zero): the integrator keeps one per ray whether or not the scene needs it.
struct RayDifferential {
  glm::vec3 dodx, dody, dddx, dddy;
};

// The footprint of a hit: how its point, shading normal, texture coordinates and checker pattern
// coordinates change per pixel step.
struct SurfaceDifferentials {
  glm::vec3 dpdx{0.0f}, dpdy{0.0f};  // on the tangent plane of the geometric normal
  glm::vec3 dndx{0.0f}, dndy{0.0f};  // of si.ns (its curvature: 0 on planes, boxes and flat meshes)
  glm::vec2 duvdx[2]{}, duvdy[2]{};  // TEXCOORD_0 and _1 (0 where the mesh has none)
  glm::vec3 dpatterndx{0.0f}, dpatterndy{0.0f};
};

// The differentials at the hit `si` of the ray from `origin` along the unit `d` carrying `ray`'s
// differentials. A ray grazing the surface (d ⟂ ng) gives infinite ones: the coarsest filtering.
SurfaceDifferentials surfaceDifferentials(const Scene& scene, const Hit& hit,
                                          const SurfaceInteraction& si, const glm::vec3& origin,
                                          const glm::vec3& d, const RayDifferential& ray);
// The same written into `out`; without `curvature` the normal's derivatives are left 0 (they
// matter only to the reflected and refracted rays' differentials), and an analytic shape's
// pattern derivatives are computed only for a checkered material. In float: a footprint needs a
// few digits, not the hit point's precision.
void surfaceDifferentials(const Scene& scene, const Hit& hit, const SurfaceInteraction& si,
                          const glm::vec3& origin, const glm::vec3& d, const RayDifferential& ray,
                          bool curvature, SurfaceDifferentials& out);

// One hit for sphereDifferentials: surfaceDifferentials' arguments, by address.
struct SphereFootprintRef {
  const Hit* hit;
  const SurfaceInteraction* si;
  const glm::vec3* origin;
  const glm::vec3* d;
  const RayDifferential* ray;
  bool curvature;
  SurfaceDifferentials* out;
};

// A hit sphereDifferentials takes: on an untransformed sphere (laneSphereHit) whose material has no
// texture (whose coordinates' changes it leaves to the scalar routine).
inline bool laneSphereFootprint(const Scene& scene, const Hit& hit, const SurfaceInteraction& si) {
  return laneSphereHit(scene, hit) && !scene.materials[si.material].textured();
}

// surfaceDifferentials for such hits, as many at once as the target has double lanes: each lane
// runs the scalar routine's float and double operations in the same order (every target builds
// with -ffp-contract=off), so each footprint has its bits (from finite inputs: a NaN component's
// sign may differ).
void sphereDifferentials(const Scene& scene, std::span<const SphereFootprintRef> hits);

// The differentials of the mirror reflection of the unit `d` about the unit normal n (either side;
// `dndx`, `dndy` its derivatives, turned the same way), from the hit's footprint.
// Inline: a caller storing the result into a larger record (a child ray) gets it without a copy
// through the stack.
inline RayDifferential reflectedDifferential(const glm::vec3& d, const glm::vec3& n,
                                             const glm::vec3& dndx, const glm::vec3& dndy,
                                             const SurfaceDifferentials& surface,
                                             const RayDifferential& ray) {
  // r = d − 2 (d·n) n, so ∂r = ∂d − 2 ((∂d·n + d·∂n) n + (d·n) ∂n).
  const float dn = glm::dot(d, n);
  const auto turn = [&](const glm::vec3& ddd, const glm::vec3& dnd) {
    return ddd - 2.0f * ((glm::dot(ddd, n) + glm::dot(d, dnd)) * n + dn * dnd);
  };
  return {surface.dpdx, surface.dpdy, turn(ray.dddx, dndx), turn(ray.dddy, dndy)};
}

// The same for refraction with relative index eta = η_i / η_t, n facing the incoming ray (d·n < 0)
// and `t` the unit refracted direction.
inline RayDifferential refractedDifferential(const glm::vec3& d, const glm::vec3& n,
                                             const glm::vec3& dndx, const glm::vec3& dndy,
                                             float eta, const glm::vec3& t,
                                             const SurfaceDifferentials& surface,
                                             const RayDifferential& ray) {
  // t = η d + μ n with c = −d·n, k = −t·n and μ = η c − k; k² = 1 − η²(1 − c²) gives
  // ∂k = η² c ∂c / k, so ∂μ = (η − η² c / k) ∂c and ∂t = η ∂d + μ ∂n + ∂μ n. Near the critical
  // angle k → 0 and the footprint grows without bound: k is kept above 1e-4.
  const float c = -glm::dot(d, n);
  const float k = std::max(-glm::dot(t, n), 1e-4f);
  const float mu = eta * c - k;
  const float dmuPerDc = eta - eta * eta * c / k;
  const auto bend = [&](const glm::vec3& ddd, const glm::vec3& dnd) {
    const float dc = -(glm::dot(ddd, n) + glm::dot(d, dnd));
    return eta * ddd + mu * dnd + (dmuPerDc * dc) * n;
  };
  return {surface.dpdx, surface.dpdy, bend(ray.dddx, dndx), bend(ray.dddy, dndy)};
}

}  // namespace rt
