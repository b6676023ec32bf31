#include "ray_differential.h"

#include <algorithm>
#include <cmath>
#include <experimental/simd>
#include <memory>
#include <optional>

#include <glm/geometric.hpp>

#include "analytic_shapes.h"
#include "float_lanes.h"
#include "shape_uv.h"

namespace rt {

namespace {

// Texture coordinates, normal and pattern of a triangle hit, from the point's derivatives: the
// barycentric derivatives solve dp = ∂b1·e1 + ∂b2·e2 in the least-squares sense (dp lies in the
// plane, so exactly up to rounding).
void triangleDifferentials(const Scene& scene, const Hit& hit, const SurfaceInteraction& si,
                           bool curvature, SurfaceDifferentials& out) {
  const TriangleMesh& mesh = *si.mesh;
  const glm::uvec3 tri = mesh.triangles[si.prim];
  const glm::vec3 p0 = mesh.positions[tri.x];
  const std::optional<AffineTransform> placed =
      hit.instance != kNoInstance ? std::optional(scene.instanceTransform(hit.instance))
                                  : std::nullopt;
  glm::vec3 e1 = mesh.positions[tri.y] - p0, e2 = mesh.positions[tri.z] - p0;
  if (placed) {
    e1 = glm::vec3(placed->vectorToWorld(glm::dvec3(e1)));
    e2 = glm::vec3(placed->vectorToWorld(glm::dvec3(e2)));
  }
  const float a = glm::dot(e1, e1), b = glm::dot(e1, e2), c = glm::dot(e2, e2);
  const float det = a * c - b * b;
  if (!(det > 0.0f) || !std::isfinite(det)) return;
  const float inverse = 1.0f / det;
  const auto barycentric = [&](const glm::vec3& dp) {
    const float r1 = glm::dot(e1, dp), r2 = glm::dot(e2, dp);
    return glm::vec2((c * r1 - b * r2) * inverse, (a * r2 - b * r1) * inverse);
  };
  const glm::vec2 bx = barycentric(out.dpdx), by = barycentric(out.dpdy);
  for (int k = 0; k < 2; ++k) {
    const auto& uvs = mesh.texcoords[k];
    if (uvs.empty()) continue;
    const glm::vec2 u0 = uvs[tri.x], du1 = uvs[tri.y] - u0, du2 = uvs[tri.z] - u0;
    out.duvdx[k] = bx.x * du1 + bx.y * du2;
    out.duvdy[k] = by.x * du1 + by.y * du2;
  }
  out.dpatterndx = out.dpdx;  // the pattern is the world point
  out.dpatterndy = out.dpdy;
  if (!curvature || mesh.normals.empty()) return;
  const glm::vec3 n0 = mesh.normals[tri.x], dn1 = mesh.normals[tri.y] - n0,
                  dn2 = mesh.normals[tri.z] - n0;
  glm::vec3 blend = n0 + si.b1 * dn1 + si.b2 * dn2;
  if (placed) blend = glm::vec3(placed->normalToWorld(glm::dvec3(blend)));
  const float length = glm::length(blend);
  if (!(length > 1e-12f) || !std::isfinite(length)) return;
  const glm::vec3 ns = blend / length;
  // d(N/|N|) = (dN − n (n·dN)) / |N|
  const auto normalChange = [&](const glm::vec2& db) {
    glm::vec3 dn = db.x * dn1 + db.y * dn2;
    if (placed) dn = glm::vec3(placed->normalToWorld(glm::dvec3(dn)));
    return (dn - ns * glm::dot(ns, dn)) / length;
  };
  out.dndx = normalChange(bx);
  out.dndy = normalChange(by);
}

// An analytic shape's: the points one footprint step away projected back onto the shape, in its
// object space (a secant, not a tangent: it stays bounded when the footprint outgrows the shape).
// With `uv`, TEXCOORD_0's change between the two points' parameterisations (shape_uv.h).
template <class Shape>
void analyticDifferentials(const Scene& scene, const Shape& shape, const Hit& hit,
                           const SurfaceInteraction& si, bool pattern, bool uv, bool curvature,
                           SurfaceDifferentials& out) {
  if (!pattern && !uv && !curvature) return;
  const bool moved = shape.transform != kNoTransform;
  static const AffineTransform identity;  // built once: two 4×4 and a 3×3 matrix in double
  const AffineTransform& m = moved ? scene.transforms[shape.transform] : identity;
  const glm::dvec3 p = moved ? m.pointToObject(glm::dvec3(si.p)) : glm::dvec3(si.p);
  const uint8_t part = uint8_t(hit.prim);
  const ObjectSpacePoint q = ShapeTraits<Shape>::project(shape, p, part);
  const auto worldNormal = [&](const glm::dvec3& n) {
    return moved ? glm::normalize(m.normalToWorld(n)) : n;
  };
  const glm::dvec3 n = worldNormal(q.n);
  const glm::dvec2 uv0 = uv ? shapeUv(shape, q.p, part) : glm::dvec2(0.0);
  const auto step = [&](const glm::vec3& dp, glm::vec3& dpattern, glm::vec3& dn, glm::vec2& duv) {
    const glm::dvec3 dObj = moved ? m.vectorToObject(glm::dvec3(dp)) : glm::dvec3(dp);
    const ObjectSpacePoint q2 = ShapeTraits<Shape>::project(shape, p + dObj, part);
    dpattern = glm::vec3(q2.p - q.p);
    dn = glm::vec3(worldNormal(q2.n) - n);
    if (uv) duv = uvChange(shape, part, uv0, shapeUv(shape, q2.p, part));
  };
  step(out.dpdx, out.dpatterndx, out.dndx, out.duvdx[0]);
  step(out.dpdy, out.dpatterndy, out.dndy, out.duvdy[0]);
}

void planeDifferentials(const Plane& plane, SurfaceDifferentials& out) {
  glm::vec3 t1, t2;
  tangentFrame(plane.normal, t1, t2);
  out.dpatterndx = glm::vec3(glm::dot(out.dpdx, t1), glm::dot(out.dpdx, t2), 0.0f);
  out.dpatterndy = glm::vec3(glm::dot(out.dpdy, t1), glm::dot(out.dpdy, t2), 0.0f);
  out.duvdx[0] = planeUv(out.dpatterndx);  // uv is linear in the pattern coordinates
  out.duvdy[0] = planeUv(out.dpatterndy);
}

// libstdc++ 12's AVX-512 square roots and conversions start from _mm512_undefined_*, which GCC
// then reports as used uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// sphereDifferentials for at most one lane block of hits.
void sphereDifferentialsLanes(const Scene& scene, std::span<const SphereFootprintRef> hits) {
  namespace stdx = std::experimental;
  using Doubles = stdx::native_simd<double>;
  using Floats = stdx::rebind_simd_t<float, Doubles>;  // as many floats, for the float work
  const size_t n = hits.size();
  const auto floats = [&](auto&& value) {
    return Floats([&](auto k) { return k < n ? value(hits[k]) : 0.0f; });
  };
  Floats ng[3], d[3], v[3], dodx[3], dddx[3], dody[3], dddy[3];
  for (int a = 0; a < 3; ++a) {
    ng[a] = floats([&](const SphereFootprintRef& h) { return h.si->ng[a]; });
    d[a] = floats([&](const SphereFootprintRef& h) { return (*h.d)[a]; });
    v[a] = floats([&](const SphereFootprintRef& h) { return h.si->p[a] - (*h.origin)[a]; });
    dodx[a] = floats([&](const SphereFootprintRef& h) { return h.ray->dodx[a]; });
    dddx[a] = floats([&](const SphereFootprintRef& h) { return h.ray->dddx[a]; });
    dody[a] = floats([&](const SphereFootprintRef& h) { return h.ray->dody[a]; });
    dddy[a] = floats([&](const SphereFootprintRef& h) { return h.ray->dddy[a]; });
  }
  // surfaceDifferentials' tangent-plane steps, in float
  Floats nd = ng[0] * d[0] + ng[1] * d[1] + ng[2] * d[2];
  Floats bounded = 1e-4f;
  where(nd < 0.0f, bounded) = -bounded;
  where(!(abs(nd) >= 1e-4f), nd) = bounded;
  const Floats t = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
  Floats dpdx[3], dpdy[3];
  const auto onPlane = [&](const Floats dox[3], const Floats ddx[3], Floats out[3]) {
    Floats dp[3];
    for (int a = 0; a < 3; ++a) dp[a] = dox[a] + t * ddx[a];
    const Floats along = (ng[0] * dp[0] + ng[1] * dp[1] + ng[2] * dp[2]) / nd;
    for (int a = 0; a < 3; ++a) out[a] = dp[a] - d[a] * along;
  };
  onPlane(dodx, dddx, dpdx);
  onPlane(dody, dddy, dpdy);
  // analyticDifferentials: the steps' points projected back onto the sphere, in double
  const auto doubles = [&](auto&& value) {
    return Doubles([&](auto k) { return k < n ? double(value(hits[k])) : 0.0; });
  };
  Doubles p[3], c[3], q[3], normal[3];
  for (int a = 0; a < 3; ++a) {
    p[a] = doubles([&](const SphereFootprintRef& h) { return h.si->p[a]; });
    c[a] =
        doubles([&](const SphereFootprintRef& h) { return scene.spheres[h.hit->shape].center[a]; });
  }
  const Doubles radius =
      doubles([&](const SphereFootprintRef& h) { return scene.spheres[h.hit->shape].radius; });
  projectOnSphereLanes(p, c, radius, q, normal);
  Floats dpattern[2][3], dn[2][3];
  const Floats* steps[2] = {dpdx, dpdy};
  for (int s = 0; s < 2; ++s) {
    Doubles moved[3], q2[3], n2[3];
    for (int a = 0; a < 3; ++a) moved[a] = p[a] + stdx::static_simd_cast<Doubles>(steps[s][a]);
    projectOnSphereLanes(moved, c, radius, q2, n2);
    for (int a = 0; a < 3; ++a) {
      dpattern[s][a] = stdx::static_simd_cast<Floats>(q2[a] - q[a]);
      dn[s][a] = stdx::static_simd_cast<Floats>(n2[a] - normal[a]);
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const SphereFootprintRef& h = hits[k];
    SurfaceDifferentials& out = *h.out;
    std::construct_at(&out);  // in place, as surfaceDifferentials
    out.dpdx = glm::vec3(dpdx[0][k], dpdx[1][k], dpdx[2][k]);
    out.dpdy = glm::vec3(dpdy[0][k], dpdy[1][k], dpdy[2][k]);
    if (!h.curvature && !scene.materials[h.si->material].checker) continue;
    out.dpatterndx = glm::vec3(dpattern[0][0][k], dpattern[0][1][k], dpattern[0][2][k]);
    out.dpatterndy = glm::vec3(dpattern[1][0][k], dpattern[1][1][k], dpattern[1][2][k]);
    out.dndx = glm::vec3(dn[0][0][k], dn[0][1][k], dn[0][2][k]);
    out.dndy = glm::vec3(dn[1][0][k], dn[1][1][k], dn[1][2][k]);
  }
}

#pragma GCC diagnostic pop

}  // namespace

void sphereDifferentials(const Scene& scene, std::span<const SphereFootprintRef> hits) {
  forEachDoubleLaneBlock(hits, [&](auto block) { sphereDifferentialsLanes(scene, block); });
}

void surfaceDifferentials(const Scene& scene, const Hit& hit, const SurfaceInteraction& si,
                          const glm::vec3& origin, const glm::vec3& d, const RayDifferential& ray,
                          bool curvature, SurfaceDifferentials& out) {
  std::construct_at(&out);  // in place: a copy from a temporary would wait on its stores
  const glm::vec3& n = si.ng;
  // A grazing ray's footprint is bounded at 10^4 times the head-on one: the coarsest level.
  float nd = glm::dot(n, d);
  if (!(std::abs(nd) >= 1e-4f)) nd = nd < 0.0f ? -1e-4f : 1e-4f;
  const float t = glm::dot(si.p - origin, d);
  // The neighbouring ray o + ∂o + s (d + ∂d) meets the tangent plane at s = t + ∂t (first order).
  const auto onPlane = [&](const glm::vec3& dodx, const glm::vec3& dddx) {
    const glm::vec3 dp = dodx + t * dddx;
    return dp - d * (glm::dot(n, dp) / nd);
  };
  out.dpdx = onPlane(ray.dodx, ray.dddx);
  out.dpdy = onPlane(ray.dody, ray.dddy);
  if (hit.kind == ShapeKind::Triangle) {
    if (si.mesh) triangleDifferentials(scene, hit, si, curvature, out);
  } else if (hit.kind == ShapeKind::Plane) {
    planeDifferentials(scene.planes[hit.shape], out);
  } else {
    const Material& material = scene.materials[si.material];
    const bool pattern = material.checker.has_value(), uv = material.textured();
    visitAnalyticShape(scene, hit.kind, hit.shape, [&](const auto& shape) {
      analyticDifferentials(scene, shape, hit, si, pattern, uv, curvature, out);
    });
  }
}

SurfaceDifferentials surfaceDifferentials(const Scene& scene, const Hit& hit,
                                          const SurfaceInteraction& si, const glm::vec3& origin,
                                          const glm::vec3& d, const RayDifferential& ray) {
  SurfaceDifferentials out;
  surfaceDifferentials(scene, hit, si, origin, d, ray, true, out);
  return out;
}

}  // namespace rt
