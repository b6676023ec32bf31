// The render stability cases (S4 translation invariance and self-hits, S12 scale invariance) in
// quick mode: the error-bound offset passes its bars, and the fixed epsilon and the 256-ULP offset
// are seen to fail where they are known to, so each measure shows it can see a failure.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "stability_case.h"

namespace {

using rt::stability::Result;

const std::vector<Result>& rows(const std::string& id) {
  static std::map<std::string, std::vector<Result>> runs;
  if (auto it = runs.find(id); it != runs.end()) return it->second;
  rt::stability::Options options;
  options.quick = true;
  for (const auto& c : rt::stability::allCases())
    if (id == c.id) return runs[id] = c.run(options);
  ADD_FAILURE() << "case " << id << " is not registered";
  return runs[id];
}

// Parameters look like "<scene> offset=1e4 <measure>", "<scene> scale=1e-4 pixels", "<scene>
// nan/inf".
struct Parsed {
  std::string scene, measure;
  double value = -1;  // the offset or scale; -1 for the nan/inf rows
};

Parsed parse(const Result& r) {
  Parsed p;
  const std::string& s = r.parameter;
  const size_t first = s.find(' ');
  p.scene = s.substr(0, first);
  const std::string rest = s.substr(first + 1);
  const size_t eq = rest.find('=');
  if (eq == std::string::npos) {
    p.measure = rest;
    return p;
  }
  const size_t space = rest.find(' ', eq);
  p.value = std::stod(rest.substr(eq + 1, space - eq - 1));
  p.measure = rest.substr(space + 1);
  return p;
}

std::string show(const Result& r) {
  return r.caseId + " " + r.method + " " + r.parameter + ": " + std::to_string(r.failures) + "/" +
         std::to_string(r.trials);
}

double rate(const Result& r) { return r.trials ? double(r.failures) / double(r.trials) : 0.0; }
double lowerBound(const Result& r) { return rt::stability::wilson(r.failures, r.trials).lower; }

TEST(StabilityRender, S4RunsBothScenesAtEveryOffset) {
  int selfHitRows = 0, coreRows = 0, contactRows = 0, whittedRows = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    EXPECT_GT(r.trials, 0u) << show(r);
    selfHitRows += p.measure == "self-hits";
    coreRows += p.measure == "contact-core";
    contactRows += p.scene == "contact";
    whittedRows += p.scene == "whitted";
  }
  // ctest runs from the project root: scenes/whitted.json is found
  EXPECT_EQ(selfHitRows, 2 * 3 * 5);
  EXPECT_EQ(coreRows, 3 * 4);
  EXPECT_GT(contactRows, 0);
  EXPECT_GT(whittedRows, 0);
}

TEST(StabilityRender, ErrorBoundOffsetHasNoSelfHitsAndKeepsTheContactShadow) {
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    if (r.method != "error-bound") continue;
    const Parsed p = parse(r);
    if (p.measure == "self-hits" || p.measure == "contact-core" || p.measure == "nan/inf") {
      ++rowsSeen;
      EXPECT_EQ(r.failures, 0u) << show(r);
    }
    if (p.measure == "contact-core") {
      EXPECT_GT(r.trials, 20u) << "the contact shadow has a core: " << show(r);
    }
  }
  // self-hits of 2 scenes at 5 offsets, 4 contact cores, 2 nan/inf
  EXPECT_EQ(rowsSeen, 2 * 5 + 4 + 2);
}

TEST(StabilityRender, ErrorBoundImagesStayWithinTwoPercent) {
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    if (r.method != "error-bound" || p.measure != "pixels") continue;
    std::printf("%s (%.2f%%)\n", show(r).c_str(), 100.0 * rate(r));
    // The bar holds to 1e4. whitted.json is moved in its file and re-centred on its camera at
    // load, so it holds at every offset; the contact scene, moved in memory as floats, to 1e4.
    const double limit = p.scene == "contact" ? 1e4 : 1e5;
    if (p.value <= limit) {
      ++rowsSeen;
      EXPECT_LE(rate(r), 0.02) << show(r);
    }
  }
  EXPECT_EQ(rowsSeen, 3 + 4);
}

TEST(StabilityRender, FloatInputAt1e4IsOverTheBarWithoutReCentring) {
  // The same whitted scene moved in memory, its coordinates on the float grid at the offset and
  // not re-centred: what re-centring at load buys (3.6% of pixels at 1e4 when measured).
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    if (r.method != "error-bound" || p.measure != "pixels-float-input" || p.value < 1e4) continue;
    ++rowsSeen;
    EXPECT_GT(lowerBound(r), 0.02) << show(r);
  }
  EXPECT_EQ(rowsSeen, 2);
}

TEST(StabilityRender, ErrorBoundImagesOnTheSameFloatGridStayWithinTwoPercentTo1e4) {
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    if (r.method != "error-bound" || p.measure != "pixels-same-grid" || p.value > 1e4) continue;
    ++rowsSeen;
    EXPECT_LE(rate(r), 0.02) << show(r);
  }
  EXPECT_EQ(rowsSeen, 3);  // the contact scene, moved in memory
}

TEST(StabilityRender, FixedEpsilonSelfHitsFrom1e4) {
  // On float coordinates at 1e4 (the contact scene, moved in memory) ε = 1e-4 is below the
  // spacing and rays self-hit; re-centred at load (whitted.json) it never meets large
  // coordinates and does not.
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    if (r.method != "epsilon=1e-4" || p.measure != "self-hits") continue;
    if (p.value <= 1e2 || p.scene == "whitted") {
      EXPECT_EQ(r.failures, 0u) << show(r);
    } else if (p.value >= 1e4) {
      ++rowsSeen;
      EXPECT_GT(lowerBound(r), 0.0) << show(r);
    }
  }
  EXPECT_EQ(rowsSeen, 2);
}

TEST(StabilityRender, Ulp256LightsTheContactShadowAt1e5) {
  int rowsSeen = 0;
  for (const Result& r : rows("S4")) {
    const Parsed p = parse(r);
    if (r.method != "ulp256" || p.value != 1e5) continue;
    if (p.measure == "contact-core") {
      ++rowsSeen;
      EXPECT_GT(lowerBound(r), 0.5) << show(r);
    }
    if ((p.measure == "pixels" && p.scene == "contact") || p.measure == "pixels-float-input") {
      ++rowsSeen;
      EXPECT_GT(rate(r), 0.02) << show(r);
    }
  }
  EXPECT_EQ(rowsSeen, 3);
}

TEST(StabilityRender, NoImageHasNanOrInf) {
  for (const std::string id : {"S4", "S12"}) {
    int rowsSeen = 0;
    for (const Result& r : rows(id))
      if (parse(r).measure == "nan/inf") {
        ++rowsSeen;
        EXPECT_GT(r.trials, 0u) << show(r);
        EXPECT_EQ(r.failures, 0u) << show(r);
      }
    EXPECT_EQ(rowsSeen, 6) << id;  // 2 scenes × 3 offset methods
  }
}

TEST(StabilityRender, ErrorBoundIsScaleInvariant) {
  int rowsSeen = 0;
  for (const Result& r : rows("S12")) {
    const Parsed p = parse(r);
    if (r.method != "error-bound" || p.measure != "pixels") continue;
    ++rowsSeen;
    EXPECT_LE(rate(r), 0.01) << show(r);
  }
  EXPECT_EQ(rowsSeen, 4);
}

TEST(StabilityRender, FixedOffsetsAreNotScaleInvariant) {
  // At 1e-4 both the fixed epsilon and the 256-ULP step (fixed near the origin) are large against
  // the scene: whitted.json's glass and mirror show it.
  int rowsSeen = 0;
  for (const Result& r : rows("S12")) {
    const Parsed p = parse(r);
    if (r.method == "error-bound" || p.measure != "pixels" || p.scene != "whitted" ||
        p.value != 1e-4)
      continue;
    ++rowsSeen;
    EXPECT_GT(rate(r), 0.01) << show(r);
  }
  EXPECT_EQ(rowsSeen, 2);  // epsilon=1e-4 and ulp256
}

}  // namespace
