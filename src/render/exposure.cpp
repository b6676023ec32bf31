#include "exposure.h"

#include <cmath>
#include <variant>

namespace rt {

void applyExposure(Scene& scene, float ev) {
  const float scale = float(std::exp2(double(ev)));
  for (Light& light : scene.lights) {
    if (auto* p = std::get_if<PointLight>(&light))
      p->intensity *= scale;
    else if (auto* s = std::get_if<SpotLight>(&light))
      s->point.intensity *= scale;
    else
      std::get<DirectionalLight>(light).intensity *= scale;
  }
  for (Material& m : scene.materials) m.emission *= scale;
  scene.render.ambient *= scale;
  scene.render.background *= scale;
}

}  // namespace rt
