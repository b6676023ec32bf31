// The mesh instances of a scene, placed one of two ways. Up to EmbreeOptions::instanceArrayFrom
// placements, each is one of Embree's own instances (RTC_GEOMETRY_TYPE_INSTANCE); past it, all
// are one Embree user geometry, a primitive per placement: its box from the mesh's box through
// the placement, its rays moved into the mesh's space and traced through the mesh's own scene
// (the user-geometry instancing of RTC_GEOMETRY_TYPE_INSTANCE's reference). Embree's own
// instances cost 386 bytes each and 0.87 s per million to create and commit (measured on this
// machine); the array costs the 48-byte transform below and Embree's BVH over the boxes (108
// bytes), but its callbacks trace a scene of small instances 1.3-1.5x slower. Private to the
// Embree backend: only embree_intersector.cpp includes it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec3.hpp>

#include "bounds3d.h"
#include "float_error.h"
#include "ray_range.h"
#include "scene.h"

namespace rt {

namespace embree_callbacks {
struct GeometryData;
}

struct EmbreeInstanceArray {
  const Scene* scene = nullptr;
  // Per mesh of the scene: its own committed scene (null where no instance places it, or it has
  // no triangles), and that scene's box in object space.
  std::vector<RTCScene> meshScenes;
  std::vector<Bounds3d> meshBoxes;
  // Embree's own instances: the top scene's table, whose entry for an instance geometry's id (the
  // context's instance id) names its placement (placementOf, embree_callbacks.h). Null for the
  // array, whose callbacks set the context's instance id to the placement itself.
  const std::vector<embree_callbacks::GeometryData>* topLevel = nullptr;
  // Per instance: objectFromWorld rounded to float, column-major 3×4 (Embree's layout); its
  // first element NaN for an instance left out (an empty mesh, or an inverse out of float).
  std::vector<std::array<float, 12>> objectFromWorld;
  // Per instance while the BVH is built: its world box in float (lower x, y, z, upper x, y, z),
  // computed once for Embree's bounds callback, which the Morton builder calls three times per
  // primitive. Released once the scene is committed.
  std::vector<std::array<float, 6>> worldBoxes;

  bool placed(uint32_t i) const { return !std::isnan(objectFromWorld[i][0]); }
};

// Instance i's world box, rounded outwards to float; an inverted (empty) box for one left out,
// which Embree skips.
inline std::array<float, 6> instanceWorldBox(const EmbreeInstanceArray& array, size_t i) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  if (!array.placed(uint32_t(i))) return {inf, inf, inf, -inf, -inf, -inf};
  // Centre and half-extent through the transform (Arvo): |A|·e bounds the moved box's half-extent.
  const Scene& scene = *array.scene;
  const MeshInstance& inst = scene.instances[i];
  const glm::dmat4 world = scene.instanceWorld(inst);
  const Bounds3d& object = array.meshBoxes[inst.mesh];
  const glm::dvec3 centre = 0.5 * (object.lo + object.hi), extent = 0.5 * (object.hi - object.lo);
  const glm::dvec3 c = glm::dvec3(world * glm::dvec4(centre, 1.0));
  const glm::dvec3 e = glm::abs(glm::dvec3(world[0])) * extent.x +
                       glm::abs(glm::dvec3(world[1])) * extent.y +
                       glm::abs(glm::dvec3(world[2])) * extent.z;
  // One float step outwards covers the rounding of these double sums.
  const glm::vec3 lo(c - e), hi(c + e);
  return {nextFloatDown(lo.x), nextFloatDown(lo.y), nextFloatDown(lo.z),
          nextFloatUp(hi.x),   nextFloatUp(hi.y),   nextFloatUp(hi.z)};
}

// The transforms, each placement's objectFromWorld after the instance's own inverse T·R·S, in
// double, and then the world boxes; in parallel.
inline void prepareInstanceTransforms(EmbreeInstanceArray& array) {
  const Scene& scene = *array.scene;
  array.objectFromWorld.resize(scene.instances.size());
  array.worldBoxes.resize(scene.instances.size());
  tbb::parallel_for(size_t(0), scene.instances.size(), [&](size_t i) {
    std::array<float, 12>& out = array.objectFromWorld[i];
    const MeshInstance& inst = scene.instances[i];
    const glm::dmat4& placement = scene.placements[inst.placement].objectFromWorld();
    const glm::dmat4 inverse = inst.hasLocal ? trsInverse(inst.local) * placement : placement;
    bool finite = array.meshScenes[inst.mesh] != nullptr;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) {
        out[size_t(3 * c + r)] = float(inverse[c][r]);
        finite = finite && std::isfinite(out[size_t(3 * c + r)]);
      }
    if (!finite) out[0] = std::numeric_limits<float>::quiet_NaN();
    array.worldBoxes[i] = instanceWorldBox(array, i);
  });
}

// Embree's bounds callback: the box prepareInstanceTransforms computed.
inline void instanceBounds(const RTCBoundsFunctionArguments* args) {
  const auto& array = *static_cast<const EmbreeInstanceArray*>(args->geometryUserPtr);
  const std::array<float, 6>& b = array.worldBoxes[args->primID];
  *args->bounds_o = RTCBounds{b[0], b[1], b[2], 0.0f, b[3], b[4], b[5], 0.0f};
}

// Lane i of `ray` in instance space (objectFromWorld m applied in double, rounded once), with its
// interval and id; false when the moved ray leaves Embree's range.
inline bool rayToObject(const std::array<float, 12>& m, RTCRayN* ray, unsigned N, unsigned i,
                        RTCRay& out) {
  out = rtcGetRayFromRayN(ray, N, i);
  const glm::dvec3 o(out.org_x, out.org_y, out.org_z), d(out.dir_x, out.dir_y, out.dir_z);
  float moved[6];
  for (int r = 0; r < 3; ++r) {
    moved[r] = float(double(m[size_t(r)]) * o.x + double(m[size_t(3 + r)]) * o.y +
                     double(m[size_t(6 + r)]) * o.z + double(m[size_t(9 + r)]));
    moved[3 + r] = float(double(m[size_t(r)]) * d.x + double(m[size_t(3 + r)]) * d.y +
                         double(m[size_t(6 + r)]) * d.z);
  }
  for (const float x : moved)
    if (!withinRayRange(x)) return false;
  out.org_x = moved[0];
  out.org_y = moved[1];
  out.org_z = moved[2];
  out.dir_x = moved[3];
  out.dir_y = moved[4];
  out.dir_z = moved[5];
  return true;
}

// Lane `lane` of a 16-wide packet from a single ray.
inline void putLane(RTCRay16& packet, unsigned lane, const RTCRay& r) {
  packet.org_x[lane] = r.org_x;
  packet.org_y[lane] = r.org_y;
  packet.org_z[lane] = r.org_z;
  packet.tnear[lane] = r.tnear;
  packet.dir_x[lane] = r.dir_x;
  packet.dir_y[lane] = r.dir_y;
  packet.dir_z[lane] = r.dir_z;
  packet.time[lane] = r.time;
  packet.tfar[lane] = r.tfar;
  packet.mask[lane] = r.mask;
  packet.id[lane] = r.id;
  packet.flags[lane] = r.flags;
}

// The active lanes of a callback's rays moved into instance i's space as one packet (N ≤ 16:
// Embree's widest); `valid` marks those moved within range.
inline bool packetToObject(const EmbreeInstanceArray& array, uint32_t i, const int* active,
                           RTCRayN* rays, unsigned N, RTCRay16& packet, int valid[16]) {
  bool any = false;
  for (unsigned lane = 0; lane < 16; ++lane) {
    RTCRay r{};
    valid[lane] =
        lane < N && active[lane] != 0 && rayToObject(array.objectFromWorld[i], rays, N, lane, r)
            ? -1
            : 0;
    if (!valid[lane]) r = RTCRay{0, 0, 0, 0, 0, 0, 1, 0, 0, ~0u, 0, 0};  // finite, unused
    putLane(packet, lane, r);
    any |= valid[lane] != 0;
  }
  return any;
}

// Closest hit: the active lanes traced through the instance's mesh scene as one packet (so a
// camera packet stays one), with the context's instance id set to the placement, so the hit
// (and any filter on the way) names it. t is the same along the moved ray (its direction is not
// renormalised).
inline void instanceIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto& array = *static_cast<const EmbreeInstanceArray*>(args->geometryUserPtr);
  const uint32_t i = args->primID;
  RTCScene mesh = array.meshScenes[array.scene->instances[i].mesh];
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, args->N);
  if (args->N == 1) {
    RTCRayHit rh;
    if (!rayToObject(array.objectFromWorld[i], rays, 1, 0, rh.ray)) return;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    args->context->instID[0] = i;
    rtcIntersect1(mesh, args->context, &rh);
    args->context->instID[0] = RTC_INVALID_GEOMETRY_ID;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    RTCRayN_tfar(rays, 1, 0) = rh.ray.tfar;
    rtcCopyHitToHitN(hits, &rh.hit, 1, 0);
    return;
  }
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  if (!packetToObject(array, i, args->valid, rays, args->N, rh.ray, valid)) return;
  for (unsigned lane = 0; lane < 16; ++lane) {
    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
  }
  args->context->instID[0] = i;
  rtcIntersect16(valid, mesh, args->context, &rh);
  args->context->instID[0] = RTC_INVALID_GEOMETRY_ID;
  for (unsigned lane = 0; lane < args->N; ++lane) {
    if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
    RTCRayN_tfar(rays, args->N, lane) = rh.ray.tfar[lane];
    const RTCHit hit = rtcGetHitFromHitN(reinterpret_cast<RTCHitN*>(&rh.hit), 16, lane);
    rtcCopyHitToHitN(hits, &hit, args->N, lane);
  }
}

// Occlusion: the same, through rtcOccluded1 or 16; the mesh's own filters see the moved rays,
// whose ids name the world-space rays in the shadow context.
inline void instanceOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto& array = *static_cast<const EmbreeInstanceArray*>(args->geometryUserPtr);
  const uint32_t i = args->primID;
  RTCScene mesh = array.meshScenes[array.scene->instances[i].mesh];
  constexpr float blocked = -std::numeric_limits<float>::infinity();
  if (args->N == 1) {
    RTCRay ray;
    if (!rayToObject(array.objectFromWorld[i], args->ray, 1, 0, ray)) return;
    args->context->instID[0] = i;
    rtcOccluded1(mesh, args->context, &ray);
    args->context->instID[0] = RTC_INVALID_GEOMETRY_ID;
    if (ray.tfar == blocked) RTCRayN_tfar(args->ray, 1, 0) = blocked;
    return;
  }
  alignas(64) RTCRay16 packet;
  alignas(64) int valid[16];
  if (!packetToObject(array, i, args->valid, args->ray, args->N, packet, valid)) return;
  args->context->instID[0] = i;
  rtcOccluded16(valid, mesh, args->context, &packet);
  args->context->instID[0] = RTC_INVALID_GEOMETRY_ID;
  for (unsigned lane = 0; lane < args->N; ++lane)
    if (valid[lane] && packet.tfar[lane] == blocked)
      RTCRayN_tfar(args->ray, args->N, lane) = blocked;
}

}  // namespace rt
