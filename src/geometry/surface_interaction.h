// The surface point a hit describes, rebuilt from the scene so every backend shades alike.
#pragma once

#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "ray.h"
#include "scene.h"
#include "tangent_frame.h"

namespace rt {

struct SurfaceInteraction {
  // on the surface: barycentric for triangles, reprojected for analytic shapes
  glm::vec3 p{0.0f};
  glm::vec3 pError{0.0f};   // per-component bound on |p − exact surface point|
  glm::vec3 ng{0.0f};       // unit geometric normal: outward for spheres, by winding for triangles
  glm::vec3 ns{0.0f};       // unit shading normal
  glm::dvec3 nsExact{0.0};  // ns before its rounding to float: the integrator bends its double
                            // directions about it (a float normal at a glass face near grazing
                            // exit moves the ray by up to 64× its rounding, stability case S9)
  glm::vec3 pattern{0.0f};  // checker coordinates: the plane's own (u, v, 0), else object space
  Color vertexColor{1.0f};  // interpolated per-vertex colour, multiplying k_d
  glm::vec2 uv[2]{};        // interpolated TEXCOORD_0 and _1 (0 where the mesh has none)
  const TriangleMesh* mesh = nullptr;  // triangles: the mesh hit (for per-hit coverage)
  uint32_t prim = 0;
  float b1 = 0, b2 = 0;  // triangles: the hit's barycentrics
  uint32_t material = 0;
  uint32_t objectId = 0;
};

SurfaceInteraction surfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit);
// The same, written into `out` (reset first): a caller keeping it in a larger struct avoids
// copying the returned one, whose load would wait on the stores that just made it.
void surfaceInteraction(const Scene& scene, const Ray& ray, const Hit& hit,
                        SurfaceInteraction& out);

// Prefetches what surfaceInteraction reads first of each triangle hit in `hits`: its index row
// (prefetchTriangleRows), then, reading those rows, its vertices' positions and normals
// (prefetchTriangleVertices), so that the misses of a batch overlap; shading them one hit at a
// time waits on each in turn (a large mesh's arrays are cold: Embree's leaves hold copies of the
// vertices). Neither changes anything a hit computes.
void prefetchTriangleRows(const Scene& scene, std::span<const Hit> hits);
void prefetchTriangleVertices(const Scene& scene, std::span<const Hit> hits);

// A hit sphereInteractions takes: on an untransformed sphere.
inline bool laneSphereHit(const Scene& scene, const Hit& hit) {
  return hit.kind == ShapeKind::Sphere && scene.spheres[hit.shape].transform == kNoTransform;
}

// One hit for sphereInteractions or triangleInteractions: its ray, and where its surface
// interaction goes.
struct HitRef {
  const Ray* ray;
  const Hit* hit;
  SurfaceInteraction* out;
};

// surfaceInteraction for hits on untransformed spheres (laneSphereHit), as many at once as the
// target has double lanes: each lane runs the scalar routine's double operations in the same
// order (every target builds with -ffp-contract=off), so each interaction has its bits (for a
// finite t; a NaN one gives NaN bounds whose sign may differ).
void sphereInteractions(const Scene& scene, std::span<const HitRef> hits);

// A hit triangleInteractions takes: on a mesh placed by no instance.
inline bool laneTriangleHit(const Hit& hit) {
  return hit.kind == ShapeKind::Triangle && hit.instance == kNoInstance;
}

// surfaceInteraction for such hits, as many at once as the target has double lanes, in the same
// bits: the point, its error bound, and the geometric and blended normals' normalisations (two
// chains of a square root and a division each) on the lanes; the texture coordinates and vertex
// colours one hit at a time, as the scalar routine.
void triangleInteractions(const Scene& scene, std::span<const HitRef> hits);

}  // namespace rt
