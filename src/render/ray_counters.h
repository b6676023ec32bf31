// Counts of rays traced and cut, gathered per tile and summed.
#pragma once

#include <cstdint>

namespace rt {

struct RayCounters {
  uint64_t camera = 0, shadow = 0, reflection = 0, refraction = 0;
  uint64_t cutByDepth = 0, cutByWeight = 0;
  uint64_t cutByBudget = 0;  // children the ray budget could not pay for (ray_budget.h)

  uint64_t traced() const { return camera + shadow + reflection + refraction; }
  RayCounters& operator+=(const RayCounters& o) {
    camera += o.camera;
    shadow += o.shadow;
    reflection += o.reflection;
    refraction += o.refraction;
    cutByDepth += o.cutByDepth;
    cutByWeight += o.cutByWeight;
    cutByBudget += o.cutByBudget;
    return *this;
  }
};

}  // namespace rt
