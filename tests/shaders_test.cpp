// Shading models against values computed by hand.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "attenuation.h"
#include "fresnel.h"
#include "phong.h"
#include "refraction.h"

using glm::vec3;
namespace shade = rt::shade;

namespace {
constexpr float kPi = std::numbers::pi_v<float>;
vec3 unit(float degreesFromNormal, float azimuthSign = 1.0f) {
  const float a = degreesFromNormal * kPi / 180.0f;
  return vec3(azimuthSign * std::sin(a), std::cos(a), 0.0f);  // normal is +y
}
}  // namespace

TEST(Phong, LambertIsCosineClampedAtZero) {
  const vec3 n(0, 1, 0);
  EXPECT_NEAR(shade::lambert(n, unit(60)), 0.5f, 1e-6f);
  EXPECT_EQ(shade::lambert(n, unit(120)), 0.0f);
}

TEST(Phong, SpecularPeaksInTheMirrorDirection) {
  const vec3 n(0, 1, 0);
  // Light at 30° on one side, viewer at 30° on the other: R·V = 1.
  EXPECT_NEAR(shade::phongSpecular(n, unit(30), unit(30, -1), 32.0f), 1.0f, 1e-5f);
  // Viewer at 40°: R·V = cos 10°, so the term is cos(10°)^8.
  const float expected = std::pow(std::cos(10.0f * kPi / 180.0f), 8.0f);
  EXPECT_NEAR(shade::phongSpecular(n, unit(30), unit(40, -1), 8.0f), expected, 1e-5f);
  // Light below the surface gives nothing.
  EXPECT_EQ(shade::phongSpecular(n, unit(100), unit(80, -1), 8.0f), 0.0f);
}

TEST(Phong, BlinnUsesTheHalfVector) {
  const vec3 n(0, 1, 0);
  // Light at 30°, viewer at 50° on the other side: H lies 10° from N, so (N·H)^n = cos(10°)^n.
  const float expected = std::pow(std::cos(10.0f * kPi / 180.0f), 16.0f);
  EXPECT_NEAR(shade::blinnSpecular(n, unit(30), unit(50, -1), 16.0f), expected, 1e-5f);
  // Same directions under Phong: R·V = cos 20°, a narrower lobe at the same exponent.
  EXPECT_NEAR(shade::phongSpecular(n, unit(30), unit(50, -1), 16.0f),
              std::pow(std::cos(20.0f * kPi / 180.0f), 16.0f), 1e-5f);
}

TEST(Attenuation, InverseQuadraticClampedToOne) {
  EXPECT_FLOAT_EQ(shade::lightAttenuation(vec3(1, 0, 0), 10.0f), 1.0f);
  EXPECT_FLOAT_EQ(shade::lightAttenuation(vec3(1, 0.5f, 0.25f), 2.0f), 1.0f / 3.0f);  // 1 + 1 + 1
  EXPECT_FLOAT_EQ(shade::lightAttenuation(vec3(0, 0, 1), 4.0f), 1.0f / 16.0f);
  EXPECT_FLOAT_EQ(shade::lightAttenuation(vec3(0, 0, 1), 0.5f), 1.0f);  // 1/0.25 clamped
}

TEST(Refraction, SnellHoldsOverASweep) {
  const vec3 n(0, 1, 0);
  for (float etaI : {1.0f, 1.5f}) {
    const float etaT = etaI == 1.0f ? 1.5f : 1.0f;
    const float critical = etaI > etaT ? std::asin(etaT / etaI) : kPi / 2;
    for (int i = 0; i < 900; ++i) {
      const float theta = (float(i) / 10.0f) * kPi / 180.0f;  // 0° to 89.9°
      const vec3 d(std::sin(theta), -std::cos(theta), 0.0f);
      const auto t = shade::refract(glm::dvec3(d), glm::dvec3(n), double(etaI) / double(etaT));
      if (theta > critical + 1e-6f) {
        EXPECT_FALSE(t.has_value()) << "theta " << theta;
        continue;
      }
      if (theta < critical - 1e-6f) {
        ASSERT_TRUE(t.has_value()) << "theta " << theta;
        const float sinT = std::sqrt(t->x * t->x + t->z * t->z);
        EXPECT_LE(std::abs(etaI * std::sin(theta) - etaT * sinT), 1e-6f) << "theta " << theta;
        EXPECT_LT(t->y, 0.0f);  // continues through the surface
        EXPECT_NEAR(glm::length(*t), 1.0f, 1e-6f);
      }
    }
  }
}

TEST(Refraction, NoNanAroundTheCriticalAngle) {
  const vec3 n(0, 1, 0);
  const float eta = 1.5f;
  // Sweep sin θ_i over 64 floats either side of 1/η: each gives either no ray (total internal
  // reflection) or a finite, unit, near-grazing one, and both outcomes occur.
  int refracted = 0, reflected = 0;
  float sinI = 1.0f / eta;
  for (int i = 0; i < 64; ++i) sinI = std::nextafter(sinI, 0.0f);
  for (int i = 0; i < 129; ++i, sinI = std::nextafter(sinI, 1.0f)) {
    const vec3 d(sinI, -std::sqrt(1.0f - sinI * sinI), 0.0f);
    const auto t = shade::refract(glm::dvec3(d), glm::dvec3(n), double(eta));
    if (!t) {
      ++reflected;
      continue;
    }
    ++refracted;
    ASSERT_TRUE(std::isfinite(t->x) && std::isfinite(t->y) && std::isfinite(t->z))
        << "sin " << sinI;
    EXPECT_NEAR(glm::length(*t), 1.0f, 1e-6f);
    // Grazing: 64 ULP (3.8e-6) below the critical sine, cos θ_t = √(2η·sin θ_c·Δ) ≈ 3.4e-3.
    EXPECT_LT(std::abs(t->y), 4e-3f);
  }
  EXPECT_GT(refracted, 0);
  EXPECT_GT(reflected, 0);
}

TEST(Refraction, TotalInternalReflectionMovesTheTransmittedWeightToReflection) {
  const vec3 kr(0.1f, 0.2f, 0.3f), kt(0.5f, 0.4f, 0.3f);
  const auto tir = shade::fresnelWeights(kr, kt, 1.0f);  // R = 1 past the critical angle
  EXPECT_EQ(tir.reflect, kr + kt);
  EXPECT_EQ(tir.transmit, vec3(0.0f));
  const auto normal = shade::fresnelWeights(kr, kt, 0.0f);  // R = 0 without Fresnel
  EXPECT_EQ(normal.reflect, kr);
  EXPECT_EQ(normal.transmit, kt);
}

TEST(Reflection, LawOfReflection) {
  const vec3 n(0, 1, 0);
  const vec3 d = glm::normalize(vec3(1, -2, 0.5f));
  const vec3 r = shade::reflect(d, n);
  EXPECT_FLOAT_EQ(r.x, d.x);
  EXPECT_FLOAT_EQ(r.y, -d.y);
  EXPECT_FLOAT_EQ(r.z, d.z);
}
