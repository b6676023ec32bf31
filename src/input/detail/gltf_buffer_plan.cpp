#include "gltf_buffer_plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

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

// The top-level members whose values planning reads or rewrites.
constexpr const char* kPlannedKeys[] = {"buffers", "bufferViews", "images"};

// Skips whitespace from `at`.
size_t skipSpace(std::string_view t, size_t at) {
  while (at < t.size() && (t[at] == ' ' || t[at] == '\t' || t[at] == '\n' || t[at] == '\r')) ++at;
  return at;
}

// The end of the string starting at `at` (its opening quote), or npos.
size_t stringEnd(std::string_view t, size_t at) {
  for (size_t i = at + 1; i < t.size(); ++i) {
    if (t[i] == '\\')
      ++i;
    else if (t[i] == '"')
      return i + 1;
  }
  return std::string_view::npos;
}

// The end of the value starting at `at`: a string, a bracketed array or object (strings inside
// skipped), or a bare literal; npos where the text ends first.
size_t valueEnd(std::string_view t, size_t at) {
  if (at >= t.size()) return std::string_view::npos;
  if (t[at] == '"') return stringEnd(t, at);
  if (t[at] == '{' || t[at] == '[') {
    size_t depth = 0;
    for (size_t i = at; i < t.size(); ++i) {
      const char ch = t[i];
      if (ch == '"') {
        i = stringEnd(t, i);
        if (i == std::string_view::npos) return i;
        --i;
      } else if (ch == '{' || ch == '[') {
        ++depth;
      } else if ((ch == '}' || ch == ']') && --depth == 0) {
        return i + 1;
      }
    }
    return std::string_view::npos;
  }
  size_t i = at;
  while (i < t.size() && t[i] != ',' && t[i] != '}' && t[i] != ']' && t[i] != ' ' && t[i] != '\t' &&
         t[i] != '\n' && t[i] != '\r')
    ++i;
  return i;
}

// Where the planned members' values lie in `text`, a JSON object: [begin, end) by key. None when
// the top level is not a plain object this scan can follow (a key with an escape, a planned key
// twice, text after the object): the whole document is then parsed instead.
std::optional<std::map<std::string, std::pair<size_t, size_t>>> plannedValues(
    std::string_view text) {
  std::map<std::string, std::pair<size_t, size_t>> found;
  size_t at = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  at = skipSpace(text, at);
  if (at >= text.size() || text[at] != '{') return std::nullopt;
  at = skipSpace(text, at + 1);
  if (at < text.size() && text[at] == '}')
    return skipSpace(text, at + 1) == text.size() ? std::optional(found) : std::nullopt;
  while (true) {
    if (at >= text.size() || text[at] != '"') return std::nullopt;
    const size_t keyEnd = stringEnd(text, at);
    if (keyEnd == std::string_view::npos) return std::nullopt;
    const std::string_view key = text.substr(at + 1, keyEnd - at - 2);
    if (key.find('\\') != std::string_view::npos) return std::nullopt;
    at = skipSpace(text, keyEnd);
    if (at >= text.size() || text[at] != ':') return std::nullopt;
    const size_t begin = skipSpace(text, at + 1), end = valueEnd(text, begin);
    if (end == std::string_view::npos || end == begin) return std::nullopt;
    for (const char* planned : kPlannedKeys)
      if (key == planned && !found.emplace(planned, std::pair{begin, end}).second)
        return std::nullopt;
    at = skipSpace(text, end);
    if (at < text.size() && text[at] == ',') {
      at = skipSpace(text, at + 1);
      continue;
    }
    if (at < text.size() && text[at] == '}' && skipSpace(text, at + 1) == text.size()) break;
    return std::nullopt;
  }
  return found;
}

// The plan for `doc` (the whole document, or only its planned members), which it rewrites.
BufferPlan planDocument(json& doc, bool binary) {
  BufferPlan plan;
  const auto buffers = doc.find("buffers");
  if (buffers == doc.end() || !buffers->is_array()) return plan;
  plan.buffers = buffers->size();
  for (size_t i = 0; i < plan.buffers; ++i) {
    BufferPlan::Own own;
    if (!planOwn((*buffers)[i], i, binary, own)) continue;
    plan.own.push_back(std::move(own));
    (*buffers)[i] = placeholderBuffer();
  }
  if (!plan.own.empty()) redirectImages(doc, plan);
  return plan;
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

// A 64,000-node file's JSON is 3.5 MB: parsing all of it into a document and writing it out
// again cost a fifth of its load. Only the three planned members are parsed, rewritten and put
// back in place of their text; a top level the scan cannot follow takes the whole-document way.
BufferPlan planBuffers(std::string_view text, bool binary) {
  if (const auto values = plannedValues(text)) {
    json members = json::object();
    for (const auto& [key, range] : *values) {
      members[key] = json::parse(text.begin() + long(range.first),
                                 text.begin() + long(range.second), nullptr, false);
      if (members[key].is_discarded()) return {};
    }
    BufferPlan plan = planDocument(members, binary);
    if (plan.own.empty()) return plan;
    // The members back in the text, last first so that earlier ranges stay where they are.
    std::string out(text);
    std::vector<std::pair<std::pair<size_t, size_t>, std::string>> edits;
    for (const auto& [key, range] : *values) edits.push_back({range, members[key].dump()});
    std::sort(edits.begin(), edits.end(), [](const auto& a, const auto& b) { return a > b; });
    for (const auto& [range, replacement] : edits)
      out.replace(range.first, range.second - range.first, replacement);
    plan.json = std::move(out);
    return plan;
  }
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return {};
  BufferPlan plan = planDocument(doc, binary);
  if (!plan.own.empty()) plan.json = doc.dump();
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
