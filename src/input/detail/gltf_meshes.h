// glTF meshes built from the placed primitives (baked into world space, or built once and
// instanced), and the re-centring of a file that lies far out.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "bounds3d.h"
#include "gltf_buffers.h"
#include "gltf_nodes.h"
#include "mesh_validation.h"
#include "scene.h"

namespace rt::gltf {

// Each placed primitive's geometry, decoded once per (mesh, primitive).
using GeometryCache = std::map<std::pair<size_t, size_t>, Geometry>;

// Re-centring, as for JSON scenes: where the camera (or, without a placed one, the centre of
// the placed geometry, at which the default framing will look) lies farther than
// kRecentreBeyond from the origin in any coordinate, every placement and mesh use is moved in
// double so that it becomes the origin, before anything is rounded to float; Scene::origin
// keeps the offset.
void recentre(const Context& c, const Placement* camera, std::vector<Placement>& placements,
              MeshUses& meshes, GeometryCache& geometry, Scene& scene);

// Scene::meshes and Scene::instances from the mesh uses: a mesh placed once is baked into
// world space; one placed by several nodes, or by EXT_mesh_gpu_instancing, is built once in
// object space and placed as instances, one per node-primitive, each with its own object id.
void buildMeshes(const Context& c, const std::vector<Placement>& placements, const MeshUses& meshes,
                 GeometryCache& geometry, Scene& scene);

// The box around the vertices the triangles use (each visited once; a file may carry others),
// counting only those validation keeps: finite and within ±kMaxCoordinate. Empty when none is
// left. Indices must be in range.
template <class Positions>  // std::vector<glm::dvec3> (decoded) or a mesh's PaddedVec3Array
Bounds3d usedBounds(const Positions& positions, const std::vector<glm::uvec3>& triangles) {
  std::vector<uint8_t> used(positions.size(), 0);
  for (const glm::uvec3& t : triangles) used[t.x] = used[t.y] = used[t.z] = 1;
  Bounds3d box;
  for (size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec3 q(positions[v]);
    if (!used[v] || !(std::abs(q.x) <= kMaxCoordinate && std::abs(q.y) <= kMaxCoordinate &&
                      std::abs(q.z) <= kMaxCoordinate))
      continue;
    box.extend(q);
  }
  return box;
}

}  // namespace rt::gltf
