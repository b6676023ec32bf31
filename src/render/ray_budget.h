// The ray budget: how many rays one camera ray (one sample) may cost in all, counting itself and
// every shadow, reflected and refracted ray below it. The budget is handed down the ray tree as
// shares, so which rays it cuts is a function of each ray's path alone: the same rays are cut
// whatever order the tree is traced in (depth first, in batches, in wavefronts, across processes).
//
// The rule. Let N be the scene's number of lights and need = 1 + N, the most one ray can cost by
// itself (the ray and, at its hit, one shadow ray per light). The camera ray's share is
// S = max(budget, need). A ray with share S costs 1 + L (L <= N: the shadow rays its hit traces;
// 0 on a miss) and hands the remainder R = S - 1 - L to the children that pass the depth and
// weight cuts, by splitRayBudget below; a child is traced only with a share >= need, any other
// is cut and counted (RayCounters::cutByBudget).
//
// The bound. Claim: the rays traced in the tree of a ray with share S >= need number at most S.
// By induction on S (a child's share is at most R < S): the ray costs 1 + L <= 1 + N <= S, so
// R >= 0; splitRayBudget hands out R or nothing, so the children's shares s_r + s_t <= R, and each
// child traced has s >= need, so by the claim its tree holds at most s rays. The total is at most
// 1 + L + s_r + s_t <= 1 + L + R = S. Hence every camera ray costs at most max(budget, 1 + N)
// rays: a render traces at most that many rays per camera ray.
#pragma once

#include <algorithm>
#include <cstdint>

#include "color.h"

namespace rt {

struct ChildShares {
  uint64_t reflected = 0, refracted = 0;  // 0: not traced
};

// A child's weight as the split reads it: the largest channel of its local weight (k_r or k_t,
// with Fresnel) in 16.16 fixed point, clamped to 2^16, plus one so that no weight rounds to 0.
// Integers, so the split is exact and the same on every machine.
inline uint64_t budgetSplitWeight(const Color& weight) {
  const float largest = std::min(std::max({weight.x, weight.y, weight.z}), 65536.0f);
  return uint64_t(largest * 65536.0f) + 1;  // both factors are powers of two: exact
}

// Splits a hit's remainder R between its reflected and refracted children; a weight of 0 means
// there is no such child (black, or cut by depth or weight). Every child traced gets at least
// `need`, and the shares sum to R or to 0, never more:
// - both children, R >= 2·need: each gets need, and R - 2·need more is split in proportion to the
//   weights (the reflected child's part rounded down, the refracted one takes the rest);
// - both children, need <= R < 2·need: the heavier one (the refracted one on equal weights) gets
//   R, the other is cut;
// - one child: it gets R when R >= need;
// - otherwise every child is cut.
// R < 2^31 and weights <= 2^32 + 1 keep R·weight below 2^64.
inline ChildShares splitRayBudget(uint64_t remainder, uint64_t need, uint64_t reflectedWeight,
                                  uint64_t refractedWeight) {
  ChildShares shares;
  if (remainder < need || (reflectedWeight == 0 && refractedWeight == 0)) return shares;
  if (reflectedWeight > 0 && refractedWeight > 0 && remainder >= 2 * need) {
    const uint64_t spare = remainder - 2 * need;
    shares.reflected = need + spare * reflectedWeight / (reflectedWeight + refractedWeight);
    shares.refracted = remainder - shares.reflected;
    return shares;
  }
  if (reflectedWeight > refractedWeight)
    shares.reflected = remainder;
  else
    shares.refracted = remainder;
  return shares;
}

}  // namespace rt
