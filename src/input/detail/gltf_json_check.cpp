// One pass over the glTF JSON (nlohmann's SAX parser, no document built) that keeps the glTF path
// of each value and checks the numbers tinygltf reads through unsigned or int conversions.
#include "gltf_json_check.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>

#include "input_error.h"
#include "model_files.h"

namespace rt::gltf {
namespace {

using SaxJson = nlohmann::json;

// A number as a message shows it: an integer in int64's range as one (2^63 and beyond would not
// convert), anything else as a double.
std::string checkedNumberText(double v, bool integral) {
  return integral && v > -0x1p63 && v < 0x1p63 ? std::to_string(int64_t(v)) : std::to_string(v);
}

// Where a number sits, and the least value the spec allows there; none: not checked.
std::optional<double> minimumAt(const std::vector<std::string>& p) {
  const size_t n = p.size();
  if (n < 3) return std::nullopt;
  const std::string& top = p[0];
  const std::string& key = p[n - 1];
  if (top == "buffers" && n == 3 && key == "byteLength") return 1;
  if (top == "bufferViews" && n == 3) {
    if (key == "byteOffset" || key == "byteStride") return 0;
    if (key == "byteLength") return 1;
  }
  if (top == "accessors") {
    if (n == 3 && key == "byteOffset") return 0;
    if (n == 3 && key == "count") return 1;
    if (n == 4 && p[2] == "sparse" && key == "count") return 1;
    if (n == 5 && p[2] == "sparse" && (p[3] == "indices" || p[3] == "values") &&
        key == "byteOffset")
      return 0;
  }
  return std::nullopt;
}

// Keys whose values tinygltf reads into an int (indices, enums, small counts): a larger value
// would wrap, and bufferView 2^40 would become bufferView 0.
const std::set<std::string, std::less<>> kIntKeys = {"buffer",
                                                     "bufferView",
                                                     "camera",
                                                     "children",
                                                     "componentType",
                                                     "count",
                                                     "height",
                                                     "index",
                                                     "indices",
                                                     "input",
                                                     "inverseBindMatrices",
                                                     "joints",
                                                     "magFilter",
                                                     "material",
                                                     "mesh",
                                                     "minFilter",
                                                     "mode",
                                                     "node",
                                                     "nodes",
                                                     "output",
                                                     "sampler",
                                                     "scene",
                                                     "skeleton",
                                                     "skin",
                                                     "source",
                                                     "target",
                                                     "texCoord",
                                                     "width",
                                                     "wrapR",
                                                     "wrapS",
                                                     "wrapT"};

// Whether the number at p is one tinygltf reads as an int: a value of an int key (or an element of
// its array), or a primitive's attribute, outside extras and extensions; accessors[i].count is
// read as size_t.
bool readAsInt(const std::vector<std::string>& p, const std::vector<bool>& isIndex) {
  std::vector<std::string> keys;  // the object keys along p
  for (size_t i = 0; i < p.size(); ++i) {
    if (isIndex[i]) continue;
    if (p[i] == "extras" || p[i] == "extensions") return false;
    keys.push_back(p[i]);
  }
  if (keys.empty()) return false;
  if (keys.size() >= 2 && keys[keys.size() - 2] == "attributes") return true;
  if (p.size() == 3 && p[0] == "accessors" && p[2] == "count") return false;
  return kIntKeys.count(keys.back()) > 0;
}

class GltfJsonChecker : public nlohmann::json_sax<SaxJson> {
 public:
  GltfJsonChecker(const std::string& name, const GltfJsonSource& source)
      : name_(name), source_(source) {}

  bool null() override { return scalar(); }
  bool boolean(bool) override { return scalar(); }
  bool number_integer(number_integer_t v) override { return number(double(v), v < 0, true); }
  bool number_unsigned(number_unsigned_t v) override { return number(double(v), false, true); }
  bool number_float(number_float_t v, const string_t&) override {
    return number(v, v < 0, std::floor(v) == v);
  }
  bool string(string_t& s) override {
    const std::vector<std::string> p = path();
    // tinygltf's data URIs are "data:<type>;base64,<data>"
    if (p.size() == 3 && p[0] == "images" && p[2] == "uri" && s.rfind("data:", 0) == 0 &&
        s.find(";base64,") + 8 == s.size())
      fail(p, "a data URI without data");
    if (p.size() == 3 && p[0] == "buffers" && p[2] == "uri") buffer_.hasUri = true;
    return scalar();
  }
  bool binary(binary_t&) override { return scalar(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override {
    std::vector<std::string> p = path();
    p.pop_back();  // the object's own path, without its last key
    if (p.size() == 2 && p[0] == "buffers") checkBuffer(p);
    return close();
  }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string& token,
                   const nlohmann::detail::exception& e) override {
    if (e.id == 406) fail(path(), "number " + token + " overflows a double");
    return false;  // syntax errors: tinygltf reports them
  }

 private:
  struct Frame {
    bool array = false;
    size_t index = 0;
    std::string key;
  };
  // The buffer being read: whether it names a uri, its byteLength.
  struct Buffer {
    bool hasUri = false;
    std::optional<double> byteLength;
  };

  const std::string& name_;
  const GltfJsonSource& source_;
  std::vector<Frame> frames_;
  Buffer buffer_;

  [[noreturn]] void fail(const std::vector<std::string>& p, const std::string& reason) const {
    std::string where;
    for (size_t i = 0; i < p.size(); ++i) {
      const bool index = i < frames_.size() && frames_[i].array;
      where += index ? "[" + p[i] + "]" : (i == 0 ? "" : ".") + p[i];
    }
    throw InputError(name_ + ": " + (where.empty() ? std::string("(top level)") : where) + ": " +
                     reason);
  }

  // The tokens from the root to the value now being read (frame i's token names the value
  // inside it).
  std::vector<std::string> path() const {
    std::vector<std::string> p;
    p.reserve(frames_.size());
    for (const Frame& f : frames_) p.push_back(f.array ? std::to_string(f.index) : f.key);
    return p;
  }

  bool scalar() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool open(bool array) {
    const std::vector<std::string> p = path();
    if (p.size() == 2 && p[0] == "buffers") buffer_ = {};
    frames_.push_back({array, 0, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return scalar();
  }

  bool number(double v, bool negative, bool integral) {
    const std::vector<std::string> p = path();
    if (const std::optional<double> least = minimumAt(p)) {
      const std::string shown = checkedNumberText(v, integral);
      if (negative || !integral || v < *least)
        fail(p, shown + " must be an integer of at least " + std::to_string(int(*least)));
      if (p[0] == "buffers") {
        if (v > double(kMaxModelFileBytes))
          fail(p, shown + " bytes: more than the largest file rt reads (" +
                      std::to_string(kMaxModelFileBytes) + " bytes)");
        buffer_.byteLength = v;
      }
    }
    if (std::abs(v) > 2147483647.0 && readAsInt(p, indexTokens()))
      fail(p, checkedNumberText(v, integral) + " does not fit the 32-bit integer it is read as");
    return scalar();
  }

  std::vector<bool> indexTokens() const {
    std::vector<bool> index;
    for (const Frame& f : frames_) index.push_back(f.array);
    return index;
  }

  // In a GLB, a buffer without a uri is the BIN chunk, which must hold its byteLength.
  void checkBuffer(const std::vector<std::string>& p) const {
    if (!source_.binary || buffer_.hasUri || !buffer_.byteLength) return;
    std::vector<std::string> at = p;
    at.push_back("byteLength");
    if (!source_.binChunk)
      fail(at, "a buffer without a uri, and the GLB has no BIN chunk to hold it");
    if (*buffer_.byteLength > double(*source_.binChunk))
      fail(at, std::to_string(int64_t(*buffer_.byteLength)) +
                   " bytes: more than the GLB's BIN chunk holds (" +
                   std::to_string(*source_.binChunk) + " bytes)");
  }
};

}  // namespace

void checkGltfJson(std::string_view json, const std::string& name, const GltfJsonSource& source) {
  GltfJsonChecker checker(name, source);
  SaxJson::sax_parse(json.begin(), json.end(), &checker);
}

}  // namespace rt::gltf
