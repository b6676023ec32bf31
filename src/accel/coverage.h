// A surface's coverage α at a hit: the one accept-hit routine both backends use for glTF's MASK
// cut-outs, and the k_t shadow rays see through BLEND surfaces.
#pragma once

#include <cstdint>

#include "scene.h"

namespace rt {

// α at barycentrics (u, v) of triangle `prim` of `mesh`: the material's factor × the base
// texture's alpha (1 without a texture or texture coordinates).
float coverageAt(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v);

// False when the mesh's material is a MASK cut-out and α < alphaCutoff there: the candidate hit
// does not count, for camera, secondary and shadow rays alike.
bool acceptsHit(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v);

// The k_t of a material whose coverage is α: its own k_t, or for BLEND 1 − α·(1 − k_t).
Color transmitWithCoverage(const Material& m, float alpha);

// The k_t a shadow ray sees crossing triangle `prim` of `mesh` at (u, v).
Color transmitAt(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v);

}  // namespace rt
