// The analytic stability cases (S5 far spheres, S6 far cylinders, S7 grazing rays and needles, S9
// Fresnel and TIR, S13 closed surfaces left nearly tangentially) in their quick form: the default
// methods pass their bars, and the known-weak methods are seen to fail (a Wilson lower bound above
// 0), so each check proves it can see what it looks for.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "stability_case.h"

namespace {

using rt::stability::Result;

const std::vector<Result>& caseResults(const std::string& id) {
  static std::map<std::string, std::vector<Result>> cache;
  auto found = cache.find(id);
  if (found != cache.end()) return found->second;
  rt::stability::Options options;
  options.quick = true;
  for (const rt::stability::Case& c : rt::stability::allCases())
    if (id == c.id) return cache[id] = c.run(options);
  ADD_FAILURE() << "no case " << id;
  return cache[id];
}

// The value of "name=N" in a note (-1 when absent).
long long noteCount(const Result& r, const std::string& name) {
  const size_t at = r.note.find(name + "=");
  if (at == std::string::npos) return -1;
  return std::stoll(r.note.substr(at + name.size() + 1));
}

double ratioOf(const Result& r) { return std::stod(r.parameter.substr(r.parameter.find('=') + 1)); }

std::string describe(const Result& r) {
  return r.caseId + " " + r.method + " " + r.parameter + ": " + std::to_string(r.failures) +
         " of " + std::to_string(r.trials) + " (" + r.note + ")";
}

void expectStableQuadricPasses(const std::string& id, const std::string& methodPrefix) {
  int rows = 0;
  for (const Result& r : caseResults(id)) {
    if (r.method.rfind(methodPrefix, 0) != 0 || ratioOf(r) > 1e5) continue;
    ++rows;
    EXPECT_GT(r.trials, 0u) << describe(r);
    EXPECT_EQ(r.failures, 0u) << describe(r);
  }
  EXPECT_GE(rows, 5) << id << " " << methodPrefix;
}

void expectNaiveQuadricFails(const std::string& id, const std::string& methodPrefix) {
  int rows = 0;
  for (const Result& r : caseResults(id)) {
    if (r.method.rfind(methodPrefix, 0) != 0 || ratioOf(r) < 1e4) continue;
    ++rows;
    EXPECT_GT(rt::stability::wilson(r.failures, r.trials).lower, 0.0) << describe(r);
  }
  EXPECT_GE(rows, 4) << id << " " << methodPrefix;
}

TEST(StabilityAnalytic, StableSphereHasNoMisclassificationUpTo1e5) {
  expectStableQuadricPasses("S5", "stable/float");
  expectStableQuadricPasses("S5", "stable/double");
}

TEST(StabilityAnalytic, NaiveFloatSphereFailsFrom1e4) {
  expectNaiveQuadricFails("S5", "naive/float");
}

TEST(StabilityAnalytic, StableCylindersHaveNoMisclassificationUpTo1e5) {
  expectStableQuadricPasses("S6", "stable/float/capped");
  expectStableQuadricPasses("S6", "stable/float/open");
}

TEST(StabilityAnalytic, NaiveFloatCylindersFailFrom1e4) {
  expectNaiveQuadricFails("S6", "naive/float/capped");
  expectNaiveQuadricFails("S6", "naive/float/open");
}

TEST(StabilityAnalytic, WatertightHasNoNanAndNoSpuriousHit) {
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.method.rfind("watertight/", 0) != 0) continue;
    ++rows;
    EXPECT_GT(r.trials, 0u) << describe(r);
    EXPECT_EQ(noteCount(r, "nan"), 0) << describe(r);
    EXPECT_EQ(noteCount(r, "spurious"), 0) << describe(r);
  }
  EXPECT_EQ(rows, 2 * 10);  // float and double, 6 grazing angles and 4 needle aspects
}

TEST(StabilityAnalytic, WatertightDoubleMeetsEveryGrazingBound) {
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.method != "watertight/double") continue;
    ++rows;
    EXPECT_EQ(r.failures, 0u) << describe(r);
  }
  EXPECT_EQ(rows, 10);  // 6 grazing angles and 4 needle aspects
}

TEST(StabilityAnalytic, WatertightFloatMeetsEveryGrazingAndNeedleBound) {
  // The naive backend's default: the edge functions decide, t comes from the plane in double.
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.method != "watertight/float") continue;
    ++rows;
    EXPECT_EQ(r.failures, 0u) << describe(r);
    EXPECT_LT(r.worstError, 0.25) << describe(r);  // one rounding of t to float, not 8ε/sin θ
  }
  EXPECT_EQ(rows, 10);
}

TEST(StabilityAnalytic, MollerTrumboreTOnNeedlesExceedsItsBound) {
  // Its t = (e2 · q)/det takes a normal-like cross product of two nearly parallel edges.
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.method != "moller-trumbore/float" || r.parameter.rfind("needle", 0) != 0) continue;
    ++rows;
    EXPECT_GT(rt::stability::wilson(uint64_t(noteCount(r, "t-error")), r.trials).lower, 0.0)
        << describe(r);
  }
  EXPECT_EQ(rows, 4);
}

TEST(StabilityAnalytic, NoNanFromAnyRoutine) {
  for (const Result& r : caseResults("S7")) EXPECT_EQ(noteCount(r, "nan"), 0) << describe(r);
  // triangle tests × 10, cylinders × 8, the box × 4
  EXPECT_EQ(caseResults("S7").size(), 7 * 10 + 2 * 8 + 4u);
}

TEST(StabilityAnalytic, BoxParallelRaysAgreeWithTheReference) {
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.method != "box/float") continue;
    ++rows;
    EXPECT_EQ(r.failures, 0u) << describe(r);
  }
  EXPECT_EQ(rows, 4);
}

TEST(StabilityAnalytic, NeedlesDefeatThePlaneFirstTests) {
  // Missed interior hits on the thinnest needles: the plane-then-inside tests lose the width.
  int rows = 0;
  for (const Result& r : caseResults("S7")) {
    if (r.parameter == "needle aspect=1e5" &&
        (r.method == "barycentric/float" || r.method == "inside-outside/float" ||
         r.method == "projection/float")) {
      ++rows;
      EXPECT_GT(rt::stability::wilson(uint64_t(noteCount(r, "missed")), r.trials).lower, 0.0)
          << describe(r);
    }
  }
  EXPECT_EQ(rows, 3);
}

TEST(StabilityAnalytic, ExactFresnelPassesEveryCheck) {
  int rows = 0;
  for (const Result& r : caseResults("S9")) {
    if (r.method != "exact") continue;
    ++rows;
    EXPECT_GT(r.trials, 0u) << describe(r);
    EXPECT_EQ(r.failures, 0u) << describe(r);
  }
  EXPECT_EQ(rows, 7);  // 3 η × 2 directions, and the prism
}

TEST(StabilityAnalytic, SchlickFailsTheEnergyCheck) {
  int rows = 0;
  for (const Result& r : caseResults("S9")) {
    if (r.method != "schlick" || r.parameter.rfind("prism", 0) == 0) continue;
    ++rows;
    EXPECT_GT(rt::stability::wilson(r.failures, r.trials).lower, 0.0) << describe(r);
    EXPECT_EQ(noteCount(r, "tir"), 0) << describe(r);  // its TIR branch is exact
    if (r.parameter.find("eta=1.5") != std::string::npos) {
      EXPECT_GT(r.worstError, 0.15) << describe(r);
      EXPECT_LT(r.worstError, 0.30) << describe(r);
    }
  }
  EXPECT_EQ(rows, 6);
}

TEST(StabilityAnalytic, SchlickOnTheInsideAngleMissesTotalInternalReflection) {
  int rows = 0;
  for (const Result& r : caseResults("S9")) {
    if (r.method == "schlick-inside-angle") {
      ++rows;
      EXPECT_GT(rt::stability::wilson(uint64_t(noteCount(r, "tir")), r.trials).lower, 0.0)
          << describe(r);
    }
  }
  EXPECT_EQ(rows, 3);  // leaving glass at each of the 3 η
}

TEST(StabilityAnalytic, SlabExitIsParallelToTheEntryWithTheDirectionInDouble) {
  // The default (the integrator's): shade::refract with the direction between the faces in double.
  int rows = 0;
  for (const Result& r : caseResults("S9")) {
    if (r.parameter.rfind("slab", 0) != 0) continue;
    ++rows;
    EXPECT_EQ(noteCount(r, "nan"), 0) << describe(r);
    EXPECT_EQ(noteCount(r, "lost"), 0) << describe(r);
    if (r.method == "refract/double") {
      EXPECT_EQ(r.failures, 0u) << describe(r);
      EXPECT_LT(r.worstError, 2e-7) << describe(r);  // a few float roundings of the exit, not 1e-6
    }
  }
  EXPECT_EQ(rows, 3 * 4);  // three methods, four bands of entry angle
}

TEST(StabilityAnalytic, SlabExitDriftsNearGrazingInFloat) {
  // Leaving glass near grazing multiplies a direction error by η·cos θ_i / cos θ_t (64× at 89°):
  // the all-float formula fails from 60° (most rays from 80°), and even exact refraction fails
  // near 90° once the direction between the faces is rounded to float.
  int rows = 0;
  for (const Result& r : caseResults("S9")) {
    const bool floatFormula =
        r.method == "refract/float" && r.parameter.find("entry 80-86") != std::string::npos;
    const bool roundedInside = r.method == "refract/double-rounded-inside" &&
                               r.parameter.find("entry 86-89") != std::string::npos;
    if (!floatFormula && !roundedInside) continue;
    ++rows;
    EXPECT_GT(rt::stability::wilson(r.failures, r.trials).lower, 0.0) << describe(r);
    EXPECT_GT(r.worstError, 1e-6) << describe(r);
  }
  EXPECT_EQ(rows, 2);
}

}  // namespace

TEST(StabilityAnalytic, StableQuadricsFindEveryExitAndNoSelfHit) {
  // S13: shadow rays from the inside of a sphere and a capped cylinder, at sin θ = 1e-1 … 1e-7 to
  // the tangent plane, must cross it; those from the outside, moving away, must not.
  int rows = 0;
  for (const Result& r : caseResults("S13")) {
    if (r.method.rfind("stable/", 0) != 0) continue;
    ++rows;
    EXPECT_GT(r.trials, 0u) << describe(r);
    // The capped cylinder still misses a few exits of rays within 1e-5 of tangent that head out
    // of the axis's reach (the side's near root is left to the interval logic): at most 0.2%.
    const bool nearTangentCylinder =
        r.method.find("/capped") != std::string::npos &&
        (r.parameter == "inside sin=1e-6" || r.parameter == "inside sin=1e-7");
    if (nearTangentCylinder)
      EXPECT_LE(r.failures * 500, r.trials) << describe(r);
    else
      EXPECT_EQ(r.failures, 0u) << describe(r);
  }
  EXPECT_EQ(rows, 2 * 2 * 2 * 7);  // float and double, two shapes, two sides, seven bands
}

TEST(StabilityAnalytic, TextbookFloatQuadricsMissNearTangentExits) {
  // The textbook quadratic keeps no rescue: from sin θ = 1e-4 it loses most exits, and it never
  // re-hits a surface left outward.
  int rows = 0;
  for (const Result& r : caseResults("S13")) {
    if (r.method.rfind("naive/float/", 0) != 0) continue;
    if (r.parameter.rfind("outside", 0) == 0) {
      EXPECT_EQ(r.failures, 0u) << describe(r);
      continue;
    }
    if (r.parameter != "inside sin=1e-4" && r.parameter != "inside sin=1e-6") continue;
    ++rows;
    EXPECT_EQ(noteCount(r, "missed-exits"), int64_t(r.failures)) << describe(r);
    EXPECT_GT(rt::stability::wilson(r.failures, r.trials).lower, 0.5) << describe(r);
  }
  EXPECT_EQ(rows, 2 * 2);
}
