// Eight floats side by side (std::experimental::simd), for the routines that run the scalar code's
// float operations on eight rays or points at once, lane by lane in the same order, so that every
// lane has the bits the scalar code gives it (every target builds with -ffp-contract=off).
#pragma once

#include <experimental/simd>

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

}  // namespace rt
