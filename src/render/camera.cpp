#include "camera.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "camera_frame.h"
#include "input_error.h"

namespace rt {

PinholeCamera::PinholeCamera(const Camera& camera, int width, int height)
    : width_(width), height_(height) {
  if (const auto problem = cameraRayProblem(camera, width, height))
    throw InputError("the camera: " + *problem);
  const CameraFrame frame = cameraFrame(camera, width, height);
  origin_ = frame.origin;
  forward_ = frame.forward;
  right_ = frame.right;
  up_ = frame.up;
  orthographic_ = frame.orthographic;
}

RayDifferential PinholeCamera::differential(const Ray& ray, double spacing) const {
  // Image position (x, y) moves the image-plane point by right·2/width per x and −up·2/height per
  // y.
  const glm::dvec3 stepX = right_ * (2.0 * spacing / width_);
  const glm::dvec3 stepY = up_ * (-2.0 * spacing / height_);
  RayDifferential r{};
  if (orthographic_) {
    r.dodx = glm::vec3(stepX);
    r.dody = glm::vec3(stepY);
    return r;
  }
  // d = w / |w| with w on the plane at distance 1: ∂d = (∂w − d (d·∂w)) / |w|, |w| = 1 /
  // (d·forward).
  const glm::dvec3 d(ray.direction);
  const double along = glm::dot(d, forward_);
  if (!(along > 0.0)) return r;
  const auto turn = [&](const glm::dvec3& dw) {
    return glm::vec3((dw - d * glm::dot(d, dw)) * along);
  };
  r.dddx = turn(stepX);
  r.dddy = turn(stepY);
  return r;
}

void PinholeCamera::rays(const glm::dvec2* at, size_t n, Ray* out) const {
  if (orthographic_) {
    for (size_t i = 0; i < n; ++i) out[i] = ray(at[i].x, at[i].y);
    return;
  }
  constexpr size_t kChunk = 16;
  alignas(64) double dx[kChunk], dy[kChunk], dz[kChunk];
  const glm::vec3 origin(origin_);
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t m = std::min(kChunk, n - first);
    for (size_t i = 0; i < m; ++i) {
      const double sx = 2.0 * at[first + i].x / width_ - 1.0;
      const double sy = 1.0 - 2.0 * at[first + i].y / height_;
      dx[i] = forward_.x + sx * right_.x + sy * up_.x;
      dy[i] = forward_.y + sx * right_.y + sy * up_.y;
      dz[i] = forward_.z + sx * right_.z + sy * up_.z;
    }
    // glm::normalize: v · (1 / √((x² + y²) + z²)).
    for (size_t i = 0; i < m; ++i) {
      const double inverse = 1.0 / std::sqrt((dx[i] * dx[i] + dy[i] * dy[i]) + dz[i] * dz[i]);
      dx[i] *= inverse;
      dy[i] *= inverse;
      dz[i] *= inverse;
    }
    for (size_t i = 0; i < m; ++i)
      out[first + i] =
          traceableOrDropped(Ray{origin, glm::vec3(float(dx[i]), float(dy[i]), float(dz[i]))});
  }
}

}  // namespace rt
