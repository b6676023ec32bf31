// sampleLightLanes (render/light_sample_lanes.h) against the scalar sampleLight it mirrors: for
// every lane, the same answer to "does this light reach the point", and where it does, the same
// bits in the direction, the attenuation and the shadow ray, over points near and far, exact
// zeros and signed zeros in the normals and error bounds, lights at a point itself, behind it,
// past the ray range, clamped and unclamped falloff, range windows and spot cones.
#include <bit>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include "lane_test_vectors.h"
#include "light_sample_lanes.h"
#include "ray_range.h"

using glm::vec3;
using rt::test::randomUnit;
using rt::test::sameBits;

namespace {

struct Case {
  rt::SurfaceInteraction si;
  vec3 ns;
};

Case randomCase(std::mt19937& rng, const vec3& lightAt) {
  static const float kScales[] = {1.0f, 30.0f, 1e4f, 1e7f, 1e18f, 4e18f};  // the last past range
  const float scale = kScales[rng() % 6];
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Case c;
  c.si.p = rng() % 16 == 0 ? lightAt : scale * vec3(u(rng), u(rng), u(rng));  // at the light
  if (rng() % 8 == 0) c.si.p[rng() % 3] = rng() % 2 ? 0.0f : -0.0f;
  const float error = rng() % 8 == 0 ? 0.0f : 1e-6f * (0.5f + 0.5f * u(rng));
  c.si.pError = error * (glm::abs(c.si.p) + vec3(1.0f));
  // a −0 bound, as roundingError gives a triangle whose vertices all have x = −0
  if (rng() % 8 == 0) c.si.pError[rng() % 3] = -0.0f;
  c.si.ng = randomUnit(rng);
  const unsigned side = rng() % 3;  // the shading normal: the geometric one, turned, or its own
  c.ns = side == 0 ? c.si.ng : side == 1 ? -c.si.ng : randomUnit(rng);
  return c;
}

std::vector<rt::Light> lightsToTry() {
  std::vector<rt::Light> lights;
  rt::PointLight classic;
  classic.position = vec3(4, 7, 6);
  lights.push_back(classic);
  rt::PointLight falloff = classic;
  falloff.position = vec3(-5, 4, 3);
  falloff.attenuation = vec3(0.5f, 0.04f, 0.008f);  // clamped below d ≈ 10
  lights.push_back(falloff);
  rt::PointLight gltf;
  gltf.position = vec3(0.25f, -3, 1);
  gltf.attenuation = vec3(0, 0, 1);  // inverse square, unclamped
  gltf.clampNear = false;
  gltf.range = 12.0f;
  lights.push_back(gltf);
  rt::PointLight far = classic;
  far.position = vec3(1.5e18f, -1.7e18f, 1e18f);  // points across it lie past the ray range
  lights.push_back(far);
  rt::SpotLight spot;
  spot.point.position = vec3(0, 5, 0);
  spot.point.attenuation = vec3(1, 0.1f, 0.01f);
  spot.direction = vec3(0, -1, 0);
  spot.cosInner = 0.95f;
  spot.cosOuter = 0.6f;
  lights.push_back(spot);
  rt::SpotLight narrow = spot;  // inner and outer closer than the 0.001 floor
  narrow.point.range = 3.0f;
  narrow.direction = glm::normalize(vec3(1, -1, 0.5f));
  narrow.cosInner = 0.9f;
  narrow.cosOuter = 0.8997f;
  lights.push_back(narrow);
  return lights;
}

}  // namespace

// The comparison below, with and without flush-to-zero and denormals-are-zero (the renderer
// traces with both on).
class LightSampleLanes : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    ftz_ = _MM_GET_FLUSH_ZERO_MODE();
    daz_ = _MM_GET_DENORMALS_ZERO_MODE();
    _MM_SET_FLUSH_ZERO_MODE(GetParam() ? _MM_FLUSH_ZERO_ON : _MM_FLUSH_ZERO_OFF);
    _MM_SET_DENORMALS_ZERO_MODE(GetParam() ? _MM_DENORMALS_ZERO_ON : _MM_DENORMALS_ZERO_OFF);
  }
  void TearDown() override {
    _MM_SET_FLUSH_ZERO_MODE(ftz_);
    _MM_SET_DENORMALS_ZERO_MODE(daz_);
  }
  unsigned ftz_ = 0, daz_ = 0;
};

INSTANTIATE_TEST_SUITE_P(Denormals, LightSampleLanes, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Flushed" : "Kept"; });

TEST_P(LightSampleLanes, EveryLaneHasTheScalarSamplesBits) {
  std::mt19937 rng(20261225);
  rt::WhittedSettings settings;
  settings.rayOffset = rt::RayOffset::ErrorBound;
  size_t lit = 0, unlit = 0, halved = 0, dropped = 0;
  for (const rt::Light& light : lightsToTry()) {
    const auto* spot = std::get_if<rt::SpotLight>(&light);
    const rt::PointLight& point = spot ? spot->point : std::get<rt::PointLight>(light);
    for (int round = 0; round < 4000; ++round) {
      Case cases[rt::kFloatLanes];
      rt::ShadingPointBlock block;
      for (int k = 0; k < rt::kFloatLanes; ++k) {
        cases[k] = randomCase(rng, point.position);
        rt::setPointLane(block, k, cases[k].si, cases[k].ns);
      }
      rt::LightSampleBlock out;
      const rt::LitLanes lanes = rt::sampleLightLanes(point, spot, block, out);
      EXPECT_EQ(lanes.traceable & ~lanes.lit, 0u);
      for (int k = 0; k < rt::kFloatLanes; ++k) {
        rt::LightSample scalar;
        const bool expected = rt::sampleLight(light, cases[k].si, cases[k].ns, settings, scalar);
        const bool got = (lanes.lit >> k) & 1u;
        ASSERT_EQ(got, expected) << "round " << round << " lane " << k;
        if (!expected) {
          ++unlit;
          continue;
        }
        ++lit;
        rt::LightSample sample;
        rt::lightSampleLane(out, k, (lanes.traceable >> k) & 1u, point.intensity, sample);
        EXPECT_TRUE(sameBits(sample.toLight, scalar.toLight));
        EXPECT_TRUE(sameBits(sample.attenuation, scalar.attenuation));
        EXPECT_TRUE(sameBits(sample.shadowRay.origin, scalar.shadowRay.origin));
        EXPECT_TRUE(sameBits(sample.shadowRay.direction, scalar.shadowRay.direction));
        EXPECT_TRUE(sameBits(sample.shadowRay.tMax, scalar.shadowRay.tMax));
        EXPECT_EQ(sample.intensity, scalar.intensity);
        halved += scalar.shadowRay.tMax == 2.0f;
        dropped += scalar.shadowRay.tMax == 0.0f;
      }
    }
  }
  // Every branch was taken: lit and unlit lanes, and shadow rays halved or dropped for range.
  EXPECT_GT(lit, 20000u);
  EXPECT_GT(unlit, 20000u);
  EXPECT_GT(halved, 10u);
  EXPECT_GT(dropped, 10u);
}

TEST(LightSampleLaneSteps, NextFloatLanesStepAsTheScalarOnes) {
  const float inf = std::numeric_limits<float>::infinity();
  const float values[8] = {0.0f, -0.0f, 1.0f, -1.0f, inf, -inf, 1e-45f, -3.4028235e38f};
  rt::light_lanes::Lanes v(values, std::experimental::element_aligned);
  const auto up = rt::light_lanes::nextUp(v), down = rt::light_lanes::nextDown(v);
  for (int k = 0; k < 8; ++k) {
    EXPECT_TRUE(sameBits(up[k], rt::nextFloatUp(values[k]))) << values[k];
    EXPECT_TRUE(sameBits(down[k], rt::nextFloatDown(values[k]))) << values[k];
  }
}
