#include "surface_interaction.h"

#include <algorithm>
#include <cmath>
#include <experimental/simd>
#include <memory>
#include <optional>

#include <glm/geometric.hpp>

#include "analytic_shapes.h"
#include "float_error.h"
#include "float_lanes.h"
#include "shape_uv.h"
#include "sphere_shape.h"

namespace rt {

namespace {

// Error of rounding a double-precision point to float, plus the double computation's own.
glm::vec3 roundingError(const glm::dvec3& p, const glm::dvec3& magnitude) {
  return glm::vec3(double(gamma<float>(2)) * glm::abs(p) + gamma<double>(8) * magnitude);
}

template <class Shape>
void analyticInteraction(const Scene& scene, const Shape& shape, const Ray& ray, const Hit& hit,
                         SurfaceInteraction& si) {
  const AnalyticSurface surface =
      analyticSurface(shape, scene, ray.origin, ray.direction, hit.t, uint8_t(hit.prim));
  si.p = surface.p;
  si.pError = surface.pError;
  si.ng = surface.n;
  si.ns = surface.n;
  si.nsExact = surface.nExact;
  si.pattern = surface.pattern;
  si.material = shape.material;
  si.objectId = shape.objectId;
  // TEXCOORD_0 from the shape's parameterisation, only for a textured material
  if (scene.materials[shape.material].textured())
    si.uv[0] = glm::vec2(shapeUv(shape, surface.objectPoint, uint8_t(hit.prim)));
}

void planeInteraction(const Scene& scene, const Plane& pl, const Ray& ray, const Hit& hit,
                      SurfaceInteraction& si) {
  const glm::dvec3 n(pl.normal), q(pl.point);
  glm::dvec3 p = glm::dvec3(ray.origin) + double(hit.t) * glm::dvec3(ray.direction);
  p -= n * glm::dot(n, p - q);  // back onto the plane
  si.p = glm::vec3(p);
  si.pError = roundingError(p, glm::abs(p) + glm::abs(q));
  si.ng = pl.normal;
  si.ns = pl.normal;
  si.nsExact = n;
  glm::vec3 t1, t2;
  tangentFrame(pl.normal, t1, t2);
  const glm::dvec3 rel = p - q;
  si.pattern =
      glm::vec3(float(glm::dot(rel, glm::dvec3(t1))), float(glm::dot(rel, glm::dvec3(t2))), 0.0f);
  if (scene.materials[pl.material].textured()) si.uv[0] = planeUv(si.pattern);
  si.material = pl.material;
  si.objectId = pl.objectId;
}

// What every triangle hit shares, baked or instanced: the hit's identity, its texture
// coordinates and vertex colour.
void triangleAttributes(const TriangleMesh& mesh, const Hit& hit, double b0, double b1, double b2,
                        SurfaceInteraction& si) {
  const glm::uvec3 tri = mesh.triangles[hit.prim];
  si.mesh = &mesh;
  si.prim = hit.prim;
  si.b1 = hit.u;
  si.b2 = hit.v;
  for (int k = 0; k < 2; ++k) {
    const auto& uvs = mesh.texcoords[k];
    if (uvs.empty()) continue;
    si.uv[k] = glm::vec2(b0 * glm::dvec2(uvs[tri.x]) + b1 * glm::dvec2(uvs[tri.y]) +
                         b2 * glm::dvec2(uvs[tri.z]));
  }
  if (!mesh.colors.empty())
    si.vertexColor =
        glm::vec3(b0 * glm::dvec3(mesh.colors[tri.x]) + b1 * glm::dvec3(mesh.colors[tri.y]) +
                  b2 * glm::dvec3(mesh.colors[tri.z]));
  si.material = mesh.material;
}

// The barycentric blend of the vertex normals, or nullopt where it degenerates.
std::optional<glm::dvec3> blendedNormal(const TriangleMesh& mesh, const glm::uvec3& tri, double b0,
                                        double b1, double b2) {
  if (mesh.normals.empty()) return std::nullopt;
  return b0 * glm::dvec3(mesh.normals[tri.x]) + b1 * glm::dvec3(mesh.normals[tri.y]) +
         b2 * glm::dvec3(mesh.normals[tri.z]);
}

// A unit vector in double, or nullopt for a degenerate or non-finite one.
std::optional<glm::dvec3> unit(const glm::dvec3& n) {
  const double len = glm::length(n);
  if (!(len > 1e-12) || !std::isfinite(len)) return std::nullopt;
  return n / len;
}

void triangleInteraction(const TriangleMesh& mesh, const Hit& hit, const glm::dvec3& origin,
                         SurfaceInteraction& si) {
  const glm::uvec3 tri = mesh.triangles[hit.prim];
  const glm::dvec3 p0(mesh.positions[tri.x]), p1(mesh.positions[tri.y]), p2(mesh.positions[tri.z]);
  const double b1 = hit.u, b2 = hit.v, b0 = 1.0 - b1 - b2;
  // on the triangle's plane whatever the barycentrics
  const glm::dvec3 p = b0 * p0 + b1 * p1 + b2 * p2;
  si.p = glm::vec3(p);
  si.pError = roundingError(p, glm::abs(b0 * p0) + glm::abs(b1 * p1) + glm::abs(b2 * p2));
  const glm::dvec3 ng = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  si.ng = glm::vec3(ng);
  si.nsExact = ng;
  // Smooth shading by barycentric interpolation; a degenerate blend keeps the geometric normal.
  if (const auto n = blendedNormal(mesh, tri, b0, b1, b2))
    if (const auto ns = unit(*n)) si.nsExact = *ns;
  si.ns = glm::vec3(si.nsExact);
  triangleAttributes(mesh, hit, b0, b1, b2, si);
  si.pattern = glm::vec3(p + origin);  // the file's world space
  si.objectId = mesh.objectId;
}

// A hit on a placed instance: the point and normals are rebuilt in object space in double and
// carried to the world by the instance's transform.
void instancedTriangleInteraction(const TriangleMesh& mesh, const MeshInstance& instance,
                                  const AffineTransform& worldFromObject, const Hit& hit,
                                  const glm::dvec3& origin, SurfaceInteraction& si) {
  const glm::uvec3 tri = mesh.triangles[hit.prim];
  const glm::dvec3 p0(mesh.positions[tri.x]), p1(mesh.positions[tri.y]), p2(mesh.positions[tri.z]);
  const double b1 = hit.u, b2 = hit.v, b0 = 1.0 - b1 - b2;
  const glm::dvec3 pObject = b0 * p0 + b1 * p1 + b2 * p2;
  const glm::dvec3 p = worldFromObject.pointToWorld(pObject);
  si.p = glm::vec3(p);
  // The baked bound with the transformed magnitude, plus one float rounding of it: the backends
  // trace the surface under a float transform (Embree) or as float world vertices (naive), each
  // within half an ULP of that magnitude of the double-precision placement used here.
  const glm::dvec3 magnitude =
      worldFromObject.magnitude(glm::abs(b0 * p0) + glm::abs(b1 * p1) + glm::abs(b2 * p2));
  si.pError = roundingError(p, magnitude) + glm::vec3(double(gamma<float>(1)) * magnitude);
  // Normals by the inverse transpose. Baking a mirroring transform swaps the winding, so the
  // baked mesh's winding normal is this one too: the mirror image of the object's normal.
  const glm::dvec3 ng = glm::normalize(worldFromObject.normalToWorld(glm::cross(p1 - p0, p2 - p0)));
  si.ng = glm::vec3(ng);
  si.nsExact = ng;
  if (const auto n = blendedNormal(mesh, tri, b0, b1, b2))
    if (const auto ns = unit(worldFromObject.normalToWorld(*n))) si.nsExact = *ns;
  si.ns = glm::vec3(si.nsExact);
  triangleAttributes(mesh, hit, b0, b1, b2, si);
  si.pattern = glm::vec3(p + origin);  // the file's world space, as for a baked mesh
  si.objectId = instance.objectId;
}

// libstdc++ 12's AVX-512 square roots and conversions start from _mm512_undefined_*, which GCC
// then reports as used uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// analyticInteraction<Sphere> for an untransformed sphere, one hit per double lane:
// analyticSurface's and ShapeTraits<Sphere>::project's operations in their order.
void sphereInteractionLanes(const Scene& scene, std::span<const HitRef> hits) {
  namespace stdx = std::experimental;
  using Lanes = stdx::native_simd<double>;
  const size_t n = hits.size();  // ≤ Lanes::size()
  const auto lanes = [&](auto&& value) {
    return Lanes([&](auto k) { return k < n ? double(value(hits[k])) : 0.0; });
  };
  const auto sphere = [&](const HitRef& h) -> const Sphere& { return scene.spheres[h.hit->shape]; };
  Lanes o[3], d[3], c[3], x[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = lanes([&](const HitRef& h) { return h.ray->origin[a]; });
    d[a] = lanes([&](const HitRef& h) { return h.ray->direction[a]; });
    c[a] = lanes([&](const HitRef& h) { return sphere(h).center[a]; });
  }
  const Lanes t = lanes([](const HitRef& h) { return h.hit->t; });
  const Lanes r = lanes([&](const HitRef& h) { return sphere(h).radius; });
  for (int a = 0; a < 3; ++a) x[a] = o[a] + t * d[a];
  Lanes q[3], local[3], pError[3], pattern[3];
  projectOnSphereLanes(x, c, r, q, local);
  const Lanes tScale = abs(t);
  for (int a = 0; a < 3; ++a) {
    const Lanes scale = glmAbsLanes(o[a]) + tScale * glmAbsLanes(d[a]) + glmAbsLanes(q[a]);
    pError[a] = double(gamma<float>(2)) * glmAbsLanes(q[a]) + gamma<double>(32) * scale;
    pattern[a] = q[a] + scene.origin[a];
  }
  for (size_t k = 0; k < n; ++k) {
    const HitRef& h = hits[k];
    const Sphere& s = sphere(h);
    SurfaceInteraction& si = *h.out;
    std::construct_at(&si);  // in place, as surfaceInteraction
    const glm::dvec3 normal(local[0][k], local[1][k], local[2][k]);
    si.p = glm::vec3(float(q[0][k]), float(q[1][k]), float(q[2][k]));
    si.pError = glm::vec3(float(pError[0][k]), float(pError[1][k]), float(pError[2][k]));
    si.ng = si.ns = glm::vec3(normal);
    si.nsExact = normal;
    si.pattern = glm::vec3(float(pattern[0][k]), float(pattern[1][k]), float(pattern[2][k]));
    si.material = s.material;
    si.objectId = s.objectId;
    if (scene.materials[s.material].textured())
      si.uv[0] = glm::vec2(shapeUv(s, glm::dvec3(q[0][k], q[1][k], q[2][k]), uint8_t(h.hit->prim)));
  }
}

// triangleInteraction for hits on meshes placed by no instance, one hit per double lane: its
// double operations in their order (glm's cross, dot, normalize and length written out).
void triangleInteractionLanes(const Scene& scene, std::span<const HitRef> hits) {
  namespace stdx = std::experimental;
  using Lanes = stdx::native_simd<double>;
  using Mask = Lanes::mask_type;
  constexpr size_t kWidth = Lanes::size();
  const size_t n = hits.size();  // ≤ kWidth
  const TriangleMesh* meshes[kWidth];
  glm::uvec3 rows[kWidth];
  for (size_t k = 0; k < n; ++k) {
    meshes[k] = &scene.meshes[hits[k].hit->shape];
    rows[k] = meshes[k]->triangles[hits[k].hit->prim];
  }
  const auto lanes = [&](auto&& value) {
    return Lanes([&](auto k) { return k < n ? double(value(k)) : 0.0; });
  };
  Lanes v[3][3];  // v[corner][axis]
  for (int c = 0; c < 3; ++c)
    for (int a = 0; a < 3; ++a)
      v[c][a] = lanes([&](size_t k) { return meshes[k]->positions[rows[k][c]][a]; });
  const Lanes b1 = lanes([&](size_t k) { return hits[k].hit->u; });
  const Lanes b2 = lanes([&](size_t k) { return hits[k].hit->v; });
  const Lanes b0 = 1.0 - b1 - b2;
  Lanes p[3], pError[3], pattern[3];
  for (int a = 0; a < 3; ++a) {
    p[a] = b0 * v[0][a] + b1 * v[1][a] + b2 * v[2][a];
    const Lanes magnitude =
        glmAbsLanes(b0 * v[0][a]) + glmAbsLanes(b1 * v[1][a]) + glmAbsLanes(b2 * v[2][a]);
    pError[a] = double(gamma<float>(2)) * glmAbsLanes(p[a]) + gamma<double>(8) * magnitude;
    pattern[a] = p[a] + scene.origin[a];
  }
  // ng = normalize(cross(p1 - p0, p2 - p0))
  Lanes e1[3], e2[3], ng[3];
  for (int a = 0; a < 3; ++a) {
    e1[a] = v[1][a] - v[0][a];
    e2[a] = v[2][a] - v[0][a];
  }
  const Lanes cross[3] = {e1[1] * e2[2] - e2[1] * e1[2], e1[2] * e2[0] - e2[2] * e1[0],
                          e1[0] * e2[1] - e2[0] * e1[1]};
  const Lanes inverse = 1.0 / sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
  for (int a = 0; a < 3; ++a) ng[a] = cross[a] * inverse;
  // the blended vertex normal, where the mesh has normals, and its unit vector
  unsigned smooth = 0;
  for (size_t k = 0; k < n; ++k) smooth |= unsigned(!meshes[k]->normals.empty()) << k;
  Lanes ns[3] = {ng[0], ng[1], ng[2]};
  if (smooth != 0) {
    const auto normal = [&](int c, int a) {
      return lanes(
          [&](size_t k) { return smooth >> k & 1u ? meshes[k]->normals[rows[k][c]][a] : 0.0f; });
    };
    Lanes blended[3];
    for (int a = 0; a < 3; ++a)
      blended[a] = b0 * normal(0, a) + b1 * normal(1, a) + b2 * normal(2, a);
    const Lanes length =
        sqrt(blended[0] * blended[0] + blended[1] * blended[1] + blended[2] * blended[2]);
    const Lanes smoothLanes = lanes([&](size_t k) { return smooth >> k & 1u ? 1.0 : 0.0; });
    const Mask usable = smoothLanes != 0.0 && length > 1e-12 && isfinite(length);
    for (int a = 0; a < 3; ++a) where(usable, ns[a]) = blended[a] / length;
  }
  for (size_t k = 0; k < n; ++k) {
    const Hit& hit = *hits[k].hit;
    const TriangleMesh& mesh = *meshes[k];
    SurfaceInteraction& si = *hits[k].out;
    std::construct_at(&si);  // in place, as surfaceInteraction
    si.p = glm::vec3(float(p[0][k]), float(p[1][k]), float(p[2][k]));
    si.pError = glm::vec3(float(pError[0][k]), float(pError[1][k]), float(pError[2][k]));
    si.ng = glm::vec3(float(ng[0][k]), float(ng[1][k]), float(ng[2][k]));
    si.nsExact = glm::dvec3(ns[0][k], ns[1][k], ns[2][k]);
    si.ns = glm::vec3(si.nsExact);
    triangleAttributes(mesh, hit, b0[k], b1[k], b2[k], si);
    si.pattern = glm::vec3(float(pattern[0][k]), float(pattern[1][k]), float(pattern[2][k]));
    si.objectId = mesh.objectId;
  }
}

#pragma GCC diagnostic pop

}  // namespace

void triangleInteractions(const Scene& scene, std::span<const HitRef> hits) {
  forEachDoubleLaneBlock(hits, [&](auto block) { triangleInteractionLanes(scene, block); });
}

void prefetchTriangleRows(const Scene& scene, std::span<const Hit> hits) {
  for (const Hit& hit : hits)
    if (hit.kind == ShapeKind::Triangle)
      __builtin_prefetch(&scene.meshes[hit.shape].triangles[hit.prim]);
}

void prefetchTriangleVertices(const Scene& scene, std::span<const Hit> hits) {
  for (const Hit& hit : hits) {
    if (hit.kind != ShapeKind::Triangle) continue;
    const TriangleMesh& mesh = scene.meshes[hit.shape];
    const glm::uvec3 tri = mesh.triangles[hit.prim];
    for (int k = 0; k < 3; ++k) {
      __builtin_prefetch(&mesh.positions[tri[k]]);
      if (!mesh.normals.empty()) __builtin_prefetch(&mesh.normals[tri[k]]);
    }
  }
}

void sphereInteractions(const Scene& scene, std::span<const HitRef> hits) {
  forEachDoubleLaneBlock(hits, [&](auto block) { sphereInteractionLanes(scene, block); });
}

SurfaceInteraction surfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit) {
  SurfaceInteraction si;
  surfaceInteraction(scene, ray, hit, si);
  return si;
}

void surfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit,
                        SurfaceInteraction& si) {
  std::construct_at(&si);  // in place: a copy from a temporary would wait on its stores
  if (hit.kind == ShapeKind::Triangle) {
    if (hit.instance != kNoInstance)
      instancedTriangleInteraction(scene.meshes[hit.shape], scene.instances[hit.instance],
                                   scene.instanceTransform(hit.instance), hit, scene.origin, si);
    else
      triangleInteraction(scene.meshes[hit.shape], hit, scene.origin, si);
  } else if (hit.kind == ShapeKind::Plane) {
    planeInteraction(scene, scene.planes[hit.shape], ray, hit, si);
  } else {
    visitAnalyticShape(scene, hit.kind, hit.shape,
                       // or a miss
                       [&](const auto& shape) { analyticInteraction(scene, shape, ray, hit, si); });
  }
}

}  // namespace rt
