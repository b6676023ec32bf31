#include "json_reader.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "input_error.h"

namespace rt {
namespace {

// Scene files nest five levels deep; a hostile file of a million '[' must not cost time or memory.
constexpr size_t kMaxJsonNesting = 64;

// An object with more members than this checks its keys for duplicates in a hash set; a smaller
// one compares against its members so far.
constexpr size_t kKeysScannedLinearly = 16;

// An array of more elements than this takes the builder's buffer as it is rather than a copy of
// exactly its size.
constexpr size_t kArrayBufferTaken = 1024;

std::string describePointer(const std::string& pointer);
std::string jsonQuoted(std::string_view s);

// Builds the document from the parser's events in one pass (nlohmann's SAX interface), in time
// linear in the text. An open object or array gathers its members in a buffer of its nesting level
// (kept from one container to the next) and becomes a value when it closes, its storage allocated
// once at its final size; members join an object without ordered_json's search for their key,
// duplicates being found here. The levels say where the parser is, so that errors without a
// position (duplicate keys, number overflow) can still name the value.
class DocumentBuilder {
 public:
  DocumentBuilder(Json& root, const std::string& source) : root_(root), source_(source) {}

  bool null() { return place(Json(nullptr)); }
  bool boolean(bool value) { return place(Json(value)); }
  bool number_integer(Json::number_integer_t value) { return place(Json(value)); }
  bool number_unsigned(Json::number_unsigned_t value) { return place(Json(value)); }
  bool number_float(Json::number_float_t value, const std::string&) { return place(Json(value)); }
  bool string(std::string& value) { return place(Json(std::move(value))); }
  bool binary(Json::binary_t& value) { return place(Json(std::move(value))); }
  bool start_object(size_t) { return open(true); }
  bool start_array(size_t) { return open(false); }
  bool end_object();
  bool end_array();
  bool key(std::string& key);

  // Syntax errors and number overflow end the parse as nlohmann's own exceptions.
  template <class Exception>
  bool parse_error(size_t, const std::string&, const Exception& error) {
    throw error;
  }

  // The JSON pointer of the value being parsed.
  std::string pointer() const;

 private:
  struct Level {
    bool isObject = false;
    bool hasKey = false;  // objects: `key` was read and its value is being parsed
    std::string key;
    std::vector<std::pair<std::string, Json>> members;  // objects
    std::vector<Json> elements;                         // arrays
    std::unordered_set<std::string> keys;               // objects past kKeysScannedLinearly members
  };

  bool open(bool isObject);
  bool place(Json&& value);  // a finished value joins the open container, or becomes the root
  bool seenBefore(Level& level) const;

  Json& root_;
  const std::string& source_;
  std::vector<Level> levels_;  // levels_[0, depth_) are open
  size_t depth_ = 0;
};

bool DocumentBuilder::open(bool isObject) {
  if (depth_ >= kMaxJsonNesting)
    throw InputError(source_ + ": nesting deeper than " + std::to_string(kMaxJsonNesting) +
                     " levels");
  if (depth_ == levels_.size()) levels_.emplace_back();
  Level& level = levels_[depth_++];
  level.isObject = isObject;
  level.hasKey = false;
  return true;
}

bool DocumentBuilder::place(Json&& value) {
  if (depth_ == 0) {
    root_ = std::move(value);
    return true;
  }
  Level& level = levels_[depth_ - 1];
  if (level.isObject) {
    level.members.emplace_back(std::move(level.key), std::move(value));
    level.hasKey = false;  // between members: errors belong to the object, not the last key
  } else {
    level.elements.push_back(std::move(value));
  }
  return true;
}

bool DocumentBuilder::end_object() {
  Level& level = levels_[--depth_];
  Json object(Json::value_t::object);
  auto& members = static_cast<Json::object_t::Container&>(object.get_ref<Json::object_t&>());
  members.reserve(level.members.size());
  for (auto& [key, value] : level.members) members.emplace_back(std::move(key), std::move(value));
  level.members.clear();
  if (!level.keys.empty()) level.keys.clear();
  return place(std::move(object));
}

bool DocumentBuilder::end_array() {
  Level& level = levels_[--depth_];
  Json array(Json::value_t::array);
  auto& elements = array.get_ref<Json::array_t&>();
  if (level.elements.size() > kArrayBufferTaken) {
    elements = std::move(level.elements);
  } else {
    elements.reserve(level.elements.size());
    for (Json& element : level.elements) elements.push_back(std::move(element));
  }
  level.elements.clear();
  return place(std::move(array));
}

// Whether the object's key just read repeats the key of one of its members.
bool DocumentBuilder::seenBefore(Level& level) const {
  const auto& members = level.members;
  if (members.size() < kKeysScannedLinearly) {
    for (const auto& member : members)
      if (member.first == level.key) return true;
    return false;
  }
  if (level.keys.empty())
    for (const auto& member : members) level.keys.insert(member.first);
  return !level.keys.insert(level.key).second;
}

bool DocumentBuilder::key(std::string& key) {
  Level& level = levels_[depth_ - 1];
  level.key = std::move(key);
  level.hasKey = true;
  if (seenBefore(level))
    throw InputError(source_ + ": " + describePointer(pointer()) + ": duplicate key " +
                     jsonQuoted(level.key));
  return true;
}

std::string DocumentBuilder::pointer() const {
  std::string result;
  for (size_t i = 0; i < depth_; ++i) {
    const Level& level = levels_[i];
    if (level.isObject) {
      if (!level.hasKey) break;
      result = appendPointer(result, level.key);
    } else {
      result = appendPointer(result, std::to_string(level.elements.size()));
    }
  }
  return result;
}

// Reads well-formed JSON text several times faster than nlohmann's lexer, feeding the builder
// the events nlohmann's parser gives for the same text (values parsed alike: an integer as
// int64 when negative and uint64 otherwise, a double when out of their range or written with a
// fraction or exponent, every conversion correctly rounded). It gives up, returning false, at
// anything it does not take exactly as nlohmann does (a syntax error, a number beyond double, a
// UTF-16 surrogate escape, a byte-order mark): nlohmann's parser then reads the text again and
// reports what is wrong with its own positions and messages. The builder's own errors (duplicate
// keys, nesting) come at the same event, so with the same message, from either reader.
class FastJsonReader {
 public:
  FastJsonReader(std::string_view text, DocumentBuilder& builder)
      : p_(text.data()), end_(text.data() + text.size()), builder_(builder) {}

  bool read() {
    skipSpace();
    if (!value()) return false;
    skipSpace();
    return p_ == end_;
  }

 private:
  void skipSpace() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  bool at(char c) const { return p_ != end_ && *p_ == c; }
  bool digit() const { return p_ != end_ && *p_ >= '0' && *p_ <= '9'; }
  bool digits() {  // one or more
    if (!digit()) return false;
    while (digit()) ++p_;
    return true;
  }

  bool value() {
    if (p_ == end_) return false;
    switch (*p_) {
      case '{': return object();
      case '[': return array();
      case '"': return string(text_) && builder_.string(text_);
      case 't': return literal("true") && builder_.boolean(true);
      case 'f': return literal("false") && builder_.boolean(false);
      case 'n': return literal("null") && builder_.null();
      default: return number();
    }
  }

  bool literal(std::string_view word) {
    if (size_t(end_ - p_) < word.size() || std::string_view(p_, word.size()) != word) return false;
    p_ += word.size();
    return true;
  }

  bool object() {
    ++p_;
    builder_.start_object(size_t(-1));
    skipSpace();
    if (at('}')) {
      ++p_;
      return builder_.end_object();
    }
    for (;;) {
      if (!at('"') || !string(text_)) return false;
      builder_.key(text_);
      skipSpace();
      if (!at(':')) return false;
      ++p_;
      skipSpace();
      if (!value()) return false;
      skipSpace();
      if (at('}')) {
        ++p_;
        return builder_.end_object();
      }
      if (!at(',')) return false;
      ++p_;
      skipSpace();
    }
  }

  bool array() {
    ++p_;
    builder_.start_array(size_t(-1));
    skipSpace();
    if (at(']')) {
      ++p_;
      return builder_.end_array();
    }
    for (;;) {
      if (!value()) return false;
      skipSpace();
      if (at(']')) {
        ++p_;
        return builder_.end_array();
      }
      if (!at(',')) return false;
      ++p_;
      skipSpace();
    }
  }

  bool number() {
    const char* start = p_;
    if (at('-')) ++p_;
    if (at('0'))
      ++p_;
    else if (!digits())
      return false;
    bool integer = true;
    if (at('.')) {
      ++p_;
      integer = false;
      if (!digits()) return false;
    }
    if (at('e') || at('E')) {
      ++p_;
      integer = false;
      if (at('+') || at('-')) ++p_;
      if (!digits()) return false;
    }
    if (integer && *start == '-') {
      int64_t v;
      if (const auto r = std::from_chars(start, p_, v); r.ec == std::errc() && r.ptr == p_)
        return builder_.number_integer(v);
    } else if (integer) {
      uint64_t v;
      if (const auto r = std::from_chars(start, p_, v); r.ec == std::errc() && r.ptr == p_)
        return builder_.number_unsigned(v);
    }
    double d;  // also an integer beyond 64 bits, as nlohmann reads it
    const auto r = std::from_chars(start, p_, d);
    if (r.ec != std::errc() || r.ptr != p_ || !std::isfinite(d)) return false;
    return builder_.number_float(d, text_);
  }

  // A string's characters into `out`; the escapes decoded, UTF-8 checked as nlohmann checks it.
  bool string(std::string& out) {
    ++p_;  // the opening quote
    out.clear();
    for (;;) {
      const char* run = p_;
      while (p_ != end_ && static_cast<unsigned char>(*p_) >= 0x20 &&
             static_cast<unsigned char>(*p_) < 0x80 && *p_ != '"' && *p_ != '\\')
        ++p_;
      out.append(run, p_);
      if (p_ == end_) return false;
      const auto c = static_cast<unsigned char>(*p_);
      if (c == '"') {
        ++p_;
        return true;
      }
      if (c < 0x20) return false;  // a control character
      if (!(c == '\\' ? escape(out) : utf8(out))) return false;
    }
  }

  bool escape(std::string& out) {
    if (end_ - p_ < 2) return false;
    const char c = p_[1];
    p_ += 2;
    switch (c) {
      case '"': out += '"'; return true;
      case '\\': out += '\\'; return true;
      case '/': out += '/'; return true;
      case 'b': out += '\b'; return true;
      case 'f': out += '\f'; return true;
      case 'n': out += '\n'; return true;
      case 'r': out += '\r'; return true;
      case 't': out += '\t'; return true;
      case 'u': break;
      default: return false;
    }
    if (end_ - p_ < 4) return false;
    unsigned code = 0;
    for (int i = 0; i < 4; ++i, ++p_) {
      const char h = *p_;
      const int d = h >= '0' && h <= '9'   ? h - '0'
                    : h >= 'a' && h <= 'f' ? h - 'a' + 10
                    : h >= 'A' && h <= 'F' ? h - 'A' + 10
                                           : -1;
      if (d < 0) return false;
      code = code * 16 + unsigned(d);
    }
    if (code >= 0xD800 && code <= 0xDFFF) return false;  // surrogates: left to nlohmann
    if (code < 0x80) {
      out += char(code);
    } else if (code < 0x800) {
      out += char(0xC0 | (code >> 6));
      out += char(0x80 | (code & 0x3F));
    } else {
      out += char(0xE0 | (code >> 12));
      out += char(0x80 | ((code >> 6) & 0x3F));
      out += char(0x80 | (code & 0x3F));
    }
    return true;
  }

  // One multi-byte UTF-8 character, its bytes in the ranges of RFC 3629 (as nlohmann's lexer).
  bool utf8(std::string& out) {
    const auto lead = static_cast<unsigned char>(*p_);
    unsigned char low = 0x80, high = 0xBF;  // the second byte's range
    int length;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) low = 0xA0;
      if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) low = 0x90;
      if (lead == 0xF4) high = 0x8F;
    } else {
      return false;
    }
    if (end_ - p_ < length) return false;
    for (int i = 1; i < length; ++i) {
      const auto b = static_cast<unsigned char>(p_[i]);
      if (b < (i == 1 ? low : 0x80) || b > (i == 1 ? high : 0xBF)) return false;
    }
    out.append(p_, size_t(length));
    p_ += length;
    return true;
  }

  const char* p_;
  const char* end_;
  DocumentBuilder& builder_;
  std::string text_;  // the string being read
};

// nlohmann's what() starts with "[json.exception.<kind>.<id>] "; drop it.
std::string withoutExceptionPrefix(const std::string& what) {
  const size_t end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

// Parse errors also repeat "parse error at line L, column C: "; keep only the reason.
std::string parseErrorReason(const std::string& what) {
  const size_t column = what.find("column ");
  if (column == std::string::npos) return withoutExceptionPrefix(what);
  const size_t colon = what.find(": ", column);
  return colon == std::string::npos ? withoutExceptionPrefix(what) : what.substr(colon + 2);
}

// nlohmann reports how many bytes it read, the offending one included.
std::string lineColumn(const std::string& text, size_t bytesRead) {
  const size_t offset = std::min(bytesRead > 0 ? bytesRead - 1 : 0, text.size());
  size_t line = 1;
  size_t lineStart = 0;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      lineStart = i + 1;
    }
  }
  return std::to_string(line) + ":" + std::to_string(offset - lineStart + 1);
}

// Keeps messages on one line even when a key contains escaped control characters.
std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out;
}

std::string jsonQuoted(std::string_view s) { return Json(std::string(s)).dump(); }

std::string describePointer(const std::string& pointer) {
  return pointer.empty() ? "(top level)" : printable(pointer);
}

// Optimal string alignment distance, case-insensitive: a swapped pair of letters counts once.
size_t editDistance(std::string_view a, std::string_view b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      const bool swapped = i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                           lower(a[i - 2]) == lower(b[j - 1]);
      if (swapped) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

}  // namespace

void checkJsonNesting(std::string_view text, int maxDepth, const std::string& source) {
  int depth = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (inString) {
      if (ch == '\\')
        ++i;  // the escaped character cannot end the string
      else if (ch == '"')
        inString = false;
    } else if (ch == '"') {
      inString = true;
    } else if (ch == '[' || ch == '{') {
      if (++depth > maxDepth)
        throw InputError(source + ": nesting deeper than " + std::to_string(maxDepth) + " levels");
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
}

Json parseJson(const std::string& text, const std::string& source) {
  {
    Json document;
    DocumentBuilder builder(document, source);
    if (FastJsonReader(text, builder).read()) return document;
  }
  // What the fast reader gave up on: nlohmann's parser says what is wrong, and where.
  Json document;
  DocumentBuilder builder(document, source);
  try {
    Json::sax_parse(text, &builder);
  } catch (const Json::parse_error& e) {
    const std::string where = builder.pointer();
    throw InputError(source + ":" + lineColumn(text, e.byte) + ": " + parseErrorReason(e.what()) +
                     (where.empty() ? "" : " (in " + printable(where) + ")"));
  } catch (const Json::exception& e) {
    // Number overflow (406) carries no position: the builder's pointer says where it was.
    throw InputError(source + ": " + describePointer(builder.pointer()) + ": " +
                     withoutExceptionPrefix(e.what()));
  }
  return document;
}

std::string appendPointer(const std::string& pointer, std::string_view token) {
  std::string result;
  result.reserve(pointer.size() + 1 + token.size());
  result += pointer;
  result += '/';
  const bool plain =
      std::none_of(token.begin(), token.end(), [](char c) { return c == '~' || c == '/'; });
  if (plain) return result += token;
  for (char c : token) {
    if (c == '~')
      result += "~0";
    else if (c == '/')
      result += "~1";
    else
      result += c;
  }
  return result;
}

JsonValue::JsonValue(const Json& value, const std::string& source, std::string pointer)
    : value_(&value), source_(&source), pointer_(std::move(pointer)) {}

std::string JsonValue::location() const { return *source_ + ": " + describePointer(pointer_); }

void JsonValue::fail(const std::string& message) const {
  throw InputError(location() + ": " + message);
}

std::string JsonValue::describe() const {
  const Json& v = *value_;
  if (v.is_array()) return "an array of " + std::to_string(v.size());
  if (v.is_object()) return "an object";
  std::string text = v.dump();  // scalars only: containers could nest deeply
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

float JsonValue::asFloat() const {
  if (!value_->is_number()) fail("expected a number, got " + describe());
  const double d = value_->get<double>();
  if (!(std::fabs(d) <= static_cast<double>(FLT_MAX)))
    fail("number " + describe() + " is outside the float range");
  return static_cast<float>(d);
}

int64_t JsonValue::asInteger() const {
  if (value_->is_number_unsigned()) {
    const uint64_t u = value_->get<uint64_t>();
    return u > static_cast<uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<int64_t>(u);
  }
  if (value_->is_number_integer()) return value_->get<int64_t>();
  if (value_->is_number_float()) {
    const double d = value_->get<double>();
    if (std::floor(d) == d) {
      // Saturate: callers' range checks then report huge integers with their own limits.
      if (d >= 9.2e18) return INT64_MAX;
      if (d <= -9.2e18) return INT64_MIN;
      return static_cast<int64_t>(d);
    }
  }
  fail("expected an integer, got " + describe());
}

std::string JsonValue::asString() const {
  if (!value_->is_string()) fail("expected a string, got " + describe());
  return value_->get<std::string>();
}

// What asFloat accepts: a finite number within float range.
static bool withinFloatRange(const Json& value) {
  return value.is_number() && std::fabs(value.get<double>()) <= static_cast<double>(FLT_MAX);
}

// Element `index` as a double that asFloat accepts; the element's JsonValue (its pointer) is made
// only for asFloat's message when it does not.
double JsonValue::elementWithinFloatRange(size_t index) const {
  const Json& e = (*value_)[index];
  if (!withinFloatRange(e)) element(index).asFloat();  // throws
  return e.get<double>();
}

glm::vec3 JsonValue::asVec3() const {
  if (!value_->is_array() || value_->size() != 3)
    fail("expected an array of 3 numbers, got " + describe());
  glm::vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = static_cast<float>(elementWithinFloatRange(size_t(i)));
  return v;
}

glm::dvec3 JsonValue::asDVec3() const {
  if (!value_->is_array() || value_->size() != 3)
    fail("expected an array of 3 numbers, got " + describe());
  glm::dvec3 v;
  for (int i = 0; i < 3; ++i) v[i] = elementWithinFloatRange(size_t(i));
  return v;
}

size_t JsonValue::arraySize() const {
  if (!value_->is_array()) fail("expected an array, got " + describe());
  return value_->size();
}

JsonValue JsonValue::element(size_t index) const {
  return JsonValue((*value_)[index], *source_, appendPointer(pointer_, std::to_string(index)));
}

void JsonValue::expectObject() const {
  if (!value_->is_object()) fail("expected an object, got " + describe());
}

void JsonValue::allowKeys(std::span<const std::string_view> allowed) const {
  expectObject();
  std::vector<std::string> names;  // for messages only
  std::string errors;              // one line per unknown key
  for (const auto& [key, value] : value_->get_ref<const Json::object_t&>()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    if (names.empty()) names.assign(allowed.begin(), allowed.end());
    std::string message = "unknown key " + jsonQuoted(key);
    if (auto match = closestMatch(key, names)) {
      message += "; did you mean " + jsonQuoted(*match) + "?";
    } else {
      message += " (expected one of";
      for (size_t i = 0; i < names.size(); ++i) message += (i == 0 ? " " : ", ") + names[i];
      message += ")";
    }
    if (!errors.empty()) errors += '\n';
    errors += JsonValue(value, *source_, appendPointer(pointer_, key)).location() + ": " + message;
  }
  if (!errors.empty()) throw InputError(errors);
}

std::optional<JsonValue> JsonValue::find(std::string_view key) const {
  expectObject();
  // ordered_json's own find searches linearly too, but needs the key as a std::string.
  for (const auto& [name, value] : value_->get_ref<const Json::object_t&>())
    if (name == key) return JsonValue(value, *source_, appendPointer(pointer_, key));
  return std::nullopt;
}

std::vector<std::pair<std::string, JsonValue>> JsonValue::members() const {
  expectObject();
  std::vector<std::pair<std::string, JsonValue>> result;
  result.reserve(value_->size());
  for (const auto& [key, value] : value_->get_ref<const Json::object_t&>())
    result.emplace_back(key, JsonValue(value, *source_, appendPointer(pointer_, key)));
  return result;
}

JsonValue JsonValue::required(std::string_view key) const {
  auto member = find(key);
  if (!member) fail("missing required key " + jsonQuoted(key));
  return *member;
}

glm::vec3 JsonValue::getVec3(std::string_view key, glm::vec3 fallback) const {
  auto member = find(key);
  return member ? member->asVec3() : fallback;
}

std::optional<std::string> closestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates) {
  auto commonPrefix = [&](const std::string& candidate) {
    size_t n = 0;
    while (n < word.size() && n < candidate.size() && word[n] == candidate[n]) ++n;
    return n;
  };
  std::optional<std::string> best;
  size_t bestDistance = 3;  // more than two edits is no longer a typo
  size_t bestPrefix = 0;
  for (const auto& candidate : candidates) {
    // The distance is at least the length difference: skip the table for hopeless pairs.
    const size_t lengthGap = word.size() > candidate.size() ? word.size() - candidate.size()
                                                            : candidate.size() - word.size();
    if (lengthGap > bestDistance) continue;
    const size_t distance = editDistance(word, candidate);
    // Short words are within two edits of anything short: demand fewer edits than letters.
    if (distance > bestDistance || distance >= std::min(word.size(), candidate.size())) continue;
    // Ties go to the longer shared prefix ("fov" is "fov_y" rather than "from").
    const size_t prefix = commonPrefix(candidate);
    if (distance < bestDistance || prefix > bestPrefix) {
      best = candidate;
      bestDistance = distance;
      bestPrefix = prefix;
    }
  }
  return best;
}

}  // namespace rt
