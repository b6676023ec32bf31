// Strict JSON parsing and typed reading: every error is a line naming the file and the place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace rt {

using Json = nlohmann::ordered_json;  // keeps keys in file order, so results follow the file

// Parses `text`; throws InputError "<source>:<line>:<column>: ..." for syntax errors and
// "<source>: <pointer>: ..." for duplicate keys and numbers that overflow a double.
Json parseJson(const std::string& text, const std::string& source);

// Throws InputError "<source>: nesting deeper than <maxDepth> levels" when arrays and objects
// in `text` nest deeper than maxDepth (brackets inside strings do not count); checks nothing
// else. For text handed to a parser that recurses once per level (tinygltf).
void checkJsonNesting(std::string_view text, int maxDepth, const std::string& source);

// Appends one reference token to a JSON pointer, escaping '~' and '/'.
std::string appendPointer(const std::string& pointer, std::string_view token);

// A value inside a parsed document together with its file and JSON pointer, for messages.
// It refers to the document and the source string, which must outlive it.
class JsonValue {
 public:
  JsonValue(const Json& value, const std::string& source, std::string pointer);

  const Json& json() const { return *value_; }
  const std::string& pointer() const { return pointer_; }

  // "<source>: <pointer>", the prefix of every message about this value.
  std::string location() const;

  // Throws InputError "<source>: <pointer>: <message>".
  [[noreturn]] void fail(const std::string& message) const;

  // A short rendering of the value for messages ("-1", "\"big\"", "an array of 2").
  std::string describe() const;

  // Scalars: each throws naming the expected type when the value has another.
  float asFloat() const;      // finite and within float range
  int64_t asInteger() const;  // an integer, or an integral float; saturates beyond int64
  std::string asString() const;
  glm::vec3 asVec3() const;    // an array of exactly 3 floats
  glm::dvec3 asDVec3() const;  // the same, kept in double (each component within float range)

  // Arrays.
  size_t arraySize() const;               // throws unless the value is an array
  JsonValue element(size_t index) const;  // requires index < arraySize()

  // Objects.
  void expectObject() const;
  // Throws for the keys not in `allowed`, one line each, suggesting the closest allowed key.
  void allowKeys(std::span<const std::string_view> allowed) const;
  std::optional<JsonValue> find(std::string_view key) const;       // requires an object
  std::vector<std::pair<std::string, JsonValue>> members() const;  // in file order
  JsonValue required(std::string_view key) const;                  // throws when missing

  // An object member as a 3-vector, with a fallback when absent.
  glm::vec3 getVec3(std::string_view key, glm::vec3 fallback) const;

 private:
  double elementWithinFloatRange(size_t index) const;

  const Json* value_;
  const std::string* source_;
  std::string pointer_;
};

// The candidate closest to `word` by edit distance (with transpositions), if close enough
// to be a likely typo; used for "did you mean" hints.
std::optional<std::string> closestMatch(std::string_view word,
                                        const std::vector<std::string>& candidates);

}  // namespace rt
