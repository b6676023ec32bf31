// The glTF file read and parsed: its bytes, the GLB and nesting checks tinygltf lacks, tinygltf's
// parse with file access gated, then the extensions it names checked against those we implement.
#include "gltf_parse.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>

#include "gltf_json_check.h"
#include "input_error.h"
#include "json_reader.h"

namespace rt::gltf {
namespace {

namespace fs = std::filesystem;

// Extensions whose meaning we implement, or which only touch what this slice ignores.
const std::set<std::string> kSupported = {
    "KHR_lights_punctual",   "KHR_materials_emissive_strength",
    "KHR_materials_ior",     "KHR_materials_transmission",
    "KHR_materials_unlit",   "KHR_mesh_quantization",
    "KHR_texture_transform", "EXT_mesh_gpu_instancing",
    "EXT_texture_webp",
};

// tinygltf's file access for external buffers and images: only regular files in the model's
// folder (unless allowed), read by readModelFile; ~ and $VARIABLES are not expanded, and the
// current directory is not searched. The first refusal is kept for the error message.
struct FileGate {
  std::string folder;  // absolute; tinygltf joins it with each URI
  bool allowOutside = false;
  std::string failure;

  // The URI as the file wrote it (after tinygltf's percent-decoding), for messages.
  std::string uri(const std::string& path) const {
    return path.rfind(folder + "/", 0) == 0 ? path.substr(folder.size() + 1) : path;
  }
  tinygltf::FsCallbacks callbacks() {
    tinygltf::FsCallbacks fs{};
    // Only the folder-relative candidate "exists", so tinygltf reads it and never tries "./uri".
    fs.FileExists = [](const std::string& path, void* user) {
      const auto& gate = *static_cast<const FileGate*>(user);
      return path.rfind(gate.folder + "/", 0) == 0;
    };
    fs.ExpandFilePath = [](const std::string& path, void*) { return path; };
    fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err,
                          const std::string& path, void* user) {
      auto& gate = *static_cast<FileGate*>(user);
      std::string reason;
      if (!gate.allowOutside && !liesInside(path, gate.folder))
        reason = "outside the model's folder " + gate.folder +
                 " (rt render --allow-outside-paths permits it)";
      else if (!readModelFile(path, *out, reason))
        reason = "cannot read " + path + ": " + reason;
      else if (out->empty())
        reason = "empty file " + path;
      if (reason.empty()) return true;
      const std::string message = "uri \"" + gate.uri(path) + "\": " + reason;
      if (gate.failure.empty()) gate.failure = message;
      if (err) *err += message + "\n";
      return false;
    };
    fs.WriteWholeFile = nullptr;
    fs.user_data = this;
    return fs;
  }
};

uint32_t readU32(const std::vector<unsigned char>& b, size_t at) {
  return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
         uint32_t(b[at + 3]) << 24;
}

// Checks a GLB's header and chunk table against the bytes present before tinygltf reads it
// (tinygltf 2.7 bounds the BIN chunk without its 8-byte header, and its messages name no
// place). Returns the length the header declares, which the chunks fill.
uint32_t checkGlb(const std::vector<unsigned char>& b, const std::string& name) {
  auto fail = [&](const std::string& reason) { throw InputError(name + ": GLB " + reason); };
  if (b.size() < 12) fail("truncated: " + std::to_string(b.size()) + " bytes, the header needs 12");
  if (std::memcmp(b.data(), "glTF", 4) != 0) fail("header: no glTF magic");
  if (readU32(b, 4) != 2)
    fail("header: version " + std::to_string(readU32(b, 4)) + ", only 2 is supported");
  const uint32_t length = readU32(b, 8);
  if (length > b.size())
    fail("truncated: the header declares " + std::to_string(length) + " bytes, the file has " +
         std::to_string(b.size()));
  size_t at = 12;
  for (int chunk = 0; at < length; ++chunk) {
    const std::string where = "chunk " + std::to_string(chunk) + " at byte " + std::to_string(at);
    if (length - at < 8) fail(where + ": truncated chunk header");
    const uint64_t chunkLength = readU32(b, at);
    const uint32_t type = readU32(b, at + 4);
    if (chunkLength > length - at - 8)
      fail(where + ": length " + std::to_string(chunkLength) + " runs past the end of the file (" +
           std::to_string(length) + " bytes)");
    if (chunk == 0 && type != 0x4E4F534Au) fail(where + ": the first chunk must be JSON");
    if (chunk == 0 && chunkLength == 0) fail(where + ": empty JSON chunk");
    if (chunk == 1 && type != 0x004E4942u) fail(where + ": the second chunk must be BIN");
    if (chunk == 1 && chunkLength % 4 != 0)
      fail(where + ": BIN length " + std::to_string(chunkLength) + " is not a multiple of 4");
    at += 8 + size_t(chunkLength);
  }
  if (at == 12) fail("no JSON chunk");
  return length;
}

// A GLB's JSON chunk (its bounds checked by checkGlb).
std::string_view glbJson(const std::vector<unsigned char>& b) {
  return {reinterpret_cast<const char*>(b.data()) + 20, readU32(b, 12)};
}

// The length of a GLB's BIN chunk, the second one; none without one.
std::optional<size_t> glbBinLength(const std::vector<unsigned char>& b, uint32_t length) {
  const size_t bin = 20 + size_t(readU32(b, 12));
  if (size_t(length) < bin + 8) return std::nullopt;
  return readU32(b, bin);
}

// tinygltf parses extras and extensions recursively, a few stack frames per level: 100,000
// nested '[' overflowed the stack. The JSON (a .glb's first chunk, whose bounds checkGlb has
// verified) is checked before it parses.
void checkNesting(const std::vector<unsigned char>& bytes, bool binary, const std::string& name) {
  constexpr int kMaxNesting = 512;
  size_t offset = 0, length = bytes.size();
  if (binary) {
    if (bytes.size() < 20) return;
    offset = 20;
    length = std::min<size_t>(readU32(bytes, 12), bytes.size() - offset);
  }
  checkJsonNesting(std::string_view(reinterpret_cast<const char*>(bytes.data()) + offset, length),
                   kMaxNesting, name);
}

// tinygltf hands every image's encoded bytes (data URI, external file or GLB buffer view) to
// this callback: keep them; only the images the placed materials use are decoded, later.
bool keepEncodedImage(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void* user) {
  // An image in a bufferView arrives as a pointer tinygltf never checked against its
  // buffer: those bytes are not touched here but read later through checkedRange.
  if (image && image->bufferView >= 0) return true;
  if (bytes && size > 0)
    (*static_cast<std::map<int, std::vector<unsigned char>>*>(user))[index].assign(bytes,
                                                                                   bytes + size);
  return true;
}

}  // namespace

std::string lowercaseExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext;
}

ParsedGltf parseGltf(const fs::path& file, const FileAccess& access) {
  const std::string name = file.string();
  ParsedGltf parsed;
  std::vector<unsigned char>& bytes = parsed.bytes;
  if (std::string error; !readModelFile(file, bytes, error))
    throw InputError(name + ": cannot open: " + error);

  tinygltf::TinyGLTF reader;
  reader.SetImageLoader(keepEncodedImage, &parsed.encodedImages);
  std::error_code ec;
  FileGate gate{fs::absolute(file, ec).parent_path().string(), access.allowOutsidePaths, {}};
  reader.SetFsCallbacks(gate.callbacks());
  std::string err;
  bool ok = false;
  if (bytes.empty()) throw InputError(name + ": empty file");
  try {
    if (lowercaseExtension(file) == ".glb") {
      const uint32_t length = checkGlb(bytes, name);
      checkNesting(bytes, true, name);
      checkGltfJson(glbJson(bytes), name, {true, glbBinLength(bytes, length)});
      ok = reader.LoadBinaryFromMemory(&parsed.model, &err, &parsed.warnings, bytes.data(), length,
                                       gate.folder);
    } else {
      checkNesting(bytes, false, name);
      checkGltfJson(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                    name, {});
      ok = reader.LoadASCIIFromString(&parsed.model, &err, &parsed.warnings,
                                      reinterpret_cast<const char*>(bytes.data()),
                                      unsigned(bytes.size()), gate.folder);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(name + ": out of memory while parsing (" + std::to_string(bytes.size()) +
                     " bytes)");
  } catch (const std::exception& e) {
    // tinygltf's own checks miss a few of its reads (std::out_of_range, length_error)
    throw InputError(name + ": cannot parse: " + e.what());
  }
  // tinygltf only warns for images
  if (!gate.failure.empty()) throw InputError(name + ": " + gate.failure);
  if (!ok) {
    std::string first = err.substr(0, err.find('\n'));
    if (first.empty()) first = "cannot parse";
    throw InputError(name + ": " + first);
  }
  return parsed;
}

void checkExtensions(const Context& c) {
  const tinygltf::Model& model = c.model;
  for (size_t i = 0; i < model.extensionsRequired.size(); ++i)
    if (!kSupported.count(model.extensionsRequired[i]))
      c.fail(idx("extensionsRequired", i),
             "required extension " + model.extensionsRequired[i] + " is not supported");
  for (const std::string& e : model.extensionsUsed)
    if (!kSupported.count(e)) c.warn("extension " + e + " is not supported; ignored");
  size_t ignored = 0;
  for (const auto& gm : model.materials)
    ignored += (gm.normalTexture.index >= 0) + (gm.occlusionTexture.index >= 0) +
               (gm.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0);
  if (ignored > 0)
    c.warn(std::to_string(ignored) + " normal, occlusion or metallic-roughness texture" +
           (ignored == 1 ? "" : "s") + " ignored (base colour and emissive textures are used)");
}

}  // namespace rt::gltf
