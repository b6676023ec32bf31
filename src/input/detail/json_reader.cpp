#include "json_reader.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "input_error.h"
#include "json_document_builder.h"
#include "json_fast_reader.h"

namespace rt {
namespace {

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

namespace {

// The message for a parse the builder stopped.
[[noreturn]] void throwBuilderStop(const JsonDocumentBuilder& builder, const std::string& source) {
  if (builder.stop() == JsonDocumentBuilder::Stop::TooDeep)
    throw InputError(source + ": nesting deeper than " + std::to_string(kMaxJsonNesting) +
                     " levels");
  throw InputError(source + ": " + describePointer(builder.pointer()) + ": duplicate key " +
                   jsonQuoted(builder.lastKey()));
}

}  // namespace

Json parseJson(const std::string& text, const std::string& source) {
  {
    Json document;
    JsonDocumentBuilder builder(document);
    if (readWellFormedJson(text, builder)) return document;
    if (builder.stop() != JsonDocumentBuilder::Stop::None) throwBuilderStop(builder, source);
  }
  // What the fast reader gave up on: nlohmann's parser says what is wrong, and where.
  Json document;
  JsonDocumentBuilder builder(document);
  try {
    if (!Json::sax_parse(text, &builder)) throwBuilderStop(builder, source);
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
  // Last first: of several bad components the message has always named the last.
  for (int i = 2; i >= 0; --i) v[i] = static_cast<float>(elementWithinFloatRange(size_t(i)));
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
