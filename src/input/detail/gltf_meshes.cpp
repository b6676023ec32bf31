// glTF primitives built into Scene meshes and instances (decoded once however often placed), and
// the re-centring on the camera or the placed geometry's centre that comes before.
#include "gltf_meshes.h"

#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/vector_relational.hpp>

#include "gltf_tangents.h"

namespace rt::gltf {
namespace {

bool isTriangles(const tinygltf::Primitive& prim) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
         mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

// Whether the primitive's POSITION accessor has neither a bufferView nor sparse values: every
// vertex is the origin, so no triangle survives validation. Such a primitive is skipped before
// anything is decoded (one of 2^24 vertices took 0.7 s and 747 MB to build and drop).
bool positionsAllAtOrigin(const Context& c, const tinygltf::Primitive& prim) {
  const auto it = prim.attributes.find("POSITION");
  if (it == prim.attributes.end() || it->second < 0 ||
      size_t(it->second) >= c.model.accessors.size())
    return false;
  const tinygltf::Accessor& a = c.model.accessors[size_t(it->second)];
  return a.bufferView < 0 && !a.sparse.isSparse;
}

// The primitives that build triangles: triangle modes, and not all at the origin.
bool buildsTriangles(const Context& c, const tinygltf::Primitive& prim) {
  return isTriangles(prim) && !positionsAllAtOrigin(c, prim);
}

Geometry& cachedGeometry(const Context& c, GeometryCache& cache, size_t meshIndex,
                         size_t primIndex) {
  auto it = cache.find({meshIndex, primIndex});
  if (it == cache.end())
    it = cache.emplace(std::make_pair(meshIndex, primIndex), readGeometry(c, meshIndex, primIndex))
             .first;
  return it->second;
}

// The centre of the placed geometry's box: each primitive's box of used vertices, its corners
// through each world of its use. None when that box is empty or not finite.
std::optional<glm::dvec3> placedGeometryCentre(const Context& c,
                                               const std::vector<Placement>& placements,
                                               const MeshUses& meshes, GeometryCache& geometry) {
  Bounds3d box;
  std::map<std::pair<size_t, size_t>, Bounds3d> objectBoxes;  // per primitive, not per placement
  for (const MeshUse& use : meshes.uses) {
    const auto meshIndex = size_t(c.model.nodes[placements[use.placement].node].mesh);
    const auto& primitives = c.model.meshes[meshIndex].primitives;
    for (size_t pi = 0; pi < primitives.size(); ++pi) {
      if (!buildsTriangles(c, primitives[pi])) continue;
      auto [known, added] = objectBoxes.try_emplace({meshIndex, pi});
      if (added) {
        const Geometry& g = cachedGeometry(c, geometry, meshIndex, pi);
        // A stray vertex must not move the scene: only what the triangles use and validation
        // keeps.
        known->second = usedBounds(*g.positions, *g.triangles);
      }
      const Bounds3d& objectBox = known->second;
      if (objectBox.empty()) continue;
      const glm::dmat4& world = placements[use.placement].world;
      if (!use.gpu) box.extend(objectBox.transformed(world));
      for (const InstanceTRS& trs : use.instances)
        box.extend(objectBox.transformed(world * trsMatrix(trs)));
    }
  }
  const glm::dvec3 center = box.center();
  if (std::isfinite(center.x) && std::isfinite(center.y) && std::isfinite(center.z)) return center;
  return std::nullopt;
}

bool finiteMatrix(const glm::dmat4& m) {
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row)
      if (!std::isfinite(m[col][row])) return false;
  return true;
}

// One primitive's geometry placed by `transform` (the identity for an instanced mesh, kept in
// object space): positions, normals (a mirroring transform reverses the winding, so the
// winding-based normal stays on the side the file's normals face), colours, texture coordinates.
// g's arrays stay in the load's cache for the other primitives that share them.
TriangleMesh buildMesh(const Context& c, const Geometry& g, const AffineTransform& transform,
                       const std::string& path, const std::string& meshName, uint32_t material) {
  TriangleMesh mesh;
  mesh.name = meshName;
  mesh.material = material;
  mesh.positions.reserve(g.positions->size());
  for (const glm::dvec3& v : *g.positions)
    mesh.positions.push_back(glm::vec3(transform.pointToWorld(v)));
  mesh.triangles = *g.triangles;
  if (transform.determinant() < 0.0)
    for (glm::uvec3& t : mesh.triangles) std::swap(t.y, t.z);
  if (g.normals) {
    bool bad = g.badNormals;
    mesh.normals.reserve(g.normals->size());
    for (const glm::dvec3& n : *g.normals) {
      if (bad) break;
      const glm::dvec3 w = transform.normalToWorld(n);
      const double length = glm::length(w);
      if (!(length > 0.0) || !std::isfinite(length)) {
        bad = true;
        break;
      }
      mesh.normals.push_back(glm::vec3(w / length));
    }
    if (bad) {
      mesh.normals.clear();
      c.warn(path + ".attributes.NORMAL: non-finite or zero normals; geometric normals used");
    }
  }
  if (g.colors) mesh.colors = *g.colors;
  for (int set = 0; set < 2; ++set)
    if (g.texcoords[set]) mesh.texcoords[set] = *g.texcoords[set];
  return mesh;
}

// An accessor's count when its source can hold it (a bufferView of at least that many bytes, or
// zeros within the per-file bound); none otherwise, and decoding then reports it precisely.
std::optional<size_t> plausibleCount(const Context& c, int accessor) {
  const auto& m = c.model;
  if (accessor < 0 || size_t(accessor) >= m.accessors.size()) return std::nullopt;
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  if (a.bufferView < 0) {
    if (a.count > kMaxUnbackedElements) return std::nullopt;
  } else if (size_t(a.bufferView) >= m.bufferViews.size() ||
             a.count > m.bufferViews[size_t(a.bufferView)].byteLength) {
    return std::nullopt;
  }
  return a.count;
}

// The bytes the mesh built from a primitive holds: float positions, normals, colours, texture
// coordinates per vertex, and its triangles.
size_t builtBytes(const Context& c, const tinygltf::Primitive& prim) {
  const auto attribute = [&](const char* name) {
    const auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  const std::optional<size_t> vertices = plausibleCount(c, attribute("POSITION"));
  if (!vertices) return 0;
  size_t perVertex = sizeof(glm::vec3);
  if (attribute("NORMAL") >= 0) perVertex += sizeof(glm::vec3);
  if (attribute("COLOR_0") >= 0) perVertex += sizeof(Color);
  for (const char* set : {"TEXCOORD_0", "TEXCOORD_1"})
    if (attribute(set) >= 0) perVertex += sizeof(glm::vec2);
  const std::optional<size_t> sequence =
      prim.indices < 0 ? vertices : plausibleCount(c, prim.indices);
  const size_t count = sequence.value_or(0);
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  const size_t triangles = mode == TINYGLTF_MODE_TRIANGLES ? count / 3 : count >= 3 ? count - 2 : 0;
  size_t perTriangle = sizeof(glm::uvec3);
  // A normal map's tangents: TANGENT per vertex, or generated per corner (the result, 48 bytes per
  // triangle, and MikkTSpace's working arrays, under 80 more: tangent_space.h).
  if (prim.material >= 0 && size_t(prim.material) < c.model.materials.size() &&
      c.model.materials[size_t(prim.material)].normalTexture.index >= 0) {
    perVertex += sizeof(glm::vec4);
    perTriangle += 3 * sizeof(glm::vec4) + 80;
    // without NORMAL the mesh is first unwelded (three positions, normals and uvs per triangle)
    // and MikkTSpace works on three vertices per triangle (20 bytes each)
    if (attribute("NORMAL") < 0)
      perTriangle += 3 * (2 * sizeof(glm::vec3) + sizeof(glm::vec2) + 20);
  }
  return *vertices * perVertex + triangles * perTriangle;
}

// What building the meshes carries from one primitive to the next.
struct MeshBuild {
  const Context& c;
  const std::vector<Placement>& placements;
  const MeshUses& meshes;
  GeometryCache& geometry;
  Scene& scene;
  uint32_t nextObjectId = 0;
  // (mesh, primitive) → instanced mesh index, or ~0u
  std::map<std::pair<size_t, size_t>, uint32_t> prototypes{};
  // The current use's index in Scene::placements once one of its primitives is instanced; ~0u
  // for a singular node world (its instances skipped).
  std::optional<uint32_t> usePlacement{};
  std::set<size_t> warnedModes{}, warnedSingular{};
  std::set<std::pair<size_t, size_t>> warnedOrigin{};
};

// The instanced mesh of (mesh, primitive) `key`, built on its first use; ~0u when none of its
// triangles is valid.
uint32_t prototype(MeshBuild& b, std::pair<size_t, size_t> key, const Geometry& g,
                   const std::string& path, const std::string& meshName, uint32_t material) {
  if (const auto proto = b.prototypes.find(key); proto != b.prototypes.end()) return proto->second;
  TriangleMesh mesh = buildMesh(b.c, g, AffineTransform(), path, meshName, material);
  mesh.instanced = true;
  removeInvalidTriangles(mesh, b.c.warnings);
  addTangents(b.c, g, AffineTransform(), b.scene.materials[material], path, mesh);
  uint32_t index = ~0u;
  if (!mesh.triangles.empty()) {
    index = uint32_t(b.scene.meshes.size());
    b.scene.meshes.push_back(std::move(mesh));
  }
  b.prototypes.emplace(key, index);
  return index;
}

bool invertible(const AffineTransform& transform) {
  const double det = transform.determinant();
  return det != 0.0 && std::isfinite(det) && finiteMatrix(transform.objectFromWorld());
}

// A GPU instance's scale keeps its node's world invertible (a rotation cannot make it singular):
// each factor non-zero and the product's reciprocal finite.
bool invertibleScale(const glm::vec3& s) {
  const double det = double(s.x) * double(s.y) * double(s.z);
  return det != 0.0 && std::isfinite(1.0 / det);
}

// The use's placement in Scene::placements, added on its first instanced primitive.
std::optional<uint32_t> usePlacement(MeshBuild& b, const MeshUse& use) {
  if (!b.usePlacement) {
    const AffineTransform transform(b.placements[use.placement].world);
    b.usePlacement = ~0u;
    if (invertible(transform)) {
      b.usePlacement = uint32_t(b.scene.placements.size());
      b.scene.placements.push_back(transform);
    }
  }
  return *b.usePlacement == ~0u ? std::nullopt : b.usePlacement;
}

// One instance of mesh `proto` per world of the use, each with its own object id; a singular
// world is skipped, with one warning per node.
void addInstances(MeshBuild& b, const MeshUse& use, size_t node, uint32_t proto) {
  const std::optional<uint32_t> placement = usePlacement(b, use);
  auto warnSingular = [&] {
    if (b.warnedSingular.insert(node).second)
      b.c.warn(idx("nodes", node) + ": a singular instance transform; that placement skipped");
  };
  if (!placement) return warnSingular();
  if (!use.gpu) {
    b.scene.instances.push_back(MeshInstance{proto, b.nextObjectId++, *placement});
    return;
  }
  b.scene.instances.reserve(b.scene.instances.size() + use.instances.size());
  for (const InstanceTRS& trs : use.instances) {
    if (!invertibleScale(trs.scale)) {
      warnSingular();
      continue;
    }
    b.scene.instances.push_back(MeshInstance{proto, b.nextObjectId++, *placement, true, trs});
  }
}

// Primitive `pi` of the use's mesh: skipped (points and lines), instanced, or baked.
void buildPrimitive(MeshBuild& b, const MeshUse& use, size_t pi) {
  const Context& c = b.c;
  const size_t node = b.placements[use.placement].node;
  const auto meshIndex = size_t(c.model.nodes[node].mesh);
  const tinygltf::Mesh& gmesh = c.model.meshes[meshIndex];
  const tinygltf::Primitive& prim = gmesh.primitives[pi];
  const std::string path = idx("meshes", meshIndex) + "." + idx("primitives", pi);
  if (!isTriangles(prim)) {
    const int mode = prim.mode;
    if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN)
      c.fail(path + ".mode", "unknown mode " + std::to_string(mode));
    if (b.warnedModes.insert(meshIndex).second)
      c.warn(idx("meshes", meshIndex) + ": point and line primitives skipped");
    return;
  }
  if (prim.material >= 0 && size_t(prim.material) >= c.model.materials.size())
    c.fail(path + ".material", "material " + std::to_string(prim.material) + " does not exist");
  if (positionsAllAtOrigin(c, prim)) {
    if (b.warnedOrigin.insert({meshIndex, pi}).second)
      c.warn(path +
             ".attributes.POSITION: " + idx("accessors", size_t(prim.attributes.at("POSITION"))) +
             " has neither a bufferView nor sparse values: every vertex is at the origin; "
             "skipped");
    return;
  }
  const Geometry& g = cachedGeometry(c, b.geometry, meshIndex, pi);
  const std::string meshName = c.file + ": " +
                               (gmesh.name.empty() ? idx("meshes", meshIndex) : gmesh.name) + "." +
                               idx("primitives", pi);
  const uint32_t material = prim.material < 0 ? 0u : uint32_t(prim.material) + 1;
  if (b.meshes.useCount[meshIndex] > 1) {
    const uint32_t proto = prototype(b, {meshIndex, pi}, g, path, meshName, material);
    if (proto != ~0u) addInstances(b, use, node, proto);
    return;
  }
  // Baked: this is the mesh's only placement (useCount 1).
  const AffineTransform placed(b.placements[use.placement].world);
  TriangleMesh mesh = buildMesh(c, g, placed, path, meshName, material);
  mesh.objectId = b.nextObjectId++;
  removeInvalidTriangles(mesh, c.warnings);
  addTangents(c, g, placed, b.scene.materials[material], path, mesh);
  if (mesh.triangles.empty()) return;
  b.scene.meshes.push_back(std::move(mesh));
}

}  // namespace

void recentre(const Context& c, const Placement* camera, std::vector<Placement>& placements,
              const MeshUses& meshes, GeometryCache& geometry, Scene& scene) {
  const std::optional<glm::dvec3> viewpoint =
      camera ? std::optional(glm::dvec3(camera->world[3]))
             : placedGeometryCentre(c, placements, meshes, geometry);
  if (!viewpoint || !glm::any(glm::greaterThan(glm::abs(*viewpoint), glm::dvec3(kRecentreBeyond))))
    return;
  scene.origin = *viewpoint;
  const glm::dmat4 shift = glm::translate(glm::dmat4(1.0), -scene.origin);
  for (Placement& p : placements) p.world = shift * p.world;  // GPU instances follow their node's
}

// Counts the elements primitive `pi` of mesh `meshIndex` builds from accessors without a
// bufferView (its POSITION and its indices) against kMaxUnbackedElements.
void chargeUnbackedUse(const Context& c, size_t meshIndex, size_t pi) {
  const tinygltf::Primitive& prim = c.model.meshes[meshIndex].primitives[pi];
  const auto position = prim.attributes.find("POSITION");
  const std::string path = idx("meshes", meshIndex) + "." + idx("primitives", pi);
  for (const auto& [accessor, where] :
       {std::pair{position == prim.attributes.end() ? -1 : position->second,
                  ".attributes.POSITION"},
        std::pair{prim.indices, ".indices"}}) {
    if (accessor < 0 || size_t(accessor) >= c.model.accessors.size()) continue;
    const tinygltf::Accessor& a = c.model.accessors[size_t(accessor)];
    // one over the bound on its own is reported by its decoding, with its count
    if (a.bufferView >= 0 || a.count > kMaxUnbackedElements) continue;
    if (a.count > kMaxUnbackedElements - c.unbackedBuilt)
      c.fail(path + where, idx("accessors", size_t(accessor)) +
                               " has no bufferView: the file's meshes would build more than " +
                               std::to_string(kMaxUnbackedElements) +
                               " elements from accessors without one");
    c.unbackedBuilt += a.count;
  }
}

void reserveBuiltMeshes(const Context& c, const std::vector<Placement>& placements,
                        const MeshUses& meshes) {
  std::set<std::pair<size_t, size_t>> prototypes;
  for (const MeshUse& use : meshes.uses) {
    const auto meshIndex = size_t(c.model.nodes[placements[use.placement].node].mesh);
    const auto& primitives = c.model.meshes[meshIndex].primitives;
    for (size_t pi = 0; pi < primitives.size(); ++pi) {
      if (!buildsTriangles(c, primitives[pi])) continue;
      // An instanced mesh is built once, however many instances place it.
      if (meshes.useCount[meshIndex] > 1 && !prototypes.insert({meshIndex, pi}).second) continue;
      chargeUnbackedUse(c, meshIndex, pi);
      const int position = primitives[pi].attributes.count("POSITION")
                               ? primitives[pi].attributes.at("POSITION")
                               : -1;
      c.chargeDecoded(
          idx("meshes", meshIndex) + "." + idx("primitives", pi) + ".attributes.POSITION",
          builtBytes(c, primitives[pi]),
          "building its mesh from " + idx("accessors", size_t(std::max(position, 0))) + ":");
    }
  }
}

void buildMeshes(const Context& c, const std::vector<Placement>& placements, const MeshUses& meshes,
                 GeometryCache& geometry, Scene& scene) {
  MeshBuild build{c, placements, meshes, geometry, scene};
  for (const MeshUse& use : meshes.uses) {
    const auto meshIndex = size_t(c.model.nodes[placements[use.placement].node].mesh);
    build.usePlacement.reset();
    for (size_t pi = 0; pi < c.model.meshes[meshIndex].primitives.size(); ++pi)
      buildPrimitive(build, use, pi);
  }
  for (TriangleMesh& m : scene.meshes)
    if (m.instanced) m.objectId = ~0u;  // never hit as itself: an instance's id is reported
  for (const MeshInstance& inst : scene.instances)
    if (scene.meshes[inst.mesh].objectId == ~0u) scene.meshes[inst.mesh].objectId = inst.objectId;
}

}  // namespace rt::gltf
