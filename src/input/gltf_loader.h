// glTF 2.0 (.gltf, .glb) scenes: geometry, materials, punctual lights and the camera.
#pragma once

#include <filesystem>
#include <glm/mat4x4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model_files.h"
#include "scene.h"

namespace rt {

// Loads a .gltf or .glb (scene `sceneIndex`, else the file's `scene`, else scenes[0]) into a new Scene: every
// node-primitive becomes one baked TriangleMesh (world-space vertices; this slice flattens instances), plus the
// materials, lights and camera. InputError "<file>: <glTF path>: <reason>" (e.g. meshes[2].primitives[0].indices)
// for anything malformed. Warnings to `warnings`. External buffers and images are read only from
// regular files inside the file's folder unless `access` allows outside paths (model_files.h).
// A file whose camera (or, without one, its geometry's centre) is farther than kRecentreBeyond
// out is re-centred on it (Scene::origin).
Scene loadGltf(const std::filesystem::path& file, std::vector<std::string>& warnings, std::optional<int> sceneIndex = {},
               std::optional<std::string> camera = {},  // camera: a name or an index as a string
               const FileAccess& access = {},
               // A JSON scene's placement of the file (its re-centring included), applied to every
               // node in double; the file is then not re-centred on its own.
               const std::optional<glm::dmat4>& root = {});

// True when `file` ends in .gltf or .glb, in any case.
bool isGltfPath(const std::filesystem::path& file);

}  // namespace rt
