// Dielectric Fresnel reflectance for unpolarised light, and the secondary-ray split it implies.
#pragma once

#include <algorithm>
#include <cmath>

#include "refraction.h"

namespace rt::shade {

// Reflectances (squared amplitude coefficients) for s- and p-polarised light.
struct FresnelTerms {
  float rs;
  float rp;
};

enum class FresnelModel { None, Exact, Schlick };

// sin²θ_t by Snell's law in float. refract() decides total internal reflection in double, from
// the integrator's double direction, so the two can disagree on a direction or two at the
// critical angle: where refract() finds it, the integrator takes R = 1; where only this does,
// R = 1 sends the whole transmitted weight to the reflection. Either way no ray is lost and none
// is spawned past the critical angle (stability case S9 sweeps it).
inline float sinSquaredTransmitted(float cosThetaI, float eta) {
  return eta * eta * std::max(0.0f, 1.0f - cosThetaI * cosThetaI);
}

// R_s and R_p from the Fresnel equations; both exactly 1 once sin θ_t ≥ 1 (total internal
// reflection).
inline FresnelTerms fresnelSP(float cosThetaI, float etaI, float etaT) {
  const float cosI = std::clamp(cosThetaI, 0.0f, 1.0f);
  // Decided in float; see sinSquaredTransmitted for how this meets refract()'s decision.
  if (sinSquaredTransmitted(cosI, etaI / etaT) >= 1.0f) return {1.0f, 1.0f};
  // Double from here: cos²θ_t = 1 − η²sin²θ_i cancels near the critical angle, where float loses
  // ~1e-5 in R.
  const double c = cosI, ei = etaI, et = etaT;
  const double cos2T = 1.0 - (ei / et) * (ei / et) * (1.0 - c * c);
  if (cos2T <= 0.0) return {1.0f, 1.0f};  // the limit anyway; keeps both denominators positive
  const double cosT = std::sqrt(cos2T);
  const double rs = (ei * c - et * cosT) / (ei * c + et * cosT);
  const double rp = (et * c - ei * cosT) / (et * c + ei * cosT);
  return {float(rs * rs), float(rp * rp)};
}

// Unpolarised reflectance: the mean of the s and p reflectances.
inline float fresnelExact(float cosThetaI, float etaI, float etaT) {
  const FresnelTerms t = fresnelSP(cosThetaI, etaI, etaT);
  return 0.5f * (t.rs + t.rp);
}

// Schlick's approximation; leaving the denser medium it uses cos θ_t, since the curve is only
// symmetric in the angle on the less dense side.
inline float fresnelSchlick(float cosThetaI, float etaI, float etaT) {
  float cosine = std::clamp(cosThetaI, 0.0f, 1.0f);
  if (etaI > etaT) {
    const float sin2T = sinSquaredTransmitted(cosine, etaI / etaT);
    if (sin2T >= 1.0f) return 1.0f;
    cosine = std::sqrt(1.0f - sin2T);
  }
  const float r = (etaI - etaT) / (etaI + etaT);
  const float r0 = r * r;
  const float m = 1.0f - cosine;
  return r0 + (1.0f - r0) * (m * m * m * m * m);
}

// Reflectance under the chosen model. None is Whitted's constant split: nothing moves to the
// reflected ray unless Snell's law finds total internal reflection (sin²θ_t > 1).
inline float fresnelReflectance(FresnelModel model, float cosThetaI, float etaI, float etaT) {
  switch (model) {
    case FresnelModel::Exact: return fresnelExact(cosThetaI, etaI, etaT);
    case FresnelModel::Schlick: return fresnelSchlick(cosThetaI, etaI, etaT);
    case FresnelModel::None: break;
  }
  return sinSquaredTransmitted(cosThetaI, etaI / etaT) > 1.0f ? 1.0f : 0.0f;
}

// Moves the fraction R of the transmitted weight to the reflected ray; R = 1 is Whitted's
// total internal reflection and R = 0 its ordinary split, and reflect + transmit stays kr + kt.
template <class Color>
SecondaryWeights<Color> fresnelWeights(const Color& kr, const Color& kt, float R) {
  return {kr + kt * R, kt * (1.0f - R)};
}

}  // namespace rt::shade
