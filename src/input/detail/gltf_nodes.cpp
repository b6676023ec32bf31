// The glTF node forest: validated once, walked depth-first into world placements, and the mesh
// uses (EXT_mesh_gpu_instancing's instances included) read from the placed nodes.
#include "gltf_nodes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "gltf_buffers.h"
#include "input_error.h"

namespace rt::gltf {
namespace {

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// A node's array of `count` finite numbers at `path`.
void checkNumbers(const Context& c, const std::vector<double>& v, size_t count,
                  const std::string& path) {
  if (v.size() != count) c.fail(path, "must have " + std::to_string(count) + " numbers");
  if (!finite(v)) c.fail(path, "non-finite value");
}

glm::dmat4 localMatrix(const Context& c, size_t nodeIndex) {
  const tinygltf::Node& node = c.model.nodes[nodeIndex];
  const std::string path = idx("nodes", nodeIndex);
  if (!node.matrix.empty()) {
    checkNumbers(c, node.matrix, 16, path + ".matrix");
    glm::dmat4 m;
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) m[col][row] = node.matrix[size_t(col * 4 + row)];
    if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
      c.fail(path + ".matrix", "not affine (last row must be 0 0 0 1)");
    return m;
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (const auto& v = node.translation; !v.empty()) {
    checkNumbers(c, v, 3, path + ".translation");
    t = translationMatrix(v[0], v[1], v[2]);
  }
  if (const auto& v = node.rotation; !v.empty()) {
    checkNumbers(c, v, 4, path + ".rotation");
    const std::optional<glm::dmat4> rotation = rotationMatrix(v[0], v[1], v[2], v[3]);
    if (!rotation) c.fail(path + ".rotation", "zero quaternion");
    r = *rotation;
  }
  if (const auto& v = node.scale; !v.empty()) {
    checkNumbers(c, v, 3, path + ".scale");
    s = scaleMatrix(v[0], v[1], v[2]);
  }
  return t * r * s;
}

[[noreturn]] void failTwoParents(const Context& c, size_t node, const std::string& first,
                                 const std::string& second) {
  c.fail(idx("nodes", node),
         "has two parents (" + first + " and " + second +
             "); glTF nodes form a tree, a mesh is shared by naming it from several nodes");
}

// Each node's parent (SIZE_MAX for none), every child index checked to exist and to be listed once.
std::vector<size_t> parentsOf(const Context& c) {
  const auto& nodes = c.model.nodes;
  std::vector<size_t> parentOf(nodes.size(), SIZE_MAX), slotOf(nodes.size(), 0);
  for (size_t n = 0; n < nodes.size(); ++n) {
    const auto& children = nodes[n].children;
    for (size_t k = 0; k < children.size(); ++k) {
      const int ch = children[k];
      if (ch < 0 || size_t(ch) >= nodes.size())
        c.fail(idx("nodes", n) + "." + idx("children", k),
               "node " + std::to_string(ch) + " does not exist");
      if (parentOf[size_t(ch)] != SIZE_MAX)
        failTwoParents(
            c, size_t(ch),
            idx("nodes", parentOf[size_t(ch)]) + "." + idx("children", slotOf[size_t(ch)]),
            idx("nodes", n) + "." + idx("children", k));
      parentOf[size_t(ch)] = n;
      slotOf[size_t(ch)] = k;
    }
  }
  return parentOf;
}

// With one parent each, a walk up from any node either reaches a root or loops; nodes already
// known to reach a root end later walks early, so this is linear.
void checkNoCycle(const Context& c, const std::vector<size_t>& parentOf) {
  // 0 unvisited, 1 on the current walk, 2 reaches a root
  std::vector<uint8_t> state(parentOf.size(), 0);
  for (size_t n = 0; n < parentOf.size(); ++n) {
    size_t m = n;
    while (m != SIZE_MAX && state[m] == 0) {
      state[m] = 1;
      m = parentOf[m];
    }
    if (m != SIZE_MAX && state[m] == 1)
      c.fail(idx("nodes", m), "the node hierarchy has a cycle through this node");
    for (m = n; m != SIZE_MAX && state[m] == 1; m = parentOf[m]) state[m] = 2;
  }
}

// A scene's root must be a root: a node some other node lists as its child is not one.
void checkSceneRoots(const Context& c, const std::vector<size_t>& parentOf) {
  const auto& scenes = c.model.scenes;
  for (size_t si = 0; si < scenes.size(); ++si)
    for (size_t r = 0; r < scenes[si].nodes.size(); ++r) {
      const int root = scenes[si].nodes[r];
      const std::string at = idx("scenes", si) + "." + idx("nodes", r);
      if (root < 0 || size_t(root) >= parentOf.size())
        c.fail(at, "node " + std::to_string(root) + " does not exist");
      if (parentOf[size_t(root)] != SIZE_MAX)
        c.fail(at, "node " + std::to_string(root) + " is not a root: " +
                       idx("nodes", parentOf[size_t(root)]) + " lists it as a child");
    }
}

// EXT_mesh_gpu_instancing: each instance's T·R·S, composed after the node's world when asked.
std::vector<InstanceTRS> gpuInstances(const Context& c, const tinygltf::Value& ext,
                                      const std::string& path) {
  if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject())
    c.fail(path, "no attributes object");
  const tinygltf::Value& attributes = ext.Get("attributes");
  std::optional<size_t> count;
  auto read = [&](const char* key, int type, const std::vector<int>& allowed) {
    std::vector<double> v;
    if (!attributes.Has(key)) return v;
    const tinygltf::Value& a = attributes.Get(key);
    const std::string ap = path + ".attributes." + key;
    if (!a.IsInt()) c.fail(ap, "must be an accessor index");
    v = readAccessor(c, a.GetNumberAsInt(), ap, {type}, allowed);
    const size_t n = v.size() / size_t(type == TINYGLTF_TYPE_VEC4 ? 4 : 3);
    if (count && *count != n)
      c.fail(ap, "count differs from the other attributes' (" + std::to_string(*count) + ")");
    count = n;
    if (!finite(v)) c.fail(ap, "non-finite value");
    return v;
  };
  const std::vector<double> t =
      read("TRANSLATION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
  const std::vector<double> r = read(
      "ROTATION", TINYGLTF_TYPE_VEC4,
      {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT});
  const std::vector<double> s = read("SCALE", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
  if (!count) c.fail(path + ".attributes", "none of TRANSLATION, ROTATION, SCALE");
  std::vector<InstanceTRS> instances(*count);
  for (size_t i = 0; i < *count; ++i) {
    InstanceTRS& trs = instances[i];
    if (!t.empty()) trs.translation = glm::vec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]);
    if (!r.empty()) {
      trs.rotation = glm::vec4(r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]);
      if (trs.rotation == glm::vec4(0.0f))
        c.fail(path + ".attributes.ROTATION", "zero quaternion at " + std::to_string(i));
    }
    if (!s.empty()) trs.scale = glm::vec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
  }
  return instances;
}

uint64_t uncappedTriangles(const tinygltf::Model& model, const tinygltf::Primitive& prim) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  int accessor = prim.indices;
  if (accessor < 0) {
    const auto position = prim.attributes.find("POSITION");
    accessor = position == prim.attributes.end() ? -1 : position->second;
  }
  if (accessor < 0 || size_t(accessor) >= model.accessors.size()) return 0;
  const uint64_t n = model.accessors[size_t(accessor)].count;
  if (mode == TINYGLTF_MODE_TRIANGLES) return n / 3;
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN)
    return n < 3 ? 0 : n - 2;
  return 0;
}

// The triangles a primitive declares, from its accessors' counts (nothing is decoded): 0 for
// points and lines, or for an accessor that does not exist, and at most 2^28, past what any
// accessor the loader accepts can hold (2 GiB of 4-byte indices). Building the mesh reports a
// bad accessor: one placement is never refused here for its own declared count.
uint64_t declaredTriangles(const tinygltf::Model& model, const tinygltf::Primitive& prim) {
  return std::min(uncappedTriangles(model, prim), uint64_t(1) << 28);
}

// The instances an EXT_mesh_gpu_instancing object declares: the largest count among its
// attributes' accessors (gpuInstances then checks that they agree and reads them).
uint64_t declaredInstances(const tinygltf::Model& model, const tinygltf::Value& ext) {
  if (!ext.IsObject() || !ext.Has("attributes")) return 0;
  const tinygltf::Value& attributes = ext.Get("attributes");
  uint64_t count = 0;
  for (const char* key : {"TRANSLATION", "ROTATION", "SCALE"}) {
    if (!attributes.IsObject() || !attributes.Has(key) || !attributes.Get(key).IsInt()) continue;
    const int a = attributes.Get(key).GetNumberAsInt();
    if (a >= 0 && size_t(a) < model.accessors.size())
      count = std::max<uint64_t>(count, model.accessors[size_t(a)].count);
  }
  return count;
}

}  // namespace

std::vector<size_t> validateNodeForest(const Context& c) {
  std::vector<size_t> parentOf = parentsOf(c);
  checkNoCycle(c, parentOf);
  checkSceneRoots(c, parentOf);
  return parentOf;
}

std::vector<int> chooseRoots(const Context& c, const std::vector<size_t>& parentOf,
                             const std::optional<int>& sceneIndex) {
  const tinygltf::Model& model = c.model;
  if (sceneIndex) {
    if (*sceneIndex < 0 || size_t(*sceneIndex) >= model.scenes.size())
      throw InputError(c.file + ": scene " + std::to_string(*sceneIndex) + " does not exist (" +
                       std::to_string(model.scenes.size()) + " scenes)");
    return model.scenes[size_t(*sceneIndex)].nodes;
  }
  if (model.defaultScene >= 0) {
    if (size_t(model.defaultScene) >= model.scenes.size())
      c.fail("scene", std::to_string(model.defaultScene) + " does not exist");
    return model.scenes[size_t(model.defaultScene)].nodes;
  }
  if (!model.scenes.empty()) return model.scenes[0].nodes;
  std::vector<int> roots;  // no scene: every node nobody parents
  for (size_t i = 0; i < parentOf.size(); ++i)
    if (parentOf[i] == SIZE_MAX) roots.push_back(int(i));
  return roots;
}

std::vector<Placement> placeNodes(const Context& c, const std::vector<int>& roots) {
  const auto& nodes = c.model.nodes;
  struct Frame {
    size_t node;
    glm::dmat4 world;
    size_t nextChild;
  };
  std::vector<Placement> placements;
  std::vector<Frame> stack;
  auto enter = [&](size_t n, const glm::dmat4& parent) {
    if (placements.size() >= kMaxNodeVisits)
      c.fail(idx("nodes", n), "more than 2^20 node placements");
    const glm::dmat4 world = parent * localMatrix(c, n);
    if (!std::isfinite(glm::determinant(world)))
      c.fail(idx("nodes", n), "non-finite world transform");
    placements.push_back({n, world});
    stack.push_back({n, world, 0});
  };
  std::vector<size_t> listedAt(nodes.size(), SIZE_MAX);  // each root's first place in `roots`
  for (size_t r = 0; r < roots.size(); ++r) {
    const auto root = size_t(roots[r]);
    if (listedAt[root] != SIZE_MAX)
      failTwoParents(c, root, "scenes.nodes[" + std::to_string(listedAt[root]) + "]",
                     "scenes.nodes[" + std::to_string(r) + "]");
    listedAt[root] = r;
    enter(root, glm::dmat4(1.0));
    while (!stack.empty()) {
      Frame& f = stack.back();
      const std::vector<int>& children = nodes[f.node].children;
      if (f.nextChild == children.size()) {
        stack.pop_back();
        continue;
      }
      const auto child = size_t(children[f.nextChild++]);
      const glm::dmat4 parent = f.world;  // enter may reallocate the stack
      enter(child, parent);
    }
  }
  return placements;
}

void placeUnder(const glm::dmat4& root, std::vector<Placement>& placements) {
  for (Placement& p : placements) p.world = root * p.world;
}

MeshUses collectMeshUses(const Context& c, const std::vector<Placement>& placements,
                         PlacementCount& count) {
  const tinygltf::Model& model = c.model;
  MeshUses out;
  out.useCount.assign(model.meshes.size(), 0);
  for (size_t pi = 0; pi < placements.size(); ++pi) {
    const Placement& p = placements[pi];
    const tinygltf::Node& node = model.nodes[p.node];
    if (node.mesh < 0) continue;
    if (size_t(node.mesh) >= model.meshes.size())
      c.fail(idx("nodes", p.node) + ".mesh",
             "mesh " + std::to_string(node.mesh) + " does not exist");
    const auto gi = node.extensions.find("EXT_mesh_gpu_instancing");
    const bool gpu = gi != node.extensions.end();
    const std::string path =
        idx("nodes", p.node) + (gpu ? ".extensions.EXT_mesh_gpu_instancing" : "");
    // Every world places each of the mesh's primitives: counted from the declared counts before
    // any world is made.
    const uint64_t worlds = gpu ? declaredInstances(model, gi->second) : 1;
    const auto& primitives = model.meshes[size_t(node.mesh)].primitives;
    if (primitives.empty()) count.add(worlds, 0);
    for (const tinygltf::Primitive& prim : primitives)
      count.add(worlds, declaredTriangles(model, prim));
    if (const std::string over = count.excess(); !over.empty()) c.fail(path, over);
    MeshUse use{pi};
    if (gpu) {
      use.gpu = true;
      use.instances = gpuInstances(c, gi->second, path);
      out.useCount[size_t(node.mesh)] += 2;  // instanced however few
    } else {
      out.useCount[size_t(node.mesh)] += 1;
    }
    out.uses.push_back(std::move(use));
  }
  return out;
}

}  // namespace rt::gltf
