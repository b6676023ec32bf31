// What every step of the glTF loader shares: the error context, glTF paths, node placements.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <glm/mat4x4.hpp>

#include "gltf_loader.h"
#include "input_error.h"

namespace rt::gltf {

// Nodes the depth-first walk may visit (mesh placements have their own budget,
// placement_budget.h).
inline constexpr size_t kMaxNodeVisits = size_t(1) << 20;

// What one file may decode and build (gltf_loader.h).
inline constexpr size_t kMaxDecodedBytes = kMaxGltfDecodedBytes;

// Without a bufferView an accessor is zeros from nothing (a base for sparse values): at most 2^24
// elements in all such accessors of a file together.
inline constexpr size_t kMaxUnbackedElements = size_t(1) << 24;

// A glTF path element: "nodes[3]".
inline std::string idx(const char* array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// One buffer's bytes (byteLength of them), and what keeps them: a GLB's bytes, an external file's
// as SceneFiles shares them, or a data URI's as tinygltf decoded it (gltf_buffer_plan.h).
struct BufferBytes {
  const unsigned char* data = nullptr;
  size_t size = 0;
  std::shared_ptr<const std::vector<unsigned char>> owner;
};

// The parsed model, its buffers' bytes, and where its errors and warnings go, each prefixed with
// the file's name.
struct Context {
  const tinygltf::Model& model;
  const std::vector<BufferBytes>& buffers;  // model.buffers' data, which is left empty
  std::string file;
  std::vector<std::string>& warnings;

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw InputError(file + ": " + path + ": " + reason);
  }
  void warn(const std::string& message) const { warnings.push_back(file + ": " + message); }

  // The decoding budget (kMaxDecodedBytes unless a test lowers it) and what it has paid for.
  size_t maxDecodedBytes = kMaxDecodedBytes;
  mutable size_t decodedBytes = 0;
  mutable size_t unbackedElements = 0;
  // Elements the meshes build from accessors without a bufferView, each use counted (bounded by
  // kMaxUnbackedElements too: six primitives sharing one 2^24-vertex accessor of zeros built 100M).
  mutable size_t unbackedBuilt = 0;
  // Decoded data by what it is ("accessors[3] as dvec3"), shared by every reader of it.
  mutable std::map<std::string, std::shared_ptr<const void>> decoded{};

  // Counts `bytes` about to be decoded (or, with `what`, built) for `path` against the budget;
  // InputError when they would pass it.
  void chargeDecoded(const std::string& path, size_t bytes,
                     const std::string& what = "decoding") const {
    if (bytes > maxDecodedBytes - decodedBytes)
      fail(path, what + " " + std::to_string(bytes) + " more bytes would pass the budget of " +
                     std::to_string(maxDecodedBytes) + " bytes a file may decode and build (" +
                     std::to_string(decodedBytes) + " so far)");
    decodedBytes += bytes;
  }
};

// A node as the depth-first walk reaches it, with its world transform.
struct Placement {
  size_t node;
  glm::dmat4 world;
};

}  // namespace rt::gltf
