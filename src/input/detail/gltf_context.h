// What every step of the glTF loader shares: the error context, glTF paths, node placements.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <glm/mat4x4.hpp>

#include "input_error.h"

namespace rt::gltf {

// Nodes the depth-first walk may visit (mesh placements have their own budget,
// placement_budget.h).
inline constexpr size_t kMaxNodeVisits = size_t(1) << 20;

// A glTF path element: "nodes[3]".
inline std::string idx(const char* array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// The parsed model, and where its errors and warnings go, each prefixed with the file's name.
struct Context {
  const tinygltf::Model& model;
  std::string file;
  std::vector<std::string>& warnings;

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw InputError(file + ": " + path + ": " + reason);
  }
  void warn(const std::string& message) const { warnings.push_back(file + ": " + message); }
};

// A node as the depth-first walk reaches it, with its world transform.
struct Placement {
  size_t node;
  glm::dmat4 world;
};

}  // namespace rt::gltf
