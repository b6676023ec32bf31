#include "ray_batch.h"

#include <algorithm>
#include <array>
#include <limits>

#include <glm/geometric.hpp>

#include "surface_interaction.h"

namespace rt {

namespace {

void write(const Scene& scene, const Ray& ray, const Hit& hit, float shift, size_t i,
           const BatchHits& out) {
  if (!hit.found()) {
    out.t[i] = std::numeric_limits<float>::infinity();
    out.geometry[i] = out.primitive[i] = kNoId;
    out.uv[2 * i] = out.uv[2 * i + 1] = 0.0f;
    out.normal[3 * i] = out.normal[3 * i + 1] = out.normal[3 * i + 2] = 0.0f;
    return;
  }
  out.t[i] = hit.t + shift;
  out.primitive[i] = hit.prim;
  out.uv[2 * i] = hit.u;
  out.uv[2 * i + 1] = hit.v;
  glm::vec3 ng;
  if (hit.kind == ShapeKind::Triangle && hit.instance == kNoInstance && hit.ng != glm::vec3(0.0f)) {
    ng = glm::normalize(hit.ng);
    out.geometry[i] = scene.meshes[hit.shape].objectId;
  } else if (hit.kind == ShapeKind::Triangle && hit.instance == kNoInstance) {
    // A baked triangle's normal as surfaceInteraction makes it, without the rest of the surface.
    const TriangleMesh& mesh = scene.meshes[hit.shape];
    const glm::uvec3 tri = mesh.triangles[hit.prim];
    const glm::dvec3 p0(mesh.positions[tri.x]), p1(mesh.positions[tri.y]),
        p2(mesh.positions[tri.z]);
    ng = glm::vec3(glm::normalize(glm::cross(p1 - p0, p2 - p0)));
    out.geometry[i] = mesh.objectId;
  } else {
    const SurfaceInteraction si = surfaceInteraction(scene, ray, hit);
    ng = si.ng;
    out.geometry[i] = si.objectId;
  }
  for (size_t c = 0; c < 3; ++c) out.normal[3 * i + c] = ng[int(c)];
}

}  // namespace

void intersectBatch(const Scene& scene, const Intersector& intersector, std::span<const Ray> rays,
                    size_t first, const float* shift, const BatchHits& out, bool coherent) {
  constexpr size_t kLanes = 16;
  std::array<Hit, kLanes> hits;
  for (size_t at = 0; at < rays.size(); at += kLanes) {
    const size_t n = std::min(kLanes, rays.size() - at);
    const auto batch = rays.subspan(at, n);
    if (coherent) {
      intersector.intersectCoherent(batch, std::span(hits).first(n));
    } else {
      for (size_t i = 0; i < n; ++i) {
        hits[i] = Hit{};
        intersector.intersect(batch[i], hits[i]);
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const size_t k = first + at + i;
      write(scene, batch[i], hits[i], shift ? shift[at + i] : 0.0f, k, out);
    }
  }
}

}  // namespace rt
