#include "scene_values.h"

#include <climits>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "mesh_validation.h"
#include "terminal_text.h"

namespace rt::scene_values {

namespace fs = std::filesystem;

float positive(const JsonValue& object, std::string_view key, float fallback) {
  const auto member = object.find(key);
  if (!member) return fallback;
  const float x = member->asFloat();
  if (!(x > 0.0f)) member->fail("must be > 0, got " + member->describe());
  return x;
}

float nonNegative(const JsonValue& object, std::string_view key, float fallback) {
  const auto member = object.find(key);
  if (!member) return fallback;
  const float x = member->asFloat();
  if (x < 0.0f) member->fail("must be >= 0, got " + member->describe());
  return x;
}

int integerIn(const JsonValue& object, std::string_view key, int fallback, int min, int max) {
  const auto member = object.find(key);
  if (!member) return fallback;
  const int64_t x = member->asInteger();
  if (x < min || x > max) {
    const std::string range = max == INT_MAX
                                  ? ">= " + std::to_string(min)
                                  : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    member->fail("must be " + range + ", got " + member->describe());
  }
  return static_cast<int>(x);
}

glm::vec3 position(const JsonValue& value, const glm::dvec3& origin) {
  const glm::dvec3 v = value.asDVec3();
  for (int i = 0; i < 3; ++i)
    if (!(std::fabs(v[i]) <= kMaxCoordinate)) {
      const JsonValue component = value.element(static_cast<size_t>(i));
      component.fail("coordinates must be within ±1.8e18, got " + component.describe());
    }
  return glm::vec3(v - origin);
}

glm::vec3 position(const JsonValue& object, std::string_view key, glm::vec3 fallback,
                   const glm::dvec3& origin) {
  const auto member = object.find(key);
  return member ? position(*member, origin) : glm::vec3(glm::dvec3(fallback) - origin);
}

glm::vec3 nonNegativeVec3(const JsonValue& value, const char* what) {
  const glm::vec3 v = value.asVec3();
  for (int i = 0; i < 3; ++i) {
    if (v[i] < 0.0f) {
      const JsonValue component = value.element(static_cast<size_t>(i));
      component.fail(std::string(what) + " components must be >= 0, got " + component.describe());
    }
  }
  return v;
}

Color color(const JsonValue& object, std::string_view key, Color fallback) {
  const auto member = object.find(key);
  return member ? nonNegativeVec3(*member, "colour") : fallback;
}

Color fractionColor(const JsonValue& object, std::string_view key, Color fallback) {
  const auto member = object.find(key);
  if (!member) return fallback;
  const Color c = nonNegativeVec3(*member, "colour");
  for (int i = 0; i < 3; ++i)
    if (c[i] > 1.0f) {
      const JsonValue component = member->element(static_cast<size_t>(i));
      component.fail("colour components must be <= 1, got " + component.describe());
    }
  return c;
}

glm::vec3 unitVector(const JsonValue& value) {
  const glm::dvec3 v(value.asVec3());
  const double length = glm::length(v);
  if (!(length > 0.0)) value.fail("must be non-zero, got [0, 0, 0]");
  return glm::vec3(v / length);
}

glm::vec3 unitVector(const JsonValue& object, std::string_view key, glm::vec3 fallback) {
  const auto member = object.find(key);
  return member ? unitVector(*member) : fallback;
}

std::string typeOf(const JsonValue& object, std::span<const std::string_view> typeNames,
                   const char* what) {
  object.expectObject();
  const JsonValue member = object.required("type");
  const std::string type = member.asString();
  for (const std::string_view t : typeNames)
    if (t == type) return type;
  const std::vector<std::string> types(typeNames.begin(), typeNames.end());
  std::string message = "unknown " + std::string(what) + " type " + Json(type).dump();
  if (auto match = closestMatch(type, types)) {
    message += "; did you mean " + Json(*match).dump() + "?";
  } else {
    message += " (expected";
    for (size_t i = 0; i < types.size(); ++i) message += (i == 0 ? " " : ", ") + types[i];
    message += ")";
  }
  member.fail(message);
}

namespace {

// A name from a file as terminal_text.h prints it (\e, \x00, …): through string_view, so that no
// other `printable` of the input stage's unity build is chosen instead.
std::string terminalText(std::string_view text) { return rt::printable(text); }

}  // namespace

fs::path referencedFile(const JsonValue& file, const fs::path& sceneDir) {
  const std::string given = file.asString();
  if (given.find('\0') != std::string::npos)
    file.fail("\"" + terminalText(given) + "\" holds a NUL byte (\\u0000)");
  return sceneDir / fs::path(given);
}

void refuseFile(const JsonValue& file, const fs::path& path, ReadFailure failure,
                const std::string& reason) {
  const std::string given = terminalText(file.asString());
  if (failure == ReadFailure::Outside)
    file.fail("\"" + given +
              "\" lies outside the scene's folder (rt render --allow-outside-paths permits it)");
  file.fail(terminalText(path.string()) + ": cannot open: " + reason);
}

}  // namespace rt::scene_values
