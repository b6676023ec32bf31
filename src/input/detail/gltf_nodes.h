// The glTF node forest: checked once, its roots chosen, its nodes placed in the world, and the
// placements of meshes (GPU instances included) gathered from them.
#pragma once

#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>

#include "gltf_context.h"
#include "placement_budget.h"

namespace rt::gltf {

// Checks that the whole node graph, reached or not, is a forest (every child index exists, no
// node has two parents, following parents from any node ends at a root) and that every scene's
// nodes are roots of it. Returns each node's parent, SIZE_MAX for a root.
std::vector<size_t> validateNodeForest(const Context& c);

// The root nodes to place: those of scene `sceneIndex` when given, else of the file's `scene`,
// else of scenes[0], else every node without a parent.
std::vector<int> chooseRoots(const Context& c, const std::vector<size_t>& parentOf,
                             const std::optional<int>& sceneIndex);

// The nodes below `roots` depth-first, in document order, with their world transforms. Relies
// on validateNodeForest: only a root listed twice can reach a node twice.
std::vector<Placement> placeNodes(const Context& c, const std::vector<int>& roots);

// Places every node under `root` (a JSON scene's placement of the file), in double.
void placeUnder(const glm::dmat4& root, std::vector<Placement>& placements);

// One node's use of its mesh.
struct MeshUse {
  size_t placement;  // into the placements, whose world places the mesh
  // EXT_mesh_gpu_instancing: one instance per T·R·S, each after the node's world
  bool gpu = false;
  std::vector<InstanceTRS> instances;
};

struct MeshUses {
  std::vector<MeshUse> uses;  // in placement order
  // per mesh: its uses, a GPU-instanced use counting 2 (instanced however few)
  std::vector<size_t> useCount;
};

// The placements that place a mesh, each with its instances' worlds. Each node's mesh-primitive
// placements and their triangles join `count`, from the declared counts, before that node's
// worlds are made: a total over budget fails at the node (placement_budget.h).
MeshUses collectMeshUses(const Context& c, const std::vector<Placement>& placements,
                         PlacementCount& count);

}  // namespace rt::gltf
