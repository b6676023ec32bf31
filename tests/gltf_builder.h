// Small glTF files built in tests: one buffer as a data URI, its views and accessors, and the
// document around them.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_loader.h"
#include "input_error.h"

namespace rt::test {

using Json = nlohmann::json;

inline std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                       uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += table[(v >> (6 * k)) & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

inline constexpr int kByte = 5120, kUByte = 5121, kUShort = 5123, kUInt = 5125, kFloat = 5126;

// One buffer (a data URI), its views and accessors, and a document around them.
struct Builder {
  std::string bytes;
  std::pair<std::string, std::string> replace;  // applied to the text once, if set
  Json doc = {{"asset", {{"version", "2.0"}}},
              {"bufferViews", Json::array()},
              {"accessors", Json::array()}};

  template <class T>
  int view(const std::vector<T>& data, size_t stride = 0) {
    while (bytes.size() % 4) bytes += '\0';
    Json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", data.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    bytes.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
    doc["bufferViews"].push_back(v);
    return int(doc["bufferViews"].size()) - 1;
  }
  int accessor(int view, int componentType, const char* type, size_t count, bool normalized = false,
               size_t offset = 0) {
    Json a = {{"componentType", componentType}, {"type", type}, {"count", count}};
    if (view >= 0) a["bufferView"] = view;
    if (normalized) a["normalized"] = true;
    if (offset) a["byteOffset"] = offset;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size()) - 1;
  }
  int positions(const std::vector<float>& xyz) {
    return accessor(view(xyz), kFloat, "VEC3", xyz.size() / 3);
  }
  // One mesh of one primitive, placed by one node (with `node` merged in) in scene 0.
  void single(Json primitive, Json node = Json::object()) {
    doc["meshes"] = Json::array({{{"primitives", Json::array({primitive})}}});
    node["mesh"] = 0;
    doc["nodes"] = Json::array({node});
    doc["scenes"] = Json::array({{{"nodes", {0}}}});
    doc["scene"] = 0;
  }
  std::filesystem::path write(const std::string& name) {
    doc["buffers"] =
        Json::array({{{"byteLength", bytes.size()},
                      {"uri", "data:application/octet-stream;base64," + base64(bytes)}}});
    const std::filesystem::path file =
        std::filesystem::temp_directory_path() /
        ("rt_gltf_" + std::to_string(::getpid()) + "_" + name + ".gltf");
    std::string text = doc.dump(1);
    if (!replace.first.empty())
      text.replace(text.find(replace.first), replace.first.size(), replace.second);
    std::ofstream(file) << text;
    return file;
  }
};

// Two scenes of one file: scene 0 (the default) holds one triangle and cameras "front" (on +z)
// and "side" (on +x), scene 1 two triangles and "side" alone. Each camera looks at the origin.
inline Builder twoScenesTwoCameras() {
  Builder b;
  const int one = b.positions({-1, -1, 0, 1, -1, 0, 0, 1, 0});
  const int two = b.positions({-1, -1, 0, 1, -1, 0, 0, 1, 0, -1, 1, 0.1f, 1, 1, 0.1f, 0, -1, 0.1f});
  b.doc["meshes"] = Json::array({{{"primitives", {{{"attributes", {{"POSITION", one}}}}}}},
                                 {{"primitives", {{{"attributes", {{"POSITION", two}}}}}}}});
  const Json perspective = {{"type", "perspective"},
                            {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}};
  Json front = perspective, side = perspective;
  front["name"] = "front";
  side["name"] = "side";
  b.doc["cameras"] = Json::array({front, side});
  const double s = 0.70710678118654752;  // a quarter turn about +y: the camera's −z looks along −x
  b.doc["nodes"] =
      Json::array({{{"mesh", 0}},
                   {{"mesh", 1}},
                   {{"camera", 0}, {"translation", {0, 0, 5}}},
                   {{"camera", 1}, {"translation", {5, 0, 0}}, {"rotation", {0, s, 0, s}}}});
  b.doc["scenes"] = Json::array({{{"nodes", {0, 2, 3}}}, {{"nodes", {1, 3}}}});
  b.doc["scene"] = 0;
  return b;
}

inline Scene load(Builder& b, const std::string& name,
                  std::vector<std::string>* warningsOut = nullptr,
                  const GltfLoadOptions& options = {}) {
  std::vector<std::string> warnings;
  const std::filesystem::path file = b.write(name);
  struct Remove {
    std::filesystem::path f;
    ~Remove() { std::filesystem::remove(f); }
  } remove{file};
  Scene s = loadGltf(file, warnings, options);
  if (warningsOut) *warningsOut = warnings;
  return s;
}

inline std::string loadError(Builder& b, const std::string& name,
                             const GltfLoadOptions& options = {}) {
  try {
    load(b, name, nullptr, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace rt::test
