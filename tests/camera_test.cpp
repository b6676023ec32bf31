// The camera ray through a pixel centre, against directions computed by hand.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "camera.h"

using glm::vec3;

TEST(Camera, SinglePixelLooksStraightAhead) {
  rt::Camera c;
  c.from = vec3(1, 2, 3);
  c.to = vec3(1, 2, -7);
  const rt::PinholeCamera camera(c, 1, 1);
  const rt::Ray r = camera.ray(0.5, 0.5);
  EXPECT_EQ(r.origin, c.from);
  EXPECT_FLOAT_EQ(r.direction.x, 0.0f);
  EXPECT_FLOAT_EQ(r.direction.y, 0.0f);
  EXPECT_FLOAT_EQ(r.direction.z, -1.0f);
}

TEST(Camera, PixelCentresSpanTheFieldOfView) {
  rt::Camera c;                             // from (0,0,5) to the origin, up +y
  c.fovY = 90.0f;                           // the image plane at distance 1 spans y in [−1, 1]
  const rt::PinholeCamera camera(c, 4, 2);  // and x in [−2, 2]
  // Pixel (3, 0): centre (3.5, 0.5) → x = 2·(2·3.5/4 − 1) = 1.5, y = 1 − 2·0.5/2 = 0.5.
  const rt::Ray r = camera.ray(3 + 0.5, 0 + 0.5);
  const vec3 expected = glm::normalize(vec3(1.5f, 0.5f, -1.0f));
  EXPECT_NEAR(r.direction.x, expected.x, 1e-6f);
  EXPECT_NEAR(r.direction.y, expected.y, 1e-6f);
  EXPECT_NEAR(r.direction.z, expected.z, 1e-6f);
  // Row 0 is the top: its rays point up; the last row's point down.
  EXPECT_GT(camera.ray(0.5, 0.5).direction.y, 0.0f);
  EXPECT_LT(camera.ray(0.5, 1.5).direction.y, 0.0f);
  // Column 0 is the left: −x when looking down −z with +y up.
  EXPECT_LT(camera.ray(0.5, 0.5).direction.x, 0.0f);
}

TEST(Camera, VerticalFieldOfViewIsHonoured) {
  rt::Camera c;
  c.fovY = 60.0f;
  const rt::PinholeCamera camera(c, 10, 10);
  // The top edge of the image (y = 0) is 30° above the view direction.
  const rt::Ray top = camera.ray(5.0, 0.0);
  EXPECT_NEAR(std::atan2(top.direction.y, -top.direction.z), 30.0 * M_PI / 180.0, 1e-6);
}

namespace {

// Image positions off the pixel centres, a count that is not a multiple of the batch's chunk.
std::vector<glm::dvec2> offCentrePositions() {
  std::vector<glm::dvec2> at;
  for (int i = 0; i < 1000; ++i)
    at.emplace_back(0.641 * i + 0.013 * (i % 7), 479.0 - 0.4791 * i - 0.5 / (i + 1));
  return at;
}

rt::Camera tiltedCamera(rt::Projection projection) {
  rt::Camera c;
  c.from = vec3(1.25f, -3.5f, 7.0f);
  c.to = vec3(-0.3f, 0.2f, 0.1f);
  c.up = vec3(0.1f, 1.0f, 0.2f);
  c.fovY = 37.0f;
  c.orthoHeight = 3.0f;
  c.projection = projection;
  return c;
}

}  // namespace

// The perspective batch is its own code (chunked, vectorised normalisation); ray() is the
// reference. Bit for bit: the batch promises the same operations in the same order.
TEST(Camera, PerspectiveBatchEqualsOneRayAtATimeBitForBit) {
  const rt::PinholeCamera camera(tiltedCamera(rt::Projection::Perspective), 641, 479);
  const std::vector<glm::dvec2> at = offCentrePositions();
  std::vector<rt::Ray> batch(at.size());
  camera.rays(at.data(), at.size(), batch.data());
  size_t differ = 0;
  for (size_t i = 0; i < at.size(); ++i) {
    const rt::Ray one = camera.ray(at[i].x, at[i].y);
    differ += std::memcmp(&one.origin, &batch[i].origin, sizeof(vec3)) != 0 ||
              std::memcmp(&one.direction, &batch[i].direction, sizeof(vec3)) != 0 ||
              one.tMax != batch[i].tMax;
  }
  EXPECT_EQ(differ, 0u);
}

// Orthographic rays against the image plane built here in double: they start on the plane through
// `from` spanning orthoHeight × orthoHeight·aspect and all run along the view direction.
TEST(Camera, OrthographicBatchStartsOnTheImagePlane) {
  const rt::Camera c = tiltedCamera(rt::Projection::Orthographic);
  const int width = 641, height = 479;
  const rt::PinholeCamera camera(c, width, height);
  const glm::dvec3 forward = glm::normalize(glm::dvec3(c.to) - glm::dvec3(c.from));
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(c.up)));
  const glm::dvec3 up = glm::cross(right, forward);
  const double halfHeight = 0.5 * c.orthoHeight, halfWidth = halfHeight * width / height;
  const std::vector<glm::dvec2> at = offCentrePositions();
  std::vector<rt::Ray> batch(at.size());
  camera.rays(at.data(), at.size(), batch.data());
  // The origin's coordinates (|·| < 10) rounded to float once, after a few double roundings: 1e-6
  // is 2 float ULPs at 8; a pixel is 3/479 = 6e-3 wide.
  constexpr double kOrigin = 1e-6;
  constexpr double kDirection = 1e-7;  // one rounding of a unit vector's coordinates (ULP ≤ 6e-8)
  for (size_t i = 0; i < at.size(); ++i) {
    const double sx = 2.0 * at[i].x / width - 1.0, sy = 1.0 - 2.0 * at[i].y / height;
    const glm::dvec3 origin = glm::dvec3(c.from) + sx * halfWidth * right + sy * halfHeight * up;
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(batch[i].origin[k], origin[k], kOrigin) << "ray " << i << " axis " << k;
      ASSERT_NEAR(batch[i].direction[k], forward[k], kDirection) << "ray " << i << " axis " << k;
    }
  }
}
