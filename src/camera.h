// The camera: one ray through the centre of each pixel, from a pinhole (perspective) or
// parallel to the view direction from the image plane (orthographic).
#pragma once

#include <glm/vec3.hpp>

#include "ray.h"
#include "scene.h"

namespace rt {

class PinholeCamera {
 public:
  // from, to, up and fov_y are validated by the loader (from ≠ to, up not parallel, 0 < fov < 180).
  PinholeCamera(const Camera& camera, int width, int height);

  // The ray through image position (x, y) in pixels; (px + 0.5, py + 0.5) is pixel (px, py)'s
  // centre, and row 0 is the top. The direction is unit length.
  Ray ray(double x, double y) const;

 private:
  glm::dvec3 origin_, forward_, right_, up_;  // right_ and up_: half the image plane's extent
  double width_, height_;
  bool orthographic_ = false;  // perspective: the image plane at distance 1; orthographic: through `from`
};

}  // namespace rt
