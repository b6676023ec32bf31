// A glTF file parsed by tinygltf behind our checks (GLB layout, JSON nesting, file access), and
// the check of the extensions it names.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_context.h"
#include "model_files.h"

namespace rt::gltf {

struct ParsedGltf {
  tinygltf::Model model;
  // Each image's encoded bytes by glTF image index (those in a bufferView are read later, checked).
  std::map<int, FileBytes> encodedImages;  // an external file's shared
  std::vector<BufferBytes> buffers;        // each buffer's bytes, by glTF buffer index
  FileBytes bytes;                         // the file as read, freed with the rest of the load
  std::string warnings;                    // tinygltf's, one a line
};

// Reads and parses `file`; InputError "<file>: <reason>" when it cannot.
ParsedGltf parseGltf(const std::filesystem::path& file, const FileAccess& access);

// A required extension we do not implement is an error, a used one a warning; so are the
// textures the material rule ignores (one warning per file).
void checkExtensions(const Context& c);

// The file name's extension in lower case: ".glb".
std::string lowercaseExtension(const std::filesystem::path& file);

}  // namespace rt::gltf
