#include "camera.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace rt {

PinholeCamera::PinholeCamera(const Camera& camera, int width, int height)
    : origin_(camera.from), width_(width), height_(height) {
  forward_ = glm::normalize(glm::dvec3(camera.to) - glm::dvec3(camera.from));
  const glm::dvec3 right = glm::normalize(glm::cross(forward_, glm::dvec3(camera.up)));
  const glm::dvec3 up = glm::cross(right, forward_);
  orthographic_ = camera.projection == Projection::Orthographic;
  const double halfHeight = orthographic_ ? 0.5 * double(camera.orthoHeight)
                                          : std::tan(double(camera.fovY) * std::numbers::pi / 360.0);
  const double halfWidth = halfHeight * width_ / height_;
  right_ = right * halfWidth;
  up_ = up * halfHeight;
}

Ray PinholeCamera::ray(double x, double y) const {
  const double sx = 2.0 * x / width_ - 1.0;   // −1 at the left edge, +1 at the right
  const double sy = 1.0 - 2.0 * y / height_;  // +1 at the top edge
  if (orthographic_) return Ray{glm::vec3(origin_ + sx * right_ + sy * up_), glm::vec3(forward_)};
  const glm::dvec3 d = glm::normalize(forward_ + sx * right_ + sy * up_);
  return Ray{glm::vec3(origin_), glm::vec3(d)};
}

}  // namespace rt
