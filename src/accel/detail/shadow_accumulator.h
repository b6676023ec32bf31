// Collects the translucent surfaces a shadow ray crosses and multiplies their k_t in a fixed
// order, so the product does not depend on the order a traversal happened to offer them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "ray.h"
#include "scene.h"

namespace rt {

// The `root` of a triangle crossing: the baked mesh's index, or the instance's with the top bit
// set.
inline uint32_t trianglePlacement(uint32_t mesh, uint32_t instance) {
  return instance == kNoInstance ? mesh : (0x80000000u | instance);
}

class ShadowAccumulator {
 public:
  static constexpr int kInlineCapacity = 64;  // past this (rare), crossings spill to the heap

  // One candidate crossing: (object, primitive, root) identifies it; t orders it. For analytic
  // shapes root is the root's index along the ray; for triangles it names the placement
  // (trianglePlacement), so that two placements under one object id stay two surfaces.
  void add(uint32_t objectId, uint32_t prim, uint32_t root, float t, const Color& transmit) {
    const Crossing c{objectId, prim, root, t, transmit};
    if (count_ < kInlineCapacity) {
      inline_[count_++] = c;
      return;
    }
    if (spill_.empty()) spill_.assign(inline_.begin(), inline_.end());
    spill_.push_back(c);
    ++count_;
  }

  // The product of k_t over distinct crossings, by object id then t. A crossing offered twice
  // counts once, and so do two hits on one object within a few ULP of t (a ray through a shared
  // edge hits both triangles).
  Color product() {
    if (count_ == 0) return Color(1.0f);  // the common case: nothing translucent crossed
    if (count_ == 1) return inline_[0].transmit;
    const std::span<Crossing> all = spill_.empty()
                                        ? std::span<Crossing>(inline_.data(), size_t(count_))
                                        : std::span<Crossing>(spill_);
    std::sort(all.begin(), all.end(), [](const Crossing& a, const Crossing& b) {
      if (a.objectId != b.objectId) return a.objectId < b.objectId;
      if (a.t != b.t) return a.t < b.t;
      if (a.prim != b.prim) return a.prim < b.prim;
      return a.root < b.root;
    });
    Color s(1.0f);
    for (size_t i = 0; i < all.size(); ++i) {
      if (i > 0 && sameCrossing(all[i - 1], all[i])) continue;
      s *= all[i].transmit;
    }
    return s;
  }

  int size() const { return count_; }

 private:
  struct Crossing {
    uint32_t objectId, prim, root;
    float t;
    Color transmit;
  };

  static bool sameCrossing(const Crossing& a, const Crossing& b) {
    if (a.objectId != b.objectId) return false;
    if (a.prim == b.prim && a.root == b.root) return true;
    constexpr float kUlps = 4.0f;
    return std::abs(b.t - a.t) <=
           kUlps * std::numeric_limits<float>::epsilon() * std::max(std::abs(a.t), std::abs(b.t));
  }

  std::array<Crossing, kInlineCapacity> inline_;
  std::vector<Crossing> spill_;
  int count_ = 0;
};

}  // namespace rt
