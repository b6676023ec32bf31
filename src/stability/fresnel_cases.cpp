// Stability case S9: Fresnel and total internal reflection swept over the incidence angle, a glass
// slab that must leave rays parallel, and a prism that must reflect totally.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "fresnel.h"
#include "long_double_refs.h"
#include "refraction.h"
#include "stability_case.h"

namespace rt::stability {
namespace {

// ---------------------------------------------------------------------------------------------
// S9 reference: Fresnel transmittance from the amplitude transmission coefficients, in long double.

struct FresnelRef {
  bool tir = false;
  LD transmittance = 0;
};
FresnelRef fresnelRef(float cosThetaI, float etaI, float etaT) {
  const LD c = LD(cosThetaI), ei = LD(etaI), et = LD(etaT);
  const LD sin2T = (ei / et) * (ei / et) * (1 - c * c);
  if (sin2T >= 1) return {true, 0};
  if (c <= 0) return {false, 0};  // grazing incidence: nothing is transmitted
  const LD cosT = std::sqrt(1 - sin2T);
  const LD ts = 2 * ei * c / (ei * c + et * cosT);
  const LD tp = 2 * ei * c / (et * c + ei * cosT);
  return {false, (et * cosT) / (ei * c) * (ts * ts + tp * tp) / 2};
}

// Schlick on the incidence angle whichever side the ray is on (no switch to θ_t, no TIR branch).
float schlickInsideAngle(float cosThetaI, float etaI, float etaT) {
  const float r = (etaI - etaT) / (etaI + etaT), r0 = r * r, m = 1.0f - cosThetaI;
  return r0 + (1.0f - r0) * (m * m * m * m * m);
}

bool anyNan(const F3& v) { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }
bool anyNan(const D3& v) { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }

// The weak method for the slab: Snell's law worked in float on unit vectors,
// η·d + (η·cos θ_i − cos θ_t)·n normalised, with cos θ_t from 1 − η²(1 − cos²θ_i).
std::optional<F3> refractFloat(const F3& d, const F3& n, double etaRatio) {
  const float eta = float(etaRatio);
  const float cosI = -glm::dot(d, n);
  const float sin2T = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
  if (sin2T > 1.0f) return std::nullopt;
  const float cosT = std::sqrt(std::max(0.0f, 1.0f - sin2T));
  return glm::normalize(eta * d + (eta * cosI - cosT) * n);
}

// shade::refract (double) with its result rounded to float, as it would be if the direction
// between the faces were kept only in the float Ray.
std::optional<F3> refractRounded(const F3& d, const F3& n, double eta) {
  const std::optional<D3> t = shade::refract(widen(d), widen(n), eta);
  if (!t) return std::nullopt;
  return narrow(*t);
}

LD angleBetween(const F3& a, const F3& b) {
  const L3 al = widenL(a), bl = widenL(b);
  const L3 cr = glm::cross(al, bl);
  return std::atan2(std::sqrt(glm::dot(cr, cr)), glm::dot(al, bl));
}

const char* const kModels[] = {"exact", "schlick", "schlick-inside-angle"};

// R and the refracted ray over incidence angles for each η, both ways, each Fresnel model.
void fresnelSweep(uint64_t steps, std::vector<Result>& results) {
  const float etas[] = {1.333f, 1.5f, 2.4f};
  const char* etaNames[] = {"1.333", "1.5", "2.4"};
  for (int e = 0; e < 3; ++e) {
    for (int leaving = 0; leaving < 2; ++leaving) {
      const float etaI = leaving ? etas[e] : 1.0f, etaT = leaving ? 1.0f : etas[e];
      for (int model = 0; model < 3; ++model) {
        if (model == 2 && !leaving) continue;  // the same as Schlick on the way in
        uint64_t failures = 0, nans = 0, tirFailures = 0, sumFailures = 0, trials = 0;
        double worst = 0, worstSum = 0;
        for (uint64_t k = 0; k < steps; ++k) {
          const double theta = 0.5 * M_PI * double(k) / double(steps - 1);
          const float cosI = k == steps - 1 ? 0.0f : float(std::cos(theta));
          const float sinI = float(std::sin(theta));
          const F3 d(sinI, 0.0f, -cosI), n(0.0f, 0.0f, 1.0f);  // -dot(d, n) == cosI exactly
          const float R = model == 0   ? shade::fresnelExact(cosI, etaI, etaT)
                          : model == 1 ? shade::fresnelSchlick(cosI, etaI, etaT)
                                       : schlickInsideAngle(cosI, etaI, etaT);
          const std::optional<D3> refracted =
              shade::refract(widen(d), widen(n), double(etaI) / double(etaT));
          const FresnelRef ref = fresnelRef(cosI, etaI, etaT);
          const LD sin2T = LD(etaI / etaT) * LD(etaI / etaT) * (1 - LD(cosI) * LD(cosI));
          ++trials;
          bool fail = false;
          if (std::isnan(R) || (refracted && anyNan(*refracted))) {
            ++nans;
            fail = true;
          } else if (sin2T >= 1 + 1e-6L) {
            if (R != 1.0f || refracted) ++tirFailures, fail = true;
          } else if (sin2T <= 1 - 1e-6L) {
            if (!refracted) ++tirFailures, fail = true;
            const double sum = double(std::abs(LD(R) + ref.transmittance - 1));
            worstSum = std::max(worstSum, sum);
            const LD rRef = 1 - ref.transmittance;
            if (rRef > 0) worst = std::max(worst, double(std::abs(LD(R) - rRef) / rRef));
            if (sum > 1e-6) ++sumFailures, fail = true;
          }
          if (fail) ++failures;
        }
        char note[256];
        std::snprintf(
            note, sizeof note,
            "%s; nan=%llu tir=%llu sum=%llu; max |R+T-1| = %.3g; worstError = max |R-R_ref|/R_ref",
            leaving ? "leaving the denser medium" : "entering the denser medium",
            (unsigned long long)nans, (unsigned long long)tirFailures,
            (unsigned long long)sumFailures, worstSum);
        results.push_back({"S9", kModels[model],
                           std::string(leaving ? "leaving" : "entering") + " eta=" + etaNames[e],
                           failures, trials, worst, note});
      }
    }
  }
}

// Glass slab, η = 1.5: refract in through the top face (outward normal n), out through the
// bottom face (normal facing the ray: n again); the exit must be parallel to the entry. Three
// methods: the all-float formula; shade::refract with the direction between the faces rounded to
// float; and shade::refract carrying it in double, as the integrator does (the default).
void slabRefraction(const Options& options, uint64_t rays, std::vector<Result>& results) {
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 9);
  const float eta = 1.5f;
  const double bands[][2] = {{0, 60}, {60, 80}, {80, 86}, {86, 89}};
  const char* methods[] = {"refract/float", "refract/double-rounded-inside", "refract/double"};
  for (const auto& band : bands) {
    uint64_t failures[3] = {}, nans[3] = {}, lost[3] = {};
    double worst[3] = {};
    for (uint64_t i = 0; i < rays; ++i) {
      const D3 nD = rng.unitVector();
      const D3 tangent = rng.perpendicularTo(nD);
      const double angle = rng.uniform(band[0], band[1]) * M_PI / 180;
      const F3 n = narrow(nD);
      const F3 d = narrow(glm::normalize(std::sin(angle) * tangent - std::cos(angle) * nD));
      for (int m = 0; m < 3; ++m) {
        std::optional<F3> out;
        bool nan = false;
        if (m < 2) {
          const auto bend = m == 0 ? refractFloat : refractRounded;
          const std::optional<F3> inside = bend(d, n, 1.0 / double(eta));
          nan = inside && anyNan(*inside);
          if (inside && !nan) out = bend(*inside, n, double(eta));
        } else {
          const std::optional<D3> inside = shade::refract(widen(d), widen(n), 1.0 / double(eta));
          nan = inside && anyNan(*inside);
          if (inside && !nan) {
            const std::optional<D3> exit = shade::refract(*inside, widen(n), double(eta));
            if (exit) out = narrow(*exit);
          }
        }
        if (nan || (out && anyNan(*out))) {
          ++nans[m], ++failures[m];
          continue;
        }
        if (!out) {
          ++lost[m], ++failures[m];  // TIR on the way out cannot happen in exact arithmetic
          continue;
        }
        const double error = double(angleBetween(*out, d));
        worst[m] = std::max(worst[m], error);
        if (error > 1e-6) ++failures[m];
      }
    }
    char parameter[64];
    std::snprintf(parameter, sizeof parameter, "slab eta=1.5 entry %g-%g deg", band[0], band[1]);
    for (int m = 0; m < 3; ++m) {
      char note[200];
      std::snprintf(
          note, sizeof note,
          "exit direction more than 1e-6 rad from the entry; nan=%llu lost=%llu; worstError = max "
          "angle (rad)",
          (unsigned long long)nans[m], (unsigned long long)lost[m]);
      results.push_back({"S9", methods[m], parameter, failures[m], rays, worst[m], note});
    }
  }
}

// 45° prism, η = 1.5: rays enter a leg (normal (0, 0, 1) in the prism's frame) within ±4° of the
// normal, refract, and meet the hypotenuse (normal (−1, 0, 1)/√2 facing the ray) at 45° ± 2.7°,
// beyond the critical angle 41.8°: refract() must be empty and R = 1 under both models.
void prismTotalReflection(const Options& options, uint64_t rays, std::vector<Result>& results) {
  EngineRng rng(options.seed * 0x9E3779B97F4A7C15ull + 10);
  const float eta = 1.5f;
  uint64_t failures[2] = {0, 0};
  for (uint64_t i = 0; i < rays; ++i) {
    const Frame frame = randomFrame(rng);
    const double ax = rng.uniform(-4.0, 4.0) * M_PI / 180, ay = rng.uniform(-4.0, 4.0) * M_PI / 180;
    const F3 legNormal = narrow(frame.apply({0, 0, 1}));
    const F3 hypNormal = narrow(frame.apply(glm::normalize(D3(-1, 0, 1))));
    const F3 d = narrow(frame.apply(glm::normalize(D3(std::tan(ax), std::tan(ay), -1))));
    const std::optional<D3> inside = shade::refract(widen(d), widen(legNormal), 1.0 / double(eta));
    for (int model = 0; model < 2; ++model) {
      bool fail = !inside || anyNan(*inside);
      if (!fail) {
        const float cosH = -glm::dot(narrow(*inside), hypNormal);
        const float R = model == 0 ? shade::fresnelExact(cosH, eta, 1.0f)
                                   : shade::fresnelSchlick(cosH, eta, 1.0f);
        fail = R != 1.0f || shade::refract(*inside, widen(hypNormal), double(eta)).has_value() ||
               std::isnan(R);
      }
      if (fail) ++failures[model];
    }
  }
  for (int model = 0; model < 2; ++model)
    results.push_back({"S9", kModels[model], "prism 45deg eta=1.5", failures[model], rays, 0,
                       "no TIR at the hypotenuse (R != 1 or a transmitted ray) or NaN"});
}

}  // namespace

// S9. For η ∈ {1.333, 1.5, 2.4}, entering (η_i = 1, η_t = η) and leaving (η_i = η, η_t = 1),
// incidence angles θ = 90°·k/(N − 1), k = 0 … N − 1, cos θ rounded to float. Per angle: NaN in R
// or the refracted ray; past the critical angle (long double sin²θ_t ≥ 1 + 1e-6) R must be 1
// and refract() empty; below it (≤ 1 − 1e-6) refract() must give a ray and |R + T − 1| ≤ 1e-6, T
// from t_s, t_p. worstError: the largest |R − R_ref|/R_ref with R_ref = 1 − T. Then a glass slab
// (η = 1.5, entry angles uniform in bands, random normal; exit direction within 1e-6 rad of the
// entry) and a 45° prism (η = 1.5, rays entering a leg within ±4° of its normal: TIR at the
// hypotenuse).
std::vector<Result> runFresnelAndTir(const Options& options) {
  const uint64_t steps = options.quick ? 9001 : 900001;
  const uint64_t rays = options.quick ? 20000 : 1000000;
  std::vector<Result> results;
  fresnelSweep(steps, results);
  slabRefraction(options, rays, results);
  prismTotalReflection(options, rays, results);
  return results;
}

}  // namespace rt::stability
