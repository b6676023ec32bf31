// Fresnel reflectance against closed forms and against transmittance computed independently in
// double.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "fresnel.h"

using glm::vec3;
namespace shade = rt::shade;

namespace {
constexpr double kPi = std::numbers::pi;
double radians(double degrees) { return degrees * kPi / 180.0; }

// Unpolarised transmittance from the amplitude transmission coefficients t_s and t_p; 0 under
// total internal reflection. Deliberately never touches 1 − R, so it can check the header's R.
double transmittance(double cosI, double etaI, double etaT) {
  const double sinT = etaI / etaT * std::sqrt(1.0 - cosI * cosI);
  if (sinT >= 1.0) return 0.0;
  const double cosT = std::sqrt(1.0 - sinT * sinT);
  const double ts = 2.0 * etaI * cosI / (etaI * cosI + etaT * cosT);
  const double tp = 2.0 * etaI * cosI / (etaT * cosI + etaI * cosT);
  const double flux = (etaT * cosT) / (etaI * cosI);  // beam cross-section and speed change
  return 0.5 * (flux * ts * ts + flux * tp * tp);
}

struct Interface {
  float etaI, etaT;
};
constexpr Interface kEntering{1.0f, 1.5f};
constexpr Interface kLeaving{1.5f, 1.0f};
}  // namespace

TEST(Fresnel, NormalIncidenceIsTheSquaredIndexContrast) {
  const double eta = 1.5;
  const double expected = std::pow((eta - 1.0) / (eta + 1.0), 2.0);  // 0.04
  for (const Interface& side : {kEntering, kLeaving}) {
    EXPECT_NEAR(shade::fresnelExact(1.0f, side.etaI, side.etaT), expected, 1e-7) << side.etaI;
    EXPECT_NEAR(shade::fresnelSchlick(1.0f, side.etaI, side.etaT), expected, 1e-7) << side.etaI;
    const shade::FresnelTerms sp = shade::fresnelSP(1.0f, side.etaI, side.etaT);
    EXPECT_NEAR(sp.rs, expected, 1e-7);  // s and p are indistinguishable head-on
    EXPECT_NEAR(sp.rp, expected, 1e-7);
  }
}

TEST(Fresnel, BrewsterAngleExtinguishesThePPolarisation) {
  for (const Interface& side : {kEntering, kLeaving}) {
    const double thetaB = std::atan(double(side.etaT) / side.etaI);
    const shade::FresnelTerms sp = shade::fresnelSP(float(std::cos(thetaB)), side.etaI, side.etaT);
    EXPECT_NEAR(sp.rp, 0.0f, 1e-6f) << side.etaI;
    EXPECT_GT(sp.rs, 0.0f);
    // At Brewster θ_i + θ_t = 90°, so R_s = sin²(θ_i − θ_t)/sin²(θ_i + θ_t) = sin²(θ_i − θ_t).
    const double thetaT = kPi / 2 - thetaB;
    EXPECT_NEAR(sp.rs, std::pow(std::sin(thetaB - thetaT), 2.0), 1e-6) << side.etaI;
  }
}

TEST(Fresnel, ReflectancePlusTransmittanceIsOneOverASweep) {
  for (const Interface& side : {kEntering, kLeaving}) {
    for (int i = 0; i < 900; ++i) {
      const double degrees = i / 10.0;  // 0° to 89.9°
      const float cosI = float(std::cos(radians(degrees)));
      const double r = shade::fresnelExact(cosI, side.etaI, side.etaT);
      // Same float cosine on both sides, so only the header's arithmetic is under test.
      EXPECT_NEAR(1.0 - r, transmittance(cosI, side.etaI, side.etaT), 1e-6)
          << side.etaI << " -> " << side.etaT << " at " << degrees << " deg";
    }
  }
}

TEST(Fresnel, TotalInternalReflectionIsExactlyOne) {
  const double critical = std::asin(1.0 / 1.5) * 180.0 / kPi;  // 41.81°
  for (double degrees = critical + 0.01; degrees <= 90.0; degrees += 0.1) {
    const float cosI = float(std::cos(radians(degrees)));
    EXPECT_EQ(shade::fresnelExact(cosI, 1.5f, 1.0f), 1.0f) << degrees;
    EXPECT_EQ(shade::fresnelSchlick(cosI, 1.5f, 1.0f), 1.0f) << degrees;
  }
  // Just inside the critical angle light still gets through.
  EXPECT_LT(shade::fresnelExact(float(std::cos(radians(critical - 0.5))), 1.5f, 1.0f), 1.0f);
}

TEST(Fresnel, FiniteAtTheCriticalAngleGrazingAndMatchedIndices) {
  // sin θ_i = 1/η, as close to the critical angle as float gets.
  const float sinI = 1.0f / 1.5f;
  const float cosCritical = std::sqrt(1.0f - sinI * sinI);
  for (float cosI :
       {cosCritical, std::nextafter(cosCritical, 0.0f), std::nextafter(cosCritical, 1.0f)}) {
    const float exact = shade::fresnelExact(cosI, 1.5f, 1.0f);
    const float schlick = shade::fresnelSchlick(cosI, 1.5f, 1.0f);
    EXPECT_TRUE(std::isfinite(exact) && std::isfinite(schlick)) << cosI;
    // Past the float decision R is computed in double and rounded: r_s, r_p and their mean each
    // round once near 1 (≤ 6e-8), so 1 − R is the independent transmittance to within 2e-7.
    EXPECT_NEAR(exact, 1.0 - transmittance(cosI, 1.5, 1.0), 2e-7) << cosI;
    // Schlick takes cos θ_t = √(1 − η²(1 − cos²θ_i)) in float: the product carries ≤ 4 roundings
    // of u = 2^-24, so 1 − sin²θ_t ≤ 4u here, cos θ_t ≤ 2√u, and 1 − R ≤ 5(1 − R0)·2√u = 2.3e-3.
    const double r0 = 0.04, u = std::ldexp(1.0, -24);
    EXPECT_LE(schlick, 1.0f) << cosI;
    EXPECT_LE(1.0 - schlick, 5.0 * (1.0 - r0) * 2.0 * std::sqrt(u)) << cosI;
  }
  // One of the three lies short of the critical angle (R < 1 there): the bounds above see a value.
  EXPECT_LT(shade::fresnelExact(std::nextafter(cosCritical, 1.0f), 1.5f, 1.0f), 1.0f);
  // Grazing: everything reflects, from either side.
  for (const Interface& side : {kEntering, kLeaving}) {
    EXPECT_EQ(shade::fresnelExact(0.0f, side.etaI, side.etaT), 1.0f) << side.etaI;
    EXPECT_EQ(shade::fresnelSchlick(0.0f, side.etaI, side.etaT), 1.0f) << side.etaI;
    const shade::FresnelTerms sp = shade::fresnelSP(0.0f, side.etaI, side.etaT);
    EXPECT_EQ(sp.rs, 1.0f);
    EXPECT_EQ(sp.rp, 1.0f);
  }
  // Matched indices: no interface, so the exact curve reflects nothing away from grazing. Schlick
  // has R0 = 0 but keeps its (1 − cos)^5 term, a known shortcoming of the approximation.
  for (float cosI : {0.0f, 1e-6f, 0.3f, 1.0f}) {
    const float exact = shade::fresnelExact(cosI, 1.5f, 1.5f);
    const float schlick = shade::fresnelSchlick(cosI, 1.5f, 1.5f);
    EXPECT_TRUE(std::isfinite(exact) && std::isfinite(schlick)) << cosI;
    if (cosI >= 0.3f) {
      EXPECT_NEAR(exact, 0.0f, 1e-6f) << cosI;
    }
    EXPECT_NEAR(schlick, std::pow(1.0 - cosI, 5.0), 1e-6) << cosI;
  }
}

TEST(Fresnel, CosineIsClampedToTheUnitInterval) {
  EXPECT_EQ(shade::fresnelExact(1.2f, 1.0f, 1.5f), shade::fresnelExact(1.0f, 1.0f, 1.5f));
  EXPECT_EQ(shade::fresnelExact(-0.1f, 1.0f, 1.5f), shade::fresnelExact(0.0f, 1.0f, 1.5f));
  EXPECT_EQ(shade::fresnelSchlick(1.2f, 1.5f, 1.0f), shade::fresnelSchlick(1.0f, 1.5f, 1.0f));
  EXPECT_EQ(shade::fresnelSchlick(-0.1f, 1.0f, 1.5f), shade::fresnelSchlick(0.0f, 1.0f, 1.5f));
}

TEST(Fresnel, ReflectanceIsTheSameFromBothSidesOfTheInterface) {
  // Stokes reciprocity for the exact curve; Schlick's cos θ_t correction is built to share it.
  for (int i = 0; i < 90; ++i) {
    const double thetaI = radians(i);
    const double thetaT = std::asin(std::sin(thetaI) / 1.5);
    const float inside = float(std::cos(thetaT));
    const float outside = float(std::cos(thetaI));
    EXPECT_NEAR(shade::fresnelExact(inside, 1.5f, 1.0f), shade::fresnelExact(outside, 1.0f, 1.5f),
                1e-5f)
        << i << " deg";
    EXPECT_NEAR(shade::fresnelSchlick(inside, 1.5f, 1.0f),
                shade::fresnelSchlick(outside, 1.0f, 1.5f), 1e-5f)
        << i << " deg";
  }
}

TEST(Fresnel, SchlickLargestRelativeErrorIsAboutTwentyThreePercent) {
  double worst = 0.0, worstDegrees = 0.0;
  for (int i = 0; i <= 9000; ++i) {
    const double degrees = i / 100.0;  // 0° to 90°
    const float cosI = float(std::cos(radians(degrees)));
    const double exact = shade::fresnelExact(cosI, 1.0f, 1.5f);
    const double error = std::abs(shade::fresnelSchlick(cosI, 1.0f, 1.5f) - exact) / exact;
    if (error > worst) {
      worst = error;
      worstDegrees = degrees;
    }
  }
  std::printf("Schlick vs exact, 1 -> 1.5: max relative error %.4f%% at %.2f deg\n", 100.0 * worst,
              worstDegrees);
  EXPECT_GT(worst, 0.20);
  EXPECT_LT(worst, 0.26);
  EXPECT_GT(worstDegrees, 50.0);
  EXPECT_LT(worstDegrees, 62.0);
}

TEST(Fresnel, ModelSelectsTheReflectance) {
  const float cosI = 0.6f;
  EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::Exact, cosI, 1.0f, 1.5f),
            shade::fresnelExact(cosI, 1.0f, 1.5f));
  EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::Schlick, cosI, 1.0f, 1.5f),
            shade::fresnelSchlick(cosI, 1.0f, 1.5f));
  // None is the classic split: 0 unless refract() finds total internal reflection, then 1.
  EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::None, cosI, 1.0f, 1.5f), 0.0f);
  // 53° > 41.8°
  EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::None, cosI, 1.5f, 1.0f), 1.0f);
  EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::None, 0.9f, 1.5f, 1.0f), 0.0f);
  for (float c : {0.2f, 0.6f, 0.74f, 0.75f, 0.9f}) {
    const glm::vec3 d(std::sqrt(1.0f - c * c), -c, 0.0f);
    const bool tir = !shade::refract(glm::dvec3(d), glm::dvec3(0, 1, 0), 1.5).has_value();
    EXPECT_EQ(shade::fresnelReflectance(shade::FresnelModel::None, c, 1.5f, 1.0f),
              tir ? 1.0f : 0.0f)
        << c;
  }
}

TEST(FresnelWeights, EndpointsReproduceTheClassicSplit) {
  const vec3 kr(0.1f, 0.2f, 0.3f), kt(0.5f, 0.4f, 0.3f);
  const auto tir = shade::fresnelWeights(kr, kt, 1.0f);
  EXPECT_EQ(tir.reflect, kr + kt);
  EXPECT_EQ(tir.transmit, vec3(0.0f));
  const auto none = shade::fresnelWeights(kr, kt, 0.0f);
  EXPECT_EQ(none.reflect, kr);
  EXPECT_EQ(none.transmit, kt);
}

TEST(FresnelWeights, ConservesTheTotalWeight) {
  const vec3 kr(0.1f, 0.2f, 0.3f), kt(0.5f, 0.4f, 0.3f);
  for (float r : {0.0f, 0.04f, 0.25f, 0.5f, 0.9f, 1.0f}) {
    const auto w = shade::fresnelWeights(kr, kt, r);
    const vec3 total = w.reflect + w.transmit;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(total[c], kr[c] + kt[c], 1e-6f) << r << " channel " << c;
    EXPECT_NEAR(w.transmit.x, kt.x * (1.0f - r), 1e-7f) << r;  // the transmitted share is 1 − R
  }
}
