// The settings a render's options change in a loaded scene: the image size and sampling, the
// ray tree's limits, how spawned rays leave their surface, and the exposure.
#pragma once

#include <optional>

#include "scene.h"

namespace rt {

// What a render's options (rt render's, rt.render's keywords) override in the scene's own
// settings; absent values keep the scene's.
struct SceneOverrides {
  std::optional<int> width, height, spp, aaDepth, maxDepth, rayBudget;
  std::optional<float> aaThreshold, minWeight;
  std::optional<Antialiasing> aa;
  std::optional<TextureFiltering> textureFilter;
  // Not scene-file settings: the render options' alone, with WhittedSettings' defaults.
  RayOffset rayOffset = WhittedSettings{}.rayOffset;
  float rayEpsilon = WhittedSettings{}.rayEpsilon;
  float exposure = 0.0f;  // EV: radiance sources × 2^exposure

  void applyTo(Scene& scene) const;
};

}  // namespace rt
