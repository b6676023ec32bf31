// The Whitted coefficients at one surface point: the material's, with its checker, vertex
// colours, textures and coverage applied. What the integrator shades with.
#pragma once

#include "scene.h"
#include "surface_interaction.h"

namespace rt {

struct SurfaceMaterial {
  Color kd{0.0f}, ks{0.0f}, kr{0.0f}, kt{0.0f}, ke{0.0f};
  Color ka{0.0f};  // the material's ambient colour, or kd when it has none
};

// `planar`: the hit is on a Plane, whose checker is two-dimensional.
// Written into `s`, every member set: the integrator keeps it inside its shading point.
void evaluateMaterial(const Scene& scene, const SurfaceInteraction& si, bool planar,
                      SurfaceMaterial& s);
inline SurfaceMaterial evaluateMaterial(const Scene& scene, const SurfaceInteraction& si,
                                        bool planar) {
  SurfaceMaterial s;
  evaluateMaterial(scene, si, planar, s);
  return s;
}

// True when evaluateMaterial's kd on this mesh is the material's diffuse colour at every hit: no
// checker, diffuse texture, vertex colours or blended alpha to look up.
bool uniformDiffuse(const Material& m, const TriangleMesh& mesh);

}  // namespace rt
