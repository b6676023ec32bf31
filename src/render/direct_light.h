// What one traced light sample adds at a shading point: Whitted's diffuse and specular terms
// under the light's attenuation and the shadow ray's transmittance. The scalar rule;
// direct_light_lanes.h runs the same float operations on eight points.
#pragma once

#include "light_sample.h"
#include "phong.h"
#include "scene.h"
#include "surface_material.h"

namespace rt {

// True when every channel is exactly zero.
inline bool isBlack(const Color& c) { return c.x == 0.0f && c.y == 0.0f && c.z == 0.0f; }

// visibility · attenuation · intensity · (k_d·max(0, N·L) + k_s·specular) for sample s at a point
// with shading normal ns (facing the viewer) and direction toViewer; the caller skips a sample
// whose visibility is black.
inline Color directTerm(const glm::vec3& ns, const glm::vec3& toViewer, const SurfaceMaterial& sm,
                        const LightSample& s, SpecularModel model) {
  const float specular = model == SpecularModel::Phong
                             ? shade::phongSpecular(ns, s.toLight, toViewer, sm.shininess)
                             : shade::blinnSpecular(ns, s.toLight, toViewer, sm.shininess);
  return s.visibility * s.attenuation * s.intensity *
         (sm.kd * shade::lambert(ns, s.toLight) + sm.ks * specular);
}

}  // namespace rt
