// Normal maps (glTF's normalTexture): the shading normal bent by a tangent-space texture. Only the
// shading normal changes; the geometric normal still decides offsets and sides.
#pragma once

#include <glm/vec3.hpp>

#include "ray.h"
#include "ray_differential.h"
#include "scene.h"
#include "surface_interaction.h"

namespace rt {

// The normal the texel `encoded` (RGB in [0, 1]) stands for in the tangent frame (t, b, n):
// normalize((2·rgb − 1) · (scale, scale, 1)) as glTF defines it, turned into the frame. The frame
// need not be orthonormal: t is made perpendicular to n first, b = w · n × t. Returns n itself
// when the texel or the frame degenerates.
glm::dvec3 tangentSpaceNormal(const glm::vec3& encoded, float scale, const glm::dvec3& t, double w,
                              const glm::dvec3& n);

// The rule that keeps a mapped normal usable, given the viewer's direction v (unit) and the
// geometric normal ng: the mapped normal is first turned to the side of the surface the ray
// arrives from (n and the surface's back seen from behind: the normal field negated), then, if it
// points below the geometric surface, bent back to 0.01 above it within the plane of it and ng,
// then, if the viewer is still below its horizon, bent toward the viewer within the plane of it and
// v until their cosine is 0.01. `interpolated` is the normal the map was applied about.
glm::dvec3 keepFacing(const glm::dvec3& mapped, const glm::dvec3& interpolated,
                      const glm::dvec3& ng, const glm::dvec3& v);

// Applies the hit material's normal map to si.ns and si.nsExact (nothing when the material has
// none, or the mesh has no tangents or texture coordinates for it). `toViewer` is the unit
// direction back along the ray; `footprint` filters the lookup as for any texture.
void applyNormalMap(const Scene& scene, const Hit& hit, const glm::vec3& toViewer,
                    const SurfaceDifferentials* footprint, SurfaceInteraction& si);

}  // namespace rt
