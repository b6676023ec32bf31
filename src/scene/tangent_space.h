// MikkTSpace tangents (Mikkelsen 2008, the algorithm of Blender and the reference mikktspace.c),
// which glTF prescribes for a normal-mapped primitive that has no TANGENT attribute.
#pragma once

#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace rt {

// One tangent per face corner, 3 per triangle in triangle order: xyz the unit tangent, w the
// bitangent sign (±1), so that bitangent = w · cross(normal, tangent.xyz), as glTF's TANGENT
// defines it. Corners sharing a vertex may differ (mirrored UVs, separate smoothing groups).
//
// uvs are glTF's (v = 0 at the image's top). glTF's tangent frame has the bitangent pointing up
// the image (normal textures: +Y is up), i.e. along ∂p/∂(−v); the generator therefore runs
// MikkTSpace on (u, −v), as an exporter runs it on OpenGL's v-up coordinates (v' = 1 − v): for a
// mapping that is not mirrored, w = +1 where the normal is on the counter-clockwise side of
// (∂p/∂u, ∂p/∂(−v)). Negating v, unlike 1 − v, is exact, so vertices weld as their glTF values do.
//
// As in MikkTSpace, corners are welded by value (equal position, normal and uv), not by index;
// smoothing groups are the corners around one welded vertex connected through shared edges whose
// triangles have the same uv orientation; the tangent is the angle-weighted mean of the triangles'
// ∂p/∂u projected onto the corner's tangent plane, and w is the group's orientation. A triangle
// with two equal positions takes each corner's frame from the first other triangle (in order)
// with that welded vertex; one with zero uv area joins its neighbours' groups without weight.
// Departures from mikktspace.c: groups are not split where two triangles' projected tangents are
// exactly opposite (its subgroups at the default 180° threshold), and a corner whose tangent would
// be zero or, where no group reached it, (1, 0, 0), gets one perpendicular to its normal instead:
// the tangent is always unit and orthogonal to the normal (a zero or non-finite normal: (1, 0, 0)).
//
// normals and uvs are per vertex and must be as many as positions; every index must be below
// positions.size(): otherwise std::invalid_argument (nothing is read out of range), as for 2^32 − 1
// or more vertices or corners. Besides the
// result (48 bytes per triangle) it needs about 75 bytes per triangle and 20 per vertex. Nothing is
// shared between calls: calls on different threads are safe.
std::vector<glm::vec4> generateTangents(std::span<const glm::vec3> positions,
                                        std::span<const glm::vec3> normals,
                                        std::span<const glm::vec2> uvs,
                                        std::span<const glm::uvec3> triangles);

}  // namespace rt
