// Reads a scene file into a Scene: a JSON scene (docs/scene-format.md), or a glTF or OBJ model.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "model_files.h"
#include "scene.h"

namespace rt {

// The file's kind comes from its extension (sceneFileKind, model_files.h): a glTF file loads as
// loadGltf, an OBJ file as loadObjScene, any other extension than .json (or none) is refused.
// Throws InputError naming the file and the JSON pointer (or line:column) for any bad input:
// syntax, duplicate or unknown keys, wrong types, values out of range, missing files. A JSON file
// with several mistakes gives one line for each, up to ErrorList::kMaxErrors; a syntax error ends
// the reading at once. Non-fatal findings (e.g. dropped degenerate triangles) are appended to
// `warnings`. Mesh files (and a glTF's external files) must lie inside the scene's folder unless
// `access` allows otherwise.
Scene loadScene(const std::filesystem::path& file, std::vector<std::string>& warnings,
                const FileAccess& access = {});

// A JSON scene given as text rather than a file (rt.Scene.from_dict): read exactly as loadScene
// reads a .json file, its messages naming `source` (for example "<dict>") where a file's would
// name the file, and the files it names looked up in `sceneDir` (inside it unless `access`
// allows otherwise). The scene's name is `source`.
Scene loadSceneText(const std::string& text, const std::string& source,
                    const std::filesystem::path& sceneDir, std::vector<std::string>& warnings,
                    const FileAccess& access = {});

}  // namespace rt
