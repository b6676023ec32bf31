// Collects the translucent surfaces a shadow ray crosses and multiplies their k_t in a fixed
// order, so the product does not depend on the order a traversal happened to offer them; and
// the Beer–Lambert absorption of the stretches it travels inside absorbing objects.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <glm/common.hpp>
#include <glm/exponential.hpp>

#include "ray.h"
#include "scene.h"

namespace rt {

// The `root` of a triangle crossing: the baked mesh's index, or the instance's with the top bit
// set.
inline uint32_t trianglePlacement(uint32_t mesh, uint32_t instance) {
  return instance == kNoInstance ? mesh : (0x80000000u | instance);
}

// The instance a triangle placement names, or kNoInstance for a baked mesh.
inline uint32_t placementInstance(uint32_t placement) {
  return (placement & 0x80000000u) ? (placement & 0x7fffffffu) : kNoInstance;
}

// How a crossing of an absorbing surface changes the absorption along the ray: `side` is +1 where
// the ray enters the object (the geometric normal against it), −1 where it leaves, 0 for a
// surface without absorption; `rate` is σ·|direction| per unit of t, ≥ 0 per channel.
struct Absorption {
  Color rate{0.0f};
  int8_t side = 0;
};

class ShadowAccumulator {
 public:
  static constexpr int kInlineCapacity = 64;  // past this (rare), crossings spill to the heap

  // One candidate crossing: (object, primitive, root) identifies it; t orders it. For analytic
  // shapes root is the root's index along the ray; for triangles it names the placement
  // (trianglePlacement), so that two placements under one object id stay two surfaces.
  void add(uint32_t objectId, uint32_t prim, uint32_t root, float t, const Color& transmit,
           const Absorption& absorption = {}) {
    const Crossing c{objectId, prim, root, t, transmit, absorption.rate, absorption.side, false};
    if (count_ < kInlineCapacity) {
      inline_[count_++] = c;
      return;
    }
    if (spill_.empty()) spill_.assign(inline_.begin(), inline_.end());
    spill_.push_back(c);
    ++count_;
  }

  // The product of k_t over distinct crossings, by object id then t, times the absorption
  // inside absorbing objects. A crossing offered twice counts once, and so do two hits on one
  // object within a few ULP of t (a ray through a shared edge hits both triangles).
  Color product() {
    if (count_ == 0) return Color(1.0f);  // the common case: nothing translucent crossed
    if (count_ == 1 && inline_[0].side == 0) return inline_[0].transmit;
    return sortedProduct();
  }

  int size() const { return count_; }

 private:
  // product() past its two common cases; out of line, so that they need no stack frame for the
  // sort.
  [[gnu::noinline]] Color sortedProduct() {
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
    bool absorbing = false;
    for (size_t i = 0; i < all.size(); ++i) {
      if (i > 0 && sameCrossing(all[i - 1], all[i])) {
        all[i].side = 0;  // its absorption is the first one's too
        continue;
      }
      s *= all[i].transmit;
      absorbing |= all[i].side != 0;
    }
    return absorbing ? s * absorption(all) : s;
  }

  struct Crossing {
    uint32_t objectId, prim, root;
    float t;
    Color transmit;
    Color rate;  // Absorption's
    int8_t side;
    bool matched;  // an exit an entry has been paired with (absorption())
  };

  // exp(Σ ±rate·t) per channel over the absorbing crossings, +rate·t where the ray enters and
  // −rate·t where it leaves, summed in double and clamped to ≤ 1: an entry and the exit after it
  // give exp(−σ·(t_exit − t_entry)), an exit with no entry before it (a ray starting inside)
  // exp(−σ·t_exit), whatever the order of the objects. An entry counts only with a later exit of
  // the same medium (the same rate) to pair with; one without leads to the segment's end (a light
  // inside the object, or past an open surface) and, as for a ray that leaves through no surface,
  // that stretch is not absorbed. Reorders `all` by t.
  static Color absorption(std::span<Crossing> all) {
    std::sort(all.begin(), all.end(), [](const Crossing& a, const Crossing& b) {
      if (a.t != b.t) return a.t < b.t;
      if (a.objectId != b.objectId) return a.objectId < b.objectId;
      if (a.prim != b.prim) return a.prim < b.prim;
      return a.root < b.root;
    });
    for (Crossing& c : all) c.matched = false;
    glm::dvec3 exponent(0.0);
    for (size_t k = all.size(); k-- > 0;) {
      const Crossing& c = all[k];
      if (c.side < 0) exponent -= glm::dvec3(c.rate) * double(c.t);
      if (c.side <= 0) continue;
      for (size_t j = k + 1; j < all.size(); ++j) {
        Crossing& exit = all[j];
        if (exit.side < 0 && !exit.matched && exit.rate == c.rate) {
          exit.matched = true;
          exponent += glm::dvec3(c.rate) * double(c.t);
          break;
        }
      }
    }
    return Color(glm::exp(glm::min(exponent, glm::dvec3(0.0))));
  }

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
