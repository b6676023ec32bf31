#include "scene_overrides.h"

#include "exposure.h"

namespace rt {

void SceneOverrides::applyTo(Scene& scene) const {
  if (width) scene.image.width = *width;
  if (height) scene.image.height = *height;
  if (aa) scene.image.aa = *aa;
  if (spp) scene.image.spp = *spp;
  if (aaThreshold) scene.image.aaThreshold = *aaThreshold;
  if (aaDepth) scene.image.aaDepth = *aaDepth;
  if (maxDepth) scene.render.maxDepth = *maxDepth;
  if (minWeight) scene.render.minWeight = *minWeight;
  if (rayBudget) scene.render.rayBudget = *rayBudget;
  if (textureFilter) scene.render.textureFilter = *textureFilter;
  scene.render.rayOffset = rayOffset;
  scene.render.rayEpsilon = rayEpsilon;
  if (exposure != 0.0f) applyExposure(scene, exposure);
}

}  // namespace rt
