// Exposure: every source of radiance scaled by 2^EV. The integrator is linear in its sources
// (lights, emission, ambient light, background), and its weight cut-off compares path weights,
// not radiance, so this equals scaling the finished image before display encoding (except under
// adaptive antialiasing, whose split threshold compares display values: a brighter image can
// split different pixels).
#pragma once

#include "scene.h"

namespace rt {

void applyExposure(Scene& scene, float ev);

}  // namespace rt
