// Collects the translucent surfaces a shadow ray crosses and multiplies their k_t in a fixed
// order, so the product does not depend on the order a traversal happened to offer them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "scene.h"

namespace rt {

class ShadowAccumulator {
 public:
  static constexpr int kCapacity = 128;

  // One candidate crossing: (object, primitive, root) identifies it; t orders it.
  void add(uint32_t objectId, uint32_t prim, uint32_t root, float t, const Color& transmit) {
    if (count_ == kCapacity) {
      overflow_ = true;
      return;
    }
    crossings_[count_++] = {objectId, prim, root, t, transmit};
  }

  // The product of k_t over distinct crossings, by object id then t. A crossing offered twice
  // counts once, and so do two hits on one object within a few ULP of t (a ray through a shared
  // edge hits both triangles). Black if more crossings were offered than fit.
  Color product() {
    if (overflow_) return Color(0.0f);
    std::sort(crossings_.begin(), crossings_.begin() + count_, [](const Crossing& a, const Crossing& b) {
      if (a.objectId != b.objectId) return a.objectId < b.objectId;
      if (a.t != b.t) return a.t < b.t;
      if (a.prim != b.prim) return a.prim < b.prim;
      return a.root < b.root;
    });
    Color s(1.0f);
    for (int i = 0; i < count_; ++i) {
      if (i > 0 && sameCrossing(crossings_[i - 1], crossings_[i])) continue;
      s *= crossings_[i].transmit;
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
    return std::abs(b.t - a.t) <= kUlps * std::numeric_limits<float>::epsilon() * std::max(std::abs(a.t), std::abs(b.t));
  }

  std::array<Crossing, kCapacity> crossings_;
  int count_ = 0;
  bool overflow_ = false;
};

}  // namespace rt
