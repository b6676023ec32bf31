// The glTF JSON's numbers checked where tinygltf would misread them, before tinygltf parses it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace rt::gltf {

// What the JSON is read from: a .gltf file, or a GLB's JSON chunk with its BIN chunk's length
// (none without one).
struct GltfJsonSource {
  bool binary = false;
  std::optional<size_t> binChunk;
};

// Throws InputError "<name>: <glTF path>: <reason>" (paths as "accessors[3].count") for a number
// that overflows a double anywhere, and for the sizes and offsets tinygltf would read as 0 or
// refuse without naming a place: a negative or non-integral byteOffset, byteLength, byteStride
// or count of buffers, buffer views, accessors and their sparse parts; a count or byteLength
// below 1; a buffer longer than the largest file rt reads; in a GLB, a buffer without a uri that
// the BIN chunk does not hold; an image whose data URI holds no bytes. Syntax errors are left to
// tinygltf.
void checkGltfJson(std::string_view json, const std::string& name, const GltfJsonSource& source);

}  // namespace rt::gltf
