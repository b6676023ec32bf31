// The materials of an OBJ file: its .mtl files (mtllib) read for the names its faces use
// (usemtl), mapped to the Whitted material (the rule: docs/scene-format.md, OBJ), and their
// map_Kd images decoded.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "model_files.h"
#include "obj_scan.h"
#include "scene.h"

namespace rt::obj {

// One material as a .mtl file defines it, its map_Kd not yet decoded.
struct MtlMaterial {
  Material material;
  std::string diffuseMap;  // as written, relative to the .mtl's folder; empty: none
  size_t diffuseMapLine = 0;
  size_t library = 0;  // which of the OBJ's .mtl files defined it
};

// Parses the .mtl text of `name` for the materials `wanted` names (name → slot), each into
// found[slot] with `library` unless one was found before (the first definition counts). Every
// material's numbers are checked, used or not. Throws InputError
// "<name>:<line>: …" for a malformed or out-of-range number; warns once for the keys it does not
// use.
void parseMtl(std::string_view text, const std::string& name,
              const std::unordered_map<std::string, uint32_t>& wanted,
              std::vector<std::optional<MtlMaterial>>& found, std::vector<std::string>& warnings,
              size_t library = 0);

// The materials of the OBJ `objName`: per usemtl slot the index into `materials`, or kNoSlot when
// no .mtl file defines it (one warning names those).
struct ObjMaterials {
  std::vector<uint32_t> slotMaterial;
  std::vector<Material> materials;
  std::vector<std::string> names;
  std::vector<TextureImage> images;  // indexed by the materials' diffuseTexture.image
};

// Reads the scan's .mtl files through `files`, relative to `folder` (the OBJ's), and each map_Kd
// image relative to its .mtl's folder, decoded as sRGB within the texel budget. A file that cannot
// be opened (missing) is a warning, one outside the folder an error; an image that cannot be
// decoded is an error, a missing one a warning (the material is then untextured).
ObjMaterials readObjMaterials(const ObjScan& scan, SceneFiles& files,
                              const std::filesystem::path& folder, const std::string& objName,
                              std::vector<std::string>& warnings);

}  // namespace rt::obj
