// Eight floats side by side (std::experimental::simd), for the routines that run the scalar code's
// float operations on eight rays or points at once, lane by lane in the same order, so that every
// lane has the bits the scalar code gives it (every target builds with -ffp-contract=off).
#pragma once

#include <algorithm>
#include <cstddef>
#include <experimental/simd>
#include <span>

namespace rt {

inline constexpr int kFloatLanes = 8;
using FloatLanes = std::experimental::fixed_size_simd<float, kFloatLanes>;
using LaneMask = FloatLanes::mask_type;

// Lane k of a mask (of any ABI) as bit k: libstdc++'s bitset extension, one movemask where a test
// per lane costs a branch each.
template <class Mask>
inline unsigned laneBits(const Mask& m) {
  return unsigned(m.__to_bitset().to_ulong());
}

// glm::abs on each lane (of any width and type): x >= 0 ? x : −x, which keeps −0 as −0 (a
// sign-bit clear would not, and a −0 in an error bound gives an offset origin's zero its sign).
template <class Lanes>
inline Lanes glmAbsLanes(const Lanes& x) {
  Lanes a = x;
  where(!(x >= 0), a) = -x;
  return a;
}

// f on each block of `items` as long as the target has double lanes, the last one shorter: how
// the lane routines on double lanes walk a batch.
template <class T, class F>
inline void forEachDoubleLaneBlock(std::span<T> items, F&& f) {
  constexpr size_t kWidth = std::experimental::native_simd<double>::size();
  for (size_t first = 0; first < items.size(); first += kWidth)
    f(items.subspan(first, std::min(kWidth, items.size() - first)));
}

}  // namespace rt
