// Translucent-shadow bookkeeping: duplicates count once, order never matters.
#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "shadow_accumulator.h"

using rt::Color;

namespace {
struct Offer {
  uint32_t object, prim, root;
  float t;
  Color kt;
};

Color productOf(const std::vector<Offer>& offers) {
  rt::ShadowAccumulator acc;
  for (const Offer& o : offers) acc.add(o.object, o.prim, o.root, o.t, o.kt);
  return acc.product();
}
}  // namespace

TEST(ShadowAccumulator, EmptyPassesEverything) {
  EXPECT_EQ(rt::ShadowAccumulator().product(), Color(1.0f));
}

TEST(ShadowAccumulator, TheSameHitOfferedTwiceCountsOnce) {
  EXPECT_EQ(productOf({{3, 7, 0, 2.0f, Color(0.5f)}, {3, 7, 0, 2.0f, Color(0.5f)}}), Color(0.5f));
}

TEST(ShadowAccumulator, BothRootsOfASphereCount) {
  EXPECT_EQ(productOf({{1, 0, 0, 2.0f, Color(0.5f)}, {1, 0, 1, 4.0f, Color(0.5f)}}), Color(0.25f));
}

TEST(ShadowAccumulator, ASharedEdgeHitsOnce) {
  // Two triangles of one mesh at the same t (within a ULP): one crossing.
  const float t = 3.0f;
  EXPECT_EQ(
      productOf({{2, 10, 0, t, Color(0.5f)}, {2, 11, 0, std::nextafter(t, 4.0f), Color(0.5f)}}),
      Color(0.5f));
  // Two different objects at the same t are two crossings.
  EXPECT_EQ(productOf({{2, 10, 0, t, Color(0.5f)}, {5, 10, 0, t, Color(0.5f)}}), Color(0.25f));
  // Two triangles of one mesh far apart in t are two crossings.
  EXPECT_EQ(productOf({{2, 10, 0, t, Color(0.5f)}, {2, 11, 0, 3.5f, Color(0.5f)}}), Color(0.25f));
}

TEST(ShadowAccumulator, ProductIsIndependentOfOfferOrderAndSpillsPastItsInlineCapacity) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.5f, 1.0f);
  std::vector<Offer> offers;
  for (uint32_t i = 0; i < 300; ++i)
    offers.push_back({i % 37, i, 0, 1.0f + float(i), Color(u(rng), u(rng), u(rng))});
  const Color reference = productOf(offers);
  EXPECT_GT(reference.x, 0.0f);  // 300 crossings, more than fit inline, none lost
  for (int k = 0; k < 20; ++k) {
    std::shuffle(offers.begin(), offers.end(), rng);
    const Color c = productOf(offers);
    EXPECT_EQ(0, std::memcmp(&c, &reference, sizeof c));
  }
  // And the spilled product equals the same crossings multiplied by hand in id-then-t order.
  std::sort(offers.begin(), offers.end(), [](const Offer& a, const Offer& b) {
    return a.object != b.object ? a.object < b.object : a.t < b.t;
  });
  Color byHand(1.0f);
  for (const Offer& o : offers) byHand *= o.kt;
  EXPECT_EQ(reference, byHand);
}
