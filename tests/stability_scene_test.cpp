// Stability cases S8, S10 and S11 in quick mode: what the renderer relies on passes (no NaN or Inf
// pixel, no hit on a dropped triangle, Embree and naive agree on degenerate input, the closed-form
// radiance within 1e-5, Embree robust agreeing with naive watertight away from edges), and Embree
// default is seen disagreeing with naive watertight away from edges.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stability_case.h"

namespace rt::stability {
std::vector<Result> runDegenerateInput(const Options&);
std::vector<Result> runAnalyticRadiance(const Options&);
std::vector<Result> runBackendAgreement(const Options&);
}  // namespace rt::stability

namespace {

using rt::stability::Result;

const std::vector<Result>& results(int which) {
  static const rt::stability::CaseFunction run[3] = {rt::stability::runDegenerateInput,
                                                     rt::stability::runAnalyticRadiance,
                                                     rt::stability::runBackendAgreement};
  static std::vector<Result> all[3];
  static bool done[3] = {};
  if (!done[which]) all[which] = run[which]({.quick = true}), done[which] = true;
  return all[which];
}

const Result& row(int which, const std::string& method, const std::string& parameter) {
  for (const Result& r : results(which))
    if (r.method == method && r.parameter == parameter) return r;
  static const Result none;
  ADD_FAILURE() << "no row " << method << " " << parameter;
  return none;
}

std::string show(const Result& r) {
  return r.caseId + " " + r.method + " " + r.parameter + ": " + std::to_string(r.failures) +
         " of " + std::to_string(r.trials) + " (" + r.note + ")";
}

TEST(StabilityDegenerate, RenderedImagesHaveNoNaNAndNoHitOnDroppedTriangles) {
  for (const char* method : {"embree", "naive/watertight", "naive/watertight/unfiltered"}) {
    const Result& image = row(0, method, "image");
    EXPECT_GT(image.trials, 0u) << show(image);
    EXPECT_EQ(image.failures, 0u) << show(image);
    const Result& dropped = row(0, method, "dropped-hits");
    EXPECT_EQ(dropped.failures, 0u) << show(dropped);
  }
}

TEST(StabilityDegenerate, BackendsAgreeAndTheWarningNamesTheCount) {
  const Result& agree = row(0, "embree", "hit-id-vs-naive");
  EXPECT_GT(agree.trials, 0u);
  EXPECT_EQ(agree.failures, 0u) << show(agree);
  const Result& warning = row(0, "removeInvalidTriangles", "warning");
  EXPECT_EQ(warning.failures, 0u) << show(warning);
  EXPECT_EQ(warning.worstError, 11.0) << show(warning);  // every degenerate triangle dropped
}

TEST(StabilityDegenerate, RoutinesReportNoNaN) {
  int hugeOrZero = 0, noDirection = 0;
  for (const Result& r : results(0)) {
    if ((r.parameter == "triangle=1e30" || r.parameter == "r=0/nan") &&
        r.method != "inside-outside/float") {
      ++hugeOrZero;
      // inside-outside overflows to NaN: a known weakness, below
      EXPECT_EQ(r.failures, 0u) << show(r);
    }
    if (r.parameter.rfind("d=", 0) == 0) {
      ++noDirection;
      EXPECT_EQ(r.failures, 0u) << show(r);  // no direction: no hit
    }
  }
  // five triangle tests at 1e30; sphere and cylinder, stable and naive, at r = 0
  EXPECT_EQ(hugeOrZero, 5 + 2);
  EXPECT_EQ(noDirection, 14 * 5);  // 14 routines × 5 zero or NaN directions
}

TEST(StabilityDegenerate, ZeroRadiusCylindersAreNeverHit) {
  for (const char* form : {"stable", "naive"})
    for (const char* p : {"r=0/open", "r=0/capped"}) {
      const Result& r = row(0, std::string("intersectCylinder/") + form, p);
      EXPECT_GT(r.trials, 0u);
      EXPECT_EQ(r.failures, 0u) << show(r);
    }
}

TEST(StabilityDegenerate, WeakSpotsAreSeen) {
  // Inside-outside overflows on a 1e30 vertex (∞ − ∞ in its cross products) and reports NaN.
  const Result& io = row(0, "inside-outside/float", "triangle=1e30");
  EXPECT_GT(rt::stability::wilson(io.failures, io.trials).lower, 0.0) << show(io);
}

TEST(StabilityRadiance, EveryPixelMatchesTheClosedForm) {
  ASSERT_FALSE(results(1).empty());
  uint64_t trials = 0;
  for (const Result& r : results(1)) {
    trials += r.trials;
    EXPECT_EQ(r.failures, 0u) << show(r) << ", worst " << r.worstError;
    EXPECT_LE(r.worstError, 1e-5) << show(r);
  }
  EXPECT_GT(trials, 1000u);
}

TEST(StabilityBackendAgreement, EmbreeAgreesWithWatertightAwayFromEdges) {
  // Away from edges (measured across the ray, where both tests decide) both Embree modes hit the
  // reference's triangle, at t within 1e-5.
  for (const char* method : {"embree-robust", "embree-default"}) {
    const Result& r = row(2, method, "vs-naive/watertight");
    ASSERT_GT(r.trials, 1000u);
    EXPECT_EQ(r.failures, 0u) << show(r);
    EXPECT_LE(r.worstError, 1e-5) << show(r);
  }
}

TEST(StabilityBackendAgreement, EdgeRaysDisagreeAndAreListed) {
  // The case sees what it exempts: rays within 2 ULP of an edge do land on the neighbour (or
  // slip through) in both modes, a few percent of them.
  for (const char* method : {"embree-robust/edge", "embree-default/edge"}) {
    const Result& r = row(2, method, "vs-naive/watertight");
    EXPECT_GT(rt::stability::wilson(r.failures, r.trials).lower, 0.01) << show(r);
  }
}

}  // namespace

TEST(StabilityBackendAgreement, WatertightNeverMissesAClosedMeshAimedAtItsInterior) {
  // Misses happen only for rays aimed at edges, which may lie on the silhouette.
  const Result& leaks = row(2, "naive/watertight/leaks", "closed-mesh interior-aimed");
  EXPECT_GT(leaks.trials, 1000u);
  EXPECT_EQ(leaks.failures, 0u) << show(leaks);
}
