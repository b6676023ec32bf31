// Reads a JSON scene file (format: see README / the loader's key list) into a Scene.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "model_files.h"
#include "scene.h"

namespace rt {

// Throws InputError, one line naming the file and the JSON pointer (or line:column), for any
// bad input: syntax, duplicate or unknown keys, wrong types, values out of range, missing files.
// Non-fatal findings (e.g. dropped degenerate triangles) are appended to `warnings`. Mesh files
// (and a glTF's external files) must lie inside the scene's folder unless `access` allows
// otherwise.
Scene loadScene(const std::filesystem::path& file, std::vector<std::string>& warnings,
                const FileAccess& access = {});

}  // namespace rt
