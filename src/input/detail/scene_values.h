// The JSON scene format's typed values with their range rules: positive and non-negative numbers,
// bounded integers, positions within ±kMaxCoordinate, colours, unit vectors, enumerated names and
// object types. Each error is the member's located message (JSON pointer), naming the rule.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include "color.h"
#include "enum_names.h"
#include "json_reader.h"
#include "model_files.h"

namespace rt::scene_values {

// The member `key` of `object` (or `fallback` when absent): a number > 0, a number >= 0, an
// integer in [min, max].
float positive(const JsonValue& object, std::string_view key, float fallback);
float nonNegative(const JsonValue& object, std::string_view key, float fallback);
int integerIn(const JsonValue& object, std::string_view key, int fallback, int min, int max);

// A point in the scene: within the range where squares and lengths stay finite in float, and
// where Embree still accepts geometry. Read in double and taken relative to `origin` (the
// scene's, for world-space values) before the one rounding to float.
glm::vec3 position(const JsonValue& value, const glm::dvec3& origin = glm::dvec3(0.0));
glm::vec3 position(const JsonValue& object, std::string_view key, glm::vec3 fallback,
                   const glm::dvec3& origin = glm::dvec3(0.0));

// Each component >= 0; the error names the offending component and calls the value `what`.
glm::vec3 nonNegativeVec3(const JsonValue& value, const char* what);
Color color(const JsonValue& object, std::string_view key, Color fallback);
// A colour whose components are fractions, each in [0, 1] (what absorption leaves of light).
Color fractionColor(const JsonValue& object, std::string_view key, Color fallback);

// Normalised in double so that tiny but non-zero vectors survive; the zero vector is an error.
glm::vec3 unitVector(const JsonValue& value);
glm::vec3 unitVector(const JsonValue& object, std::string_view key, glm::vec3 fallback);

// The value an enumerated member names, spelled as its table says; an error listing the names
// otherwise.
template <class Names>
EnumOf<Names> named(const JsonValue& member, const Names& names) {
  const auto value = enumFromName(names, member.asString());
  if (!value)
    member.fail("must be " + joinNames(names, ", ", " or ", "\"") + ", got " + member.describe());
  return *value;
}

// Reads the required "type" and returns it if it is one of `typeNames`; otherwise an error with
// the closest name ("did you mean") or the list of them. `what` names the kind of object.
std::string typeOf(const JsonValue& object, std::span<const std::string_view> typeNames,
                   const char* what);

// The file a member names (a mesh file, an image), relative to the scene's folder, as the error
// messages give it. It must lie inside that folder (an absolute path too) unless the user allows
// outside paths: the scene's SceneFiles (model_files.h) checks what it opens.
std::filesystem::path referencedFile(const JsonValue& file, const std::filesystem::path& sceneDir);

// Fails `file` with why SceneFiles refused it.
[[noreturn]] void refuseFile(const JsonValue& file, const std::filesystem::path& path,
                             ReadFailure failure, const std::string& reason);

}  // namespace rt::scene_values
