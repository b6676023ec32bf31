#include "gltf_buffer_plan.h"

#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "model_files.h"

namespace rt::gltf {
namespace {

using nlohmann::json;

// One byte, decoded by tinygltf (a buffer must hold at least one).
json placeholderBuffer() {
  return {{"byteLength", 1}, {"uri", "data:application/octet-stream;base64,AA=="}};
}

// The integer `v` holds, if it holds one in [0, limit).
bool indexIn(const json& v, size_t limit, size_t& out) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) return false;
  if (v.is_number_integer() && v.get<int64_t>() < 0) return false;
  out = v.get<uint64_t>() < limit ? size_t(v.get<uint64_t>()) : limit;
  return out < limit;
}

// Whether buffer `b` is one rt reads, and which: the BIN chunk or a file. Left to tinygltf: data
// URIs, and whatever it refuses (a missing or malformed byteLength or uri).
bool planOwn(const json& b, size_t index, bool binary, BufferPlan::Own& own) {
  if (!b.is_object()) return false;
  const auto length = b.find("byteLength");
  if (length == b.end() || !length->is_number()) return false;
  const double n = length->get<double>();
  // checkGltfJson refuses the rest
  if (!(n >= 1 && n <= double(kMaxModelFileBytes)) || std::floor(n) != n) return false;
  const auto uri = b.find("uri");
  if (uri == b.end()) {
    if (!binary) return false;
    own = {index, size_t(n), true, {}};
    return true;
  }
  if (!uri->is_string() || tinygltf::IsDataURI(uri->get<std::string>())) return false;
  own = {index, size_t(n), false, percentDecoded(uri->get<std::string>())};
  return true;
}

// Points the images stored in views of the own buffers at a placeholder view of a placeholder
// buffer appended to the lists.
void redirectImages(json& doc, BufferPlan& plan) {
  const auto views = doc.find("bufferViews");
  const auto images = doc.find("images");
  if (views == doc.end() || !views->is_array() || images == doc.end() || !images->is_array())
    return;
  std::set<size_t> own;
  for (const BufferPlan::Own& o : plan.own) own.insert(o.buffer);
  const size_t placeholder = views->size();
  for (size_t i = 0; i < images->size(); ++i) {
    json& image = (*images)[i];
    size_t view = 0, buffer = 0;
    if (!image.is_object() || !image.contains("bufferView") ||
        !indexIn(image["bufferView"], views->size(), view))
      continue;
    const json& v = (*views)[view];
    if (!v.is_object() || !v.contains("buffer") || !indexIn(v["buffer"], plan.buffers, buffer) ||
        !own.count(buffer))
      continue;
    plan.images.emplace_back(i, int(view));
    image["bufferView"] = placeholder;
  }
  if (plan.images.empty()) return;
  doc["buffers"].push_back(placeholderBuffer());
  views->push_back({{"buffer", plan.buffers}, {"byteLength", 1}});
  plan.placeholderView = true;
}

int hexDigit(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  return -1;
}

}  // namespace

std::string percentDecoded(std::string_view uri) {
  std::string out;
  out.reserve(uri.size());
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size()) {
      const int hi = hexDigit(uri[i + 1]), lo = hexDigit(uri[i + 2]);
      if (hi >= 0 && lo >= 0) {
        out += char(hi * 16 + lo);
        i += 2;
        continue;
      }
    }
    out += uri[i];
  }
  return out;
}

BufferPlan planBuffers(std::string_view text, bool binary) {
  BufferPlan plan;
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return plan;
  const auto buffers = doc.find("buffers");
  if (buffers == doc.end() || !buffers->is_array()) return plan;
  plan.buffers = buffers->size();
  for (size_t i = 0; i < plan.buffers; ++i) {
    BufferPlan::Own own;
    if (!planOwn((*buffers)[i], i, binary, own)) continue;
    plan.own.push_back(std::move(own));
    (*buffers)[i] = placeholderBuffer();
  }
  if (plan.own.empty()) return plan;
  redirectImages(doc, plan);
  plan.json = doc.dump();
  return plan;
}

void undoPlaceholders(tinygltf::Model& model, const BufferPlan& plan) {
  if (plan.placeholderView && model.buffers.size() == plan.buffers + 1 &&
      !model.bufferViews.empty()) {
    model.buffers.pop_back();
    model.bufferViews.pop_back();
  }
  for (const auto& [image, view] : plan.images)
    if (image < model.images.size()) model.images[image].bufferView = view;
}

}  // namespace rt::gltf
