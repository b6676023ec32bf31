// The camera: one ray through the centre of each pixel, from a pinhole (perspective) or
// parallel to the view direction from the image plane (orthographic).
#pragma once

#include <cstddef>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "ray.h"
#include "ray_differential.h"
#include "scene.h"

namespace rt {

class PinholeCamera {
 public:
  // from, to, up and fov_y are validated by the loader (from ≠ to, up not parallel, 0 < fov < 180),
  // which also refuses a camera whose rays would leave the ray range (camera_frame.h) at the
  // scene's image size. Throws InputError for such a camera at this size (a command-line size
  // can widen an orthographic view).
  PinholeCamera(const Camera& camera, int width, int height);

  // The ray through image position (x, y) in pixels; (px + 0.5, py + 0.5) is pixel (px, py)'s
  // centre, and row 0 is the top. The direction is unit length. A position outside the image
  // could give a ray out of range: that one is dropped (traceableOrDropped, ray.h). Inline:
  // adaptive antialiasing calls it once per sample, and a returned Ray stored field by field and
  // then copied whole stalls the copy's load on every call.
  Ray ray(double x, double y) const {
    const double sx = 2.0 * x / width_ - 1.0;   // −1 at the left edge, +1 at the right
    const double sy = 1.0 - 2.0 * y / height_;  // +1 at the top edge
    if (orthographic_)
      return traceableOrDropped(
          Ray{glm::vec3(origin_ + sx * right_ + sy * up_), glm::vec3(forward_)});
    const glm::dvec3 d = glm::normalize(forward_ + sx * right_ + sy * up_);
    return traceableOrDropped(Ray{glm::vec3(origin_), glm::vec3(d)});
  }

  // How `ray` (one of this camera's, its direction unit) changes per pixel step, scaled by
  // `spacing` (the distance between neighbouring samples, in pixels: 1 for one sample per pixel).
  RayDifferential differential(const Ray& ray, double spacing) const;

  // out[i] = ray(at[i].x, at[i].y) for i < n, bit for bit: the same operations in the same order,
  // arranged so that the compiler vectorises the square roots and divisions across rays.
  void rays(const glm::dvec2* at, size_t n, Ray* out) const;

 private:
  glm::dvec3 origin_, forward_, right_, up_;  // right_ and up_: half the image plane's extent
  double width_, height_;
  // perspective: the image plane at distance 1; orthographic: through `from`
  bool orthographic_ = false;
};

}  // namespace rt
