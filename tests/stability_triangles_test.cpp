// Stability cases S1–S3 in quick mode: the watertight test passes every one, and the methods known
// to be weak are seen failing (each failure rate's 95% Wilson lower bound above 0).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stability_case.h"

namespace rt::stability {
std::vector<Result> runSharedEdges(const Options&);
std::vector<Result> runSharedVertices(const Options&);
std::vector<Result> runClosedMeshParity(const Options&);
}  // namespace rt::stability

namespace {

using rt::stability::Result;

// Each case runs once per process, and only when a test asks for it (ctest runs every test alone).
const std::vector<Result>& results(int which) {
  static const rt::stability::CaseFunction run[3] = {rt::stability::runSharedEdges,
                                                     rt::stability::runSharedVertices,
                                                     rt::stability::runClosedMeshParity};
  static std::vector<Result> all[3];
  static bool done[3] = {};
  if (!done[which]) all[which] = run[which]({.quick = true}), done[which] = true;
  return all[which];
}

std::vector<Result> rows(int which, const std::string& method) {
  std::vector<Result> out;
  for (const Result& r : results(which))
    if (r.method == method) out.push_back(r);
  return out;
}

const Result& row(int which, const std::string& method, const std::string& parameter) {
  for (const Result& r : results(which))
    if (r.method == method && r.parameter == parameter) return r;
  static const Result none;
  ADD_FAILURE() << "no row " << method << " " << parameter;
  return none;
}

double lower(const Result& r) { return rt::stability::wilson(r.failures, r.trials).lower; }

TEST(StabilityTriangles, WatertightFloatNeverLeaksAtASharedEdge) {
  const auto w = rows(0, "watertight/float");
  ASSERT_EQ(w.size(), 12u);  // three vertex layouts × four offsets
  for (const Result& r : w) {
    EXPECT_GE(r.trials, 60000u) << r.parameter;
    EXPECT_EQ(r.failures, 0u) << r.parameter;
  }
}

TEST(StabilityTriangles, WatertightFloatNeverLeaksAtASharedVertex) {
  const auto w = rows(1, "watertight/float");
  ASSERT_EQ(w.size(), 8u);  // n = 8, 64 × four offsets
  for (const Result& r : w) {
    EXPECT_GT(r.trials, 10000u) << r.parameter;
    EXPECT_EQ(r.failures, 0u) << r.parameter;
  }
}

TEST(StabilityTriangles, WatertightCrossesEveryClosedMeshAnOddNumberOfTimes) {
  for (const char* method : {"watertight/float", "watertight/double"}) {
    const auto w = rows(2, method);
    ASSERT_EQ(w.size(), 6u) << method;  // subdivisions 1–6
    for (const Result& r : w) {
      EXPECT_GE(r.trials, 256u) << method << " " << r.parameter;
      EXPECT_EQ(r.failures, 0u) << method << " " << r.parameter;
    }
  }
}

// Embree's default (Möller–Trumbore) test is exactly antisymmetric across the shared edge when both
// triangles store the same end of it as v0 (ABC+ACD), and leaks when they do not; its robust
// (Plücker) test computes each edge's function from the edge's two vertices alone, in any layout.
TEST(StabilityTriangles,
     EmbreeDefaultLeaksAtSharedEdgesOnlyWhenTheTrianglesStartAtDifferentVertices) {
  for (const char* offset : {"offset=0", "offset=1e2", "offset=1e4", "offset=1e5"})
    EXPECT_EQ(row(0, "embree-default", offset).failures, 0u) << offset;
  EXPECT_GT(lower(row(0, "embree-default", "layout=ABC+CDA offset=0")), 0.0);
  EXPECT_GT(lower(row(0, "embree-default", "layout=ABC+DAC offset=0")), 0.0);
  const auto robust = rows(0, "embree-robust");
  ASSERT_EQ(robust.size(), 12u);
  for (const Result& r : robust) EXPECT_EQ(r.failures, 0u) << r.parameter;
}

TEST(StabilityTriangles, MollerTrumboreFloatLeaksAtSharedEdges) {
  EXPECT_GT(lower(row(0, "moller-trumbore/float", "offset=0")), 0.0);
}

TEST(StabilityTriangles, PaddedMollerTrumboreHitsBothTrianglesAtSharedEdges) {
  EXPECT_GT(lower(row(0, "moller-trumbore-eps/float/double-hits", "offset=0")), 0.5);
}

TEST(StabilityTriangles, MollerTrumboreFloatLeaksAtASharedVertexOrBreaksParity) {
  bool seen = false;
  for (int which : {1, 2})
    for (const Result& r : rows(which, "moller-trumbore/float")) seen |= lower(r) > 0.0;
  EXPECT_TRUE(seen);
  // Measured with the fixed seed: the 8-triangle fan at offset 0 leaks about 2% of its rays.
  EXPECT_GT(lower(row(1, "moller-trumbore/float", "n=8 offset=0")), 0.0);
}

}  // namespace
