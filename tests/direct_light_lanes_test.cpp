// addDirectLanes (render/direct_light_lanes.h) against the scalar directTerm it mirrors, summed as
// WhittedIntegrator::directLight sums it: for every lane, the same bits in the radiance after
// every light, under Phong and Blinn, over lights in front of and behind the surface, highlights
// on and off the mirror direction, black, partial and full visibility, untraced samples, signed
// zeros and exponents from 1 to 10^4.
#include <bit>
#include <random>

#include <gtest/gtest.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include "direct_light_lanes.h"
#include "lane_test_vectors.h"

using glm::vec3;
using rt::test::randomUnit;
using rt::test::sameBits;

namespace {

struct Point {
  vec3 ns, toViewer;
  rt::SurfaceMaterial sm;
};

Point randomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  static const float kShininess[] = {1.0f, 7.5f, 32.0f, 200.0f, 1e4f};
  Point p;
  p.ns = randomUnit(rng);
  p.toViewer = randomUnit(rng);
  if (rng() % 4 == 0) p.toViewer = -p.toViewer;  // a viewer behind: specular terms vanish
  p.sm.kd = rng() % 8 == 0 ? vec3(0.0f) : vec3(u(rng), u(rng), u(rng));
  p.sm.ks = rng() % 8 == 0 ? vec3(0.0f) : vec3(u(rng), u(rng), u(rng));
  p.sm.ke = rng() % 4 == 0 ? vec3(u(rng), 0.0f, -0.0f) : vec3(0.0f);
  p.sm.ka = vec3(u(rng), u(rng), u(rng));
  p.sm.shininess = kShininess[rng() % 5];
  return p;
}

// A traced sample, or (valid = false) none. The light toward the mirror direction one time in
// four, so that R·V is near 1 and the highlight is strong.
rt::LightSample randomSample(std::mt19937& rng, const Point& p) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  rt::LightSample s;
  s.valid = rng() % 6 != 0;
  s.toLight = randomUnit(rng);
  if (rng() % 4 == 0) s.toLight = glm::normalize(rt::shade::reflect(-p.toViewer, p.ns));
  if (rng() % 5 == 0) s.toLight = glm::normalize(p.toViewer + 1e-3f * randomUnit(rng));
  s.attenuation = rng() % 3 == 0 ? 1.0f : u(rng);
  s.intensity = vec3(u(rng), u(rng), u(rng)) * 3.0f;
  const unsigned v = rng() % 4;  // blocked, partly through glass, a channel blocked, or clear
  s.visibility = v == 0   ? vec3(0.0f)
                 : v == 1 ? vec3(0.3f, 0.6f, 0.9f)
                 : v == 2 ? vec3(0.0f, 1.0f, 0.0f)
                          : vec3(1.0f);
  return s;
}

}  // namespace

// With and without flush-to-zero and denormals-are-zero (the renderer traces with both on).
class DirectLightLanes : public ::testing::TestWithParam<std::tuple<bool, rt::SpecularModel>> {
 protected:
  void SetUp() override {
    ftz_ = _MM_GET_FLUSH_ZERO_MODE();
    daz_ = _MM_GET_DENORMALS_ZERO_MODE();
    const bool flush = std::get<0>(GetParam());
    _MM_SET_FLUSH_ZERO_MODE(flush ? _MM_FLUSH_ZERO_ON : _MM_FLUSH_ZERO_OFF);
    _MM_SET_DENORMALS_ZERO_MODE(flush ? _MM_DENORMALS_ZERO_ON : _MM_DENORMALS_ZERO_OFF);
  }
  void TearDown() override {
    _MM_SET_FLUSH_ZERO_MODE(ftz_);
    _MM_SET_DENORMALS_ZERO_MODE(daz_);
  }
  unsigned ftz_ = 0, daz_ = 0;
};

INSTANTIATE_TEST_SUITE_P(Modes, DirectLightLanes,
                         ::testing::Combine(::testing::Values(false, true),
                                            ::testing::Values(rt::SpecularModel::Phong,
                                                              rt::SpecularModel::Blinn)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) ? "Flushed" : "Kept") +
                                  (std::get<1>(info.param) == rt::SpecularModel::Phong ? "Phong"
                                                                                       : "Blinn");
                         });

TEST_P(DirectLightLanes, EveryLaneSumsTheScalarTermsBits) {
  const rt::SpecularModel model = std::get<1>(GetParam());
  std::mt19937 rng(20261225);
  const vec3 ambient(0.1f, 0.05f, 0.2f);
  constexpr int kLights = 3;
  size_t added = 0, highlights = 0, skipped = 0;
  for (int round = 0; round < 6000; ++round) {
    Point points[rt::kFloatLanes];
    rt::DirectPointBlock block{};
    alignas(32) float sum[3][rt::kFloatLanes];
    vec3 expected[rt::kFloatLanes];
    for (int k = 0; k < rt::kFloatLanes; ++k) {
      points[k] = randomPoint(rng);
      rt::setDirectPointLane(block, k, points[k].ns, points[k].toViewer, points[k].sm);
      expected[k] = points[k].sm.ke + points[k].sm.ka * ambient;
      for (int c = 0; c < 3; ++c) sum[c][k] = expected[k][c];
    }
    for (int l = 0; l < kLights; ++l) {
      rt::DirectSampleBlock samples{};
      for (int k = 0; k < rt::kFloatLanes; ++k) {
        const rt::LightSample s = randomSample(rng, points[k]);
        if (!s.valid) continue;
        rt::setDirectSampleLane(samples, k, s);
        rt::setVisibilityLane(samples, k, s.visibility);
        if (rt::isBlack(s.visibility)) {
          ++skipped;
          continue;
        }
        const rt::Color term =
            rt::directTerm(points[k].ns, points[k].toViewer, points[k].sm, s, model);
        expected[k] += term;
        ++added;
        highlights +=
            term != rt::directTerm(points[k].ns, points[k].toViewer,
                                   rt::SurfaceMaterial{points[k].sm.kd, vec3(0.0f)}, s, model);
      }
      rt::addDirectLanes(block, samples, model, sum);
      for (int k = 0; k < rt::kFloatLanes; ++k)
        for (int c = 0; c < 3; ++c)
          ASSERT_TRUE(sameBits(sum[c][k], expected[k][c]))
              << "round " << round << " light " << l << " lane " << k << " channel " << c << ": "
              << sum[c][k] << " against " << expected[k][c];
    }
  }
  // Terms added, with and without a specular part, and black samples skipped.
  EXPECT_GT(added, 60000u);
  EXPECT_GT(highlights, 10000u);
  EXPECT_GT(skipped, 20000u);
}

// The batch path fills a light's sample block from sampleLightLanes' output on the lit lanes
// (setDirectSampleLanes): each lit lane as one sample set from lightSampleLane would be, every
// other lane left untraced as the zeroed block had it.
TEST(DirectLightLanes, LitLanesOfALightSampleBlockBecomeTracedSamples) {
  std::mt19937 rng(20261227);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int round = 0; round < 2000; ++round) {
    rt::LightSampleBlock block;
    for (int k = 0; k < rt::kFloatLanes; ++k) {
      for (int c = 0; c < 3; ++c) {
        block.toLight[c][k] = u(rng);
        block.origin[c][k] = u(rng);
        block.toTarget[c][k] = u(rng);
      }
      block.attenuation[k] = u(rng);
    }
    const unsigned lit = unsigned(rng()) & 0xffu;
    const rt::Color intensity(u(rng), u(rng), u(rng));
    rt::DirectSampleBlock got{}, expected{};
    rt::setDirectSampleLanes(got, block, lit, intensity);
    for (int k = 0; k < rt::kFloatLanes; ++k) {
      if (!((lit >> k) & 1u)) continue;
      rt::LightSample s;
      rt::lightSampleLane(block, k, true, intensity, s);
      rt::setDirectSampleLane(expected, k, s);
    }
    for (int k = 0; k < rt::kFloatLanes; ++k) {
      ASSERT_EQ(got.traced[k], (lit >> k) & 1u ? 1.0f : 0.0f) << "round " << round;
      if (!((lit >> k) & 1u)) continue;
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(sameBits(got.toLight[c][k], expected.toLight[c][k]));
        ASSERT_TRUE(sameBits(got.intensity[c][k], expected.intensity[c][k]));
      }
      ASSERT_TRUE(sameBits(got.attenuation[k], expected.attenuation[k]));
    }
  }
}
