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

#include "gltf_buffer_plan.h"
#include "gltf_json_check.h"
#include "input_error.h"
#include "json_reader.h"
#include "model_files.h"

namespace rt::gltf {
namespace {

namespace fs = std::filesystem;

// Extensions whose meaning we implement, or which only touch what this slice ignores.
const std::set<std::string> kSupported = {
    "KHR_lights_punctual",     "KHR_materials_emissive_strength",
    "KHR_materials_ior",       "KHR_materials_transmission",
    "KHR_materials_unlit",     "KHR_materials_volume",
    "KHR_mesh_quantization",   "KHR_texture_transform",
    "EXT_mesh_gpu_instancing", "EXT_texture_webp",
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

// The file a uri names, beneath the model's folder `folder` (unless outside paths are allowed):
// ~ and $VARIABLES are not expanded, and the current directory is not searched. An absolute uri
// is read only with outside paths allowed; a uri with a scheme (file:, http:) never. The bytes
// are shared with every other reference to the file. Null on refusal, with `message` saying why,
// prefixed by `place` (the glTF path of the uri).
FileBytes readUriFile(SceneFiles& files, const std::string& folder, const std::string& name,
                      const std::string& place, std::string& message) {
  const std::string allow = " (rt render --allow-outside-paths permits it)";
  const std::string path = folder + "/" + name;
  auto refuse = [&](const std::string& reason) {
    message = place + " \"" + printable(name) + "\": " + reason;
    return nullptr;
  };
  if (hasUriScheme(name))
    return refuse("an external URI; rt reads only files in the model's folder");
  if (name.find('\0') != std::string::npos) return refuse("holds a NUL byte (%00)");
  if (!name.empty() && name.front() == '/' && !files.allowOutside())
    return refuse("an absolute path" + allow);
  const ReadResult r = files.read(folder, name);
  if (r.bytes && !r.bytes->empty()) return r.bytes;
  if (r.bytes) return refuse("empty file " + printable(path));
  if (r.failure == ReadFailure::Outside)
    return refuse("outside the model's folder " + printable(folder) + allow);
  return refuse("cannot read " + printable(path) + ": " + r.reason);
}

// tinygltf's file access, which only images need (buffers' files are ours: gltf_buffer_plan.h):
// readUriFile's rules. The first refusal is kept for the error message.
struct FileGate {
  std::string folder;  // absolute; tinygltf joins it with each URI
  SceneFiles& files;
  const tinygltf::Model& model;  // as tinygltf fills it: where it is tells buffers from images
  size_t buffers = 0;            // in the JSON tinygltf parses
  std::map<int, FileBytes>* images = nullptr;
  std::string failure;
  FileBytes lastImage;  // the bytes of the image read last, for keepEncodedImage

  // The URI as the file wrote it (after tinygltf's percent-decoding).
  std::string uri(const std::string& path) const {
    return path.rfind(folder + "/", 0) == 0 ? path.substr(folder.size() + 1) : path;
  }
  bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path) {
    // tinygltf parses the buffers first. None it parses names a file (the plan took those), but
    // should one, its copy is counted against the scene's budget.
    const bool buffer = model.buffers.size() < buffers;
    const std::string place = buffer ? idx("buffers", model.buffers.size()) + ".uri"
                                     : idx("images", model.images.size()) + ".uri";
    std::string message;
    FileBytes bytes = readUriFile(files, folder, uri(path), place, message);
    if (bytes && buffer && !files.charge(bytes->size(), message)) bytes = nullptr;
    if (!bytes) {
      if (failure.empty()) failure = message;
      if (err) *err += message + "\n";
      return false;
    }
    // tinygltf's own copy lives until keepEncodedImage has kept the shared one.
    if (!buffer) lastImage = bytes;
    out->assign(bytes->begin(), bytes->end());
    return true;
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

// The bytes of every buffer: the BIN chunk where the GLB's bytes (`file`, `glbLength` long) hold
// it, each external file as SceneFiles shares it, and tinygltf's decoding of each data URI, taken
// from the model (not copied).
std::vector<BufferBytes> bufferTable(tinygltf::Model& model, const BufferPlan& plan,
                                     const FileBytes& file, uint32_t glbLength,
                                     const std::string& folder, SceneFiles& files,
                                     const std::string& name) {
  std::vector<BufferBytes> table(model.buffers.size());
  for (size_t i = 0; i < model.buffers.size(); ++i) {
    auto decoded =
        std::make_shared<const std::vector<unsigned char>>(std::move(model.buffers[i].data));
    model.buffers[i].data = {};
    table[i] = {decoded->data(), decoded->size(), decoded};
  }
  for (const BufferPlan::Own& own : plan.own) {
    if (own.buffer >= table.size()) continue;
    const std::string place = idx("buffers", own.buffer);
    if (own.bin) {
      // checkGltfJson has made sure the BIN chunk holds byteLength bytes
      const size_t at = 20 + size_t(readU32(*file, 12)) + 8;
      if (!glbBinLength(*file, glbLength) || *glbBinLength(*file, glbLength) < own.byteLength)
        throw InputError(name + ": " + place + ": the BIN chunk does not hold its byteLength");
      table[own.buffer] = {file->data() + at, own.byteLength, file};
      continue;
    }
    std::string message;
    const FileBytes bytes = readUriFile(files, folder, own.uri, place + ".uri", message);
    if (!bytes) throw InputError(name + ": " + message);
    if (bytes->size() < own.byteLength)
      throw InputError(name + ": " + place + ".uri \"" + printable(own.uri) +
                       "\": the file holds " + std::to_string(bytes->size()) +
                       " bytes, fewer than the buffer's byteLength " +
                       std::to_string(own.byteLength));
    table[own.buffer] = {bytes->data(), own.byteLength, bytes};
  }
  return table;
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
  auto fileBytes = std::make_shared<std::vector<unsigned char>>();
  std::vector<unsigned char>& bytes = *fileBytes;
  parsed.bytes = fileBytes;
  FileAccess files = access;
  readLoadedFile(file, files, bytes);
  if (bytes.empty()) throw InputError(name + ": empty file");

  const bool binary = lowercaseExtension(file) == ".glb";
  std::error_code ec;
  const std::string folder = fs::absolute(file, ec).parent_path().string();
  BufferPlan plan;
  uint32_t glbLength = 0;
  if (binary) {
    glbLength = checkGlb(bytes, name);
    checkNesting(bytes, true, name);
    checkGltfJson(glbJson(bytes), name, {true, glbBinLength(bytes, glbLength)});
  } else {
    checkNesting(bytes, false, name);
    checkGltfJson(jsonChunk(bytes, false), name, {});
  }
  try {
    plan = planBuffers(jsonChunk(bytes, binary), binary);
  } catch (const std::bad_alloc&) {
    throw InputError(name + ": out of memory while parsing (" + std::to_string(bytes.size()) +
                     " bytes)");
  }
  FileGate gate{folder, *files.scene, parsed.model, plan.buffers + plan.placeholderView,
                &parsed.encodedImages};
  tinygltf::TinyGLTF reader;
  reader.SetImageLoader(keepEncodedImage, &gate);
  reader.SetFsCallbacks(gate.callbacks());
  std::string err;
  bool ok = false;
  try {
    if (!plan.json.empty())
      ok = reader.LoadASCIIFromString(&parsed.model, &err, &parsed.warnings, plan.json.data(),
                                      unsigned(plan.json.size()), folder);
    else if (binary)
      ok = reader.LoadBinaryFromMemory(&parsed.model, &err, &parsed.warnings, bytes.data(),
                                       glbLength, folder);
    else
      ok = reader.LoadASCIIFromString(&parsed.model, &err, &parsed.warnings,
                                      reinterpret_cast<const char*>(bytes.data()),
                                      unsigned(bytes.size()), folder);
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
  plan.json = std::string();  // tinygltf has it all
  undoPlaceholders(parsed.model, plan);
  parsed.buffers = bufferTable(parsed.model, plan, fileBytes, binary ? glbLength : 0, folder,
                               *files.scene, name);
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
}

}  // namespace rt::gltf
