// The Whitted coefficients at one surface point: the material's, with its checker, vertex
// colours, textures and coverage applied. What the integrator shades with.
#pragma once

#include "ray_differential.h"
#include "scene.h"
#include "surface_interaction.h"

namespace rt {

struct SurfaceMaterial {
  Color kd{0.0f}, ks{0.0f}, kr{0.0f}, kt{0.0f}, ke{0.0f};
  Color ka{0.0f};           // the material's ambient colour, or kd when it has none
  float shininess = 32.0f;  // n
};

// `planar`: the hit is on a Plane, whose checker is two-dimensional. `footprint`: the hit's
// differentials, which filter its texture lookups (the samplers' filters and scene.render's
// texture_filter) and box-filter its checker; nullptr: point lookups (bilinear on level 0, the
// checker's cell at the point).
// Written into `s`, every member set: the integrator keeps it inside its shading point.
void evaluateMaterial(const Scene& scene, const SurfaceInteraction& si, bool planar,
                      SurfaceMaterial& s, const SurfaceDifferentials* footprint = nullptr);
inline SurfaceMaterial evaluateMaterial(const Scene& scene, const SurfaceInteraction& si,
                                        bool planar,
                                        const SurfaceDifferentials* footprint = nullptr) {
  SurfaceMaterial s;
  evaluateMaterial(scene, si, planar, s, footprint);
  return s;
}

// The share of a box of width `width` centred on `x` (both in cells) that a checker's odd cells
// cover along one axis: the parity of floor(x) box-filtered. 0 or 1 at a point (width 0).
double oddCellShare(double x, double width);

// True when the material's look at a hit depends on the hit's footprint: a checker or a texture.
bool filteredMaterial(const Material& m);

// True when evaluateMaterial's kd on this mesh is the material's diffuse colour at every hit: no
// checker, diffuse texture, vertex colours or blended alpha to look up.
bool uniformDiffuse(const Material& m, const TriangleMesh& mesh);

}  // namespace rt
