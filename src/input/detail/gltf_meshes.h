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
#include "model_framing.h"
#include "scene.h"

namespace rt::gltf {

// Each placed primitive's geometry by (mesh, primitive); its arrays are shared through the cache.
using GeometryCache = std::map<std::pair<size_t, size_t>, Geometry>;

// Re-centring, as for JSON scenes: where the camera (or, without a placed one, the centre of
// the placed geometry, at which the default framing will look) lies farther than
// kRecentreBeyond from the origin in any coordinate, every placement and mesh use is moved in
// double so that it becomes the origin, before anything is rounded to float; Scene::origin
// keeps the offset.
void recentre(const Context& c, const Placement* camera, std::vector<Placement>& placements,
              const MeshUses& meshes, GeometryCache& geometry, Scene& scene);

// Charges the meshes that buildMeshes will build (each baked use, each instanced mesh once) to
// the file's decoding budget from the accessors' counts, before anything is decoded.
void reserveBuiltMeshes(const Context& c, const std::vector<Placement>& placements,
                        const MeshUses& meshes);

// Scene::meshes and Scene::instances from the mesh uses: a mesh placed once is baked into
// world space; one placed by several nodes, or by EXT_mesh_gpu_instancing, is built once in
// object space and placed as instances, one per node-primitive, each with its own object id.
void buildMeshes(const Context& c, const std::vector<Placement>& placements, const MeshUses& meshes,
                 GeometryCache& geometry, Scene& scene);

}  // namespace rt::gltf
