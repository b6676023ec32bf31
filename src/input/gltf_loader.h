// glTF 2.0 (.gltf, .glb) scenes: geometry, materials, punctual lights and the camera.
#pragma once

#include <cstddef>
#include <filesystem>
#include <glm/mat4x4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model_files.h"
#include "placement_budget.h"
#include "scene.h"

namespace rt {

// What one file may decode (each accessor once, the triangle lists, colours and texture
// coordinates derived from them) and build into meshes, in bytes: 4 GiB holds the doubles of
// every float attribute a file of the 2 GiB limit can store.
inline constexpr size_t kMaxGltfDecodedBytes = size_t(4) << 30;

// How a glTF file is loaded: which of its scenes and cameras, which files it may read, and where
// a JSON scene places it.
struct GltfLoadOptions {
  std::optional<int> scene;           // by index; absent: the file's `scene`, else scenes[0]
  std::optional<std::string> camera;  // a name, or an index as a string; absent: the first placed
  // external buffers and images: inside the file's folder unless allowed
  FileAccess files;
  // A JSON scene's placement of the file (its re-centring included), applied to every node in
  // double; the file is then not re-centred on its own.
  std::optional<glm::dmat4> root;
  // The decoding budget; tests lower it.
  size_t maxDecodedBytes = kMaxGltfDecodedBytes;
  // The running count of a JSON scene whose glTF objects share one placement budget; absent: the
  // file's own count.
  PlacementCount* placements = nullptr;
};

// Loads a .gltf or .glb into a new Scene: its placed meshes (a mesh placed once baked into world
// space, one placed several times built once and placed as Scene::instances), materials, lights
// and camera (docs/scene-format.md gives the material rule). InputError "<file>: <glTF path>:
// <reason>" (e.g. meshes[2].primitives[0].indices) for anything malformed; warnings to `warnings`.
// A file whose camera (or, without one, its geometry's centre) is farther than kRecentreBeyond
// out is re-centred on it (Scene::origin).
Scene loadGltf(const std::filesystem::path& file, std::vector<std::string>& warnings,
               const GltfLoadOptions& options = {});

// True when `file` ends in .gltf or .glb, in any case.
bool isGltfPath(const std::filesystem::path& file);

}  // namespace rt
