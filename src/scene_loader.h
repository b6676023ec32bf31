// Reads a JSON scene file (format: see README / the loader's key list) into a Scene.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene.h"

namespace rt {

// Throws InputError, one line naming the file and the JSON pointer (or line:column), for any
// bad input: syntax, duplicate or unknown keys, wrong types, values out of range, missing files.
// Non-fatal findings (e.g. dropped degenerate triangles) are appended to `warnings`.
Scene loadScene(const std::filesystem::path& file, std::vector<std::string>& warnings);

}  // namespace rt
