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
#include "model_files.h"

#include <nlohmann/json.hpp>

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

// How many buffers the glTF's JSON lists (the last "buffers" member of the top object), counted
// by a SAX pass that builds nothing: it tells the file gate a buffer's read from an image's.
struct BufferCounter : nlohmann::json_sax<nlohmann::json> {
  int depth = 0;
  bool atBuffersKey = false, inBuffers = false;
  size_t count = 0;
  bool element() {
    if (inBuffers && depth == 2) ++count;
    return true;
  }
  bool null() override { return element(); }
  bool boolean(bool) override { return element(); }
  bool number_integer(number_integer_t) override { return element(); }
  bool number_unsigned(number_unsigned_t) override { return element(); }
  bool number_float(number_float_t, const string_t&) override { return element(); }
  bool string(string_t&) override { return element(); }
  bool binary(binary_t&) override { return element(); }
  bool start_object(std::size_t) override { return element() && ++depth > 0; }
  bool end_object() override { return --depth, true; }
  bool key(string_t& k) override {
    atBuffersKey = depth == 1 && k == "buffers";
    return true;
  }
  bool start_array(std::size_t) override {
    element();
    if (++depth == 2 && atBuffersKey) inBuffers = true, count = 0;
    return true;
  }
  bool end_array() override {
    if (depth-- == 2) inBuffers = false;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }
};

// A URI with a scheme (RFC 3986: a letter, then letters, digits, '+', '-' or '.', then ':'):
// file:, http: and the like name files elsewhere, which rt does not fetch.
bool hasUriScheme(const std::string& uri) {
  const size_t colon = uri.find(':');
  if (colon == std::string::npos || colon == 0 || !std::isalpha(static_cast<unsigned char>(uri[0])))
    return false;
  return std::all_of(uri.begin(), uri.begin() + std::ptrdiff_t(colon), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '+' || ch == '-' || ch == '.';
  });
}

// tinygltf's file access for external buffers and images: regular files in the model's folder
// (unless allowed), opened once beneath it and read through the scene's SceneFiles (model_files.h);
// ~ and $VARIABLES are not expanded, and the current directory is not searched. An absolute URI
// is read only with outside paths allowed; a URI with a scheme (file:, http:) never. An image's
// bytes are shared with every other image naming the same file. The first refusal is kept for the
// error message, with the glTF path of the uri.
struct FileGate {
  std::string folder;  // absolute; tinygltf joins it with each URI
  SceneFiles& files;
  const tinygltf::Model& model;  // as tinygltf fills it: where it is tells buffers from images
  std::string_view json;         // the glTF's JSON, for BufferCounter
  std::map<int, FileBytes>* images = nullptr;
  std::string failure;
  std::optional<size_t> bufferCount;
  FileBytes lastImage;  // the bytes of the image read last, for keepEncodedImage

  // The URI as the file wrote it (after tinygltf's percent-decoding).
  std::string uri(const std::string& path) const {
    return path.rfind(folder + "/", 0) == 0 ? path.substr(folder.size() + 1) : path;
  }
  // Whether this read is for buffers[model.buffers.size()] (or else for an image).
  bool readingBuffer() {
    if (!bufferCount) {
      BufferCounter counter;
      nlohmann::json::sax_parse(json, &counter);
      bufferCount = counter.count;
    }
    return model.buffers.size() < *bufferCount;
  }
  std::string place(bool buffer) const {
    return buffer ? idx("buffers", model.buffers.size()) + ".uri"
                  : idx("images", model.images.size()) + ".uri";
  }
  bool refuse(bool buffer, const std::string& name, const std::string& reason, std::string* err) {
    const std::string message = place(buffer) + " \"" + printable(name) + "\": " + reason;
    if (failure.empty()) failure = message;
    if (err) *err += message + "\n";
    return false;
  }
  bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path) {
    const bool buffer = readingBuffer();
    const std::string name = uri(path);
    const std::string allow = " (rt render --allow-outside-paths permits it)";
    if (hasUriScheme(name))
      return refuse(buffer, name, "an external URI; rt reads only files in the model's folder",
                    err);
    if (name.find('\0') != std::string::npos)
      return refuse(buffer, name, "holds a NUL byte (%00)", err);
    if (!name.empty() && name.front() == '/' && !files.allowOutside())
      return refuse(buffer, name, "an absolute path" + allow, err);
    std::string reason;
    ReadFailure failed = ReadFailure::None;
    if (buffer) {
      // tinygltf keeps each buffer's bytes as its own: read into them, not shared.
      if (files.readInto(folder, name, *out, failed, reason) && !out->empty()) return true;
    } else if (const ReadResult r = files.read(folder, name); r.bytes) {
      // tinygltf's own copy lives until keepEncodedImage has kept the shared one.
      lastImage = r.bytes;
      out->assign(r.bytes->begin(), r.bytes->end());
      if (!out->empty()) return true;
    } else {
      failed = r.failure, reason = r.reason;
    }
    if (failed == ReadFailure::Outside)
      return refuse(buffer, name, "outside the model's folder " + printable(folder) + allow, err);
    if (failed == ReadFailure::None)
      return refuse(buffer, name, "empty file " + printable(path), err);
    return refuse(buffer, name, "cannot read " + printable(path) + ": " + reason, err);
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
      return static_cast<FileGate*>(user)->read(out, err, path);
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

// The JSON of a .gltf, or of a .glb its first chunk (within the bytes present).
std::string_view jsonChunk(const std::vector<unsigned char>& bytes, bool binary) {
  const auto* text = reinterpret_cast<const char*>(bytes.data());
  if (!binary) return {text, bytes.size()};
  if (bytes.size() < 20) return {};
  return {text + 20, std::min<size_t>(readU32(bytes, 12), bytes.size() - 20)};
}

// tinygltf hands every image's encoded bytes (data URI, external file or GLB buffer view) to
// this callback: keep them; only the images the placed materials use are decoded, later. An
// external file's are the bytes FileGate shares with every image naming the file.
bool keepEncodedImage(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void* user) {
  auto& gate = *static_cast<FileGate*>(user);
  FileBytes file = std::move(gate.lastImage);
  // An image in a bufferView arrives as a pointer tinygltf never checked against its
  // buffer: those bytes are not touched here but read later through checkedRange.
  if (image && image->bufferView >= 0) return true;
  if (!bytes || size <= 0) return true;
  if (file && file->size() == size_t(size))
    (*gate.images)[index] = std::move(file);
  else
    (*gate.images)[index] = std::make_shared<const std::vector<unsigned char>>(bytes, bytes + size);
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
  FileAccess files = access;
  readLoadedFile(file, files, bytes);

  tinygltf::TinyGLTF reader;
  std::error_code ec;
  FileGate gate{fs::absolute(file, ec).parent_path().string(), *files.scene, parsed.model,
                jsonChunk(bytes, lowercaseExtension(file) == ".glb"), &parsed.encodedImages};
  reader.SetImageLoader(keepEncodedImage, &gate);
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
