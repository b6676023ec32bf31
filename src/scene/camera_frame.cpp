#include "camera_frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <glm/geometric.hpp>

#include "ray_range.h"

namespace rt {
namespace {

bool finiteVector(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string frameNumber(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

std::string framePoint(const glm::dvec3& p) {
  return "[" + frameNumber(p.x) + ", " + frameNumber(p.y) + ", " + frameNumber(p.z) + "]";
}

// The largest |component| an orthographic ray's origin from + sx·right + sy·up can have for
// |sx|, |sy| <= 1, widened by far more than the rounding of that sum and of its conversion to
// float, so that a bound within range guarantees every origin is.
double orthographicReach(const CameraFrame& f) {
  double reach = 0.0;
  for (int c = 0; c < 3; ++c)
    reach = std::max(reach, std::abs(f.origin[c]) + std::abs(f.right[c]) + std::abs(f.up[c]));
  return reach * (1.0 + 1e-12);
}

}  // namespace

CameraFrame cameraFrame(const Camera& camera, int width, int height) {
  CameraFrame f;
  f.origin = glm::dvec3(camera.from);
  f.forward = glm::normalize(glm::dvec3(camera.to) - glm::dvec3(camera.from));
  const glm::dvec3 right = glm::normalize(glm::cross(f.forward, glm::dvec3(camera.up)));
  const glm::dvec3 up = glm::cross(right, f.forward);
  f.orthographic = camera.projection == Projection::Orthographic;
  const double halfHeight = f.orthographic
                                ? 0.5 * double(camera.orthoHeight)
                                : std::tan(double(camera.fovY) * std::numbers::pi / 360.0);
  const double halfWidth = halfHeight * double(width) / double(height);
  f.right = right * halfWidth;
  f.up = up * halfHeight;
  return f;
}

std::optional<std::string> cameraRayProblem(const Camera& camera, int width, int height) {
  const std::string range = frameNumber(double(kMaxRayComponent));
  const glm::dvec3 from(camera.from);
  if (!finiteVector(from) || !withinRayRange(camera.from.x) || !withinRayRange(camera.from.y) ||
      !withinRayRange(camera.from.z))
    return "the eye " + framePoint(from) + " lies beyond ±" + range + ", where rays can be traced";
  const CameraFrame f = cameraFrame(camera, width, height);
  if (!finiteVector(f.forward))
    return "\"from\" and \"to\" are the same point in single precision: no view direction";
  if (!finiteVector(f.right) || !finiteVector(f.up))
    return "up " + framePoint(glm::dvec3(camera.up)) +
           " is parallel to the view direction in single precision: the image has no sideways "
           "axis";
  if (f.orthographic && !(orthographicReach(f) <= double(kMaxRayComponent)))
    return "the orthographic view, " + frameNumber(2.0 * glm::length(f.up)) + " high and " +
           frameNumber(2.0 * glm::length(f.right)) + " wide at " + std::to_string(width) + "x" +
           std::to_string(height) + " pixels, reaches " + frameNumber(orthographicReach(f)) +
           ", beyond ±" + range + " where rays can be traced";
  return std::nullopt;
}

}  // namespace rt
