// What the Embree backend's geometries hand their callbacks (GeometryData, through the user
// pointer; ShadowContext, through the context), and the callbacks of the analytic user geometry
// and of the triangle meshes' filters. Private to the Embree backend: only
// embree_intersector.cpp includes it.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include <embree3/rtcore.h>

#include "analytic_shapes.h"
#include "backend_rules.h"
#include "embree_instance_array.h"
#include "shadow_accumulator.h"
#include "sphere_intersect_lanes.h"
#include "sphere_shape.h"

namespace rt {
namespace embree_callbacks {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

// What a geometry's callbacks need; reached through the geometry user pointer. The top scene's
// table holds one per geometry id (the instance array's entry only keeps the ids dense; its
// callbacks have EmbreeInstanceArray). Inside an instanced mesh's own scene the context's
// instance id names the placement (placementOf).
struct GeometryData {
  const Scene* scene = nullptr;
  ShapeKind kind = ShapeKind::None;
  uint32_t shape = 0;  // mesh index for triangles; unused for analytic shapes (primID is the shape)
  QuadraticForms forms;
  // Embree's own instance: its index in Scene::instances
  uint32_t instance = kNoInstance;
  // the geometry of an instanced mesh's own scene: how instance ids name placements
  const EmbreeInstanceArray* instances = nullptr;
};

// The placement an instance id (the context's, or a hit's) names.
inline uint32_t placementOf(const EmbreeInstanceArray& instances, uint32_t instanceId) {
  return instances.topLevel ? (*instances.topLevel)[instanceId].instance : instanceId;
}

// The placement a triangle candidate lies in: the one the context's instance id names inside an
// instanced mesh's scene, else none.
inline uint32_t contextInstance(const GeometryData& data, const RTCIntersectContext* context) {
  return data.instances ? placementOf(*data.instances, context->instID[0]) : kNoInstance;
}

// The object id a triangle crossing counts under: the placement's for an instanced mesh (the
// context's instance id is the instance geometry's id in the top scene), else the mesh's own.
inline uint32_t triangleObjectId(const GeometryData& data, const RTCIntersectContext* context) {
  const Scene& scene = *data.scene;
  const uint32_t instance = contextInstance(data, context);
  return instance != kNoInstance ? scene.instances[instance].objectId
                                 : scene.meshes[data.shape].objectId;
}

// The occlusion context: Embree's context first, so a callback's context pointer casts back.
// `crossings` holds one accumulator per ray of the query, indexed by the ray's id (0 for a
// single ray, the lane in a packet): Embree may regroup a packet's lanes before a callback,
// the id travels with the ray. `rays`: the world-space rays by the same id (inside an instance
// a callback sees the ray in object space).
struct ShadowContext {
  RTCIntersectContext base;
  ShadowAccumulator* crossings;
  const Ray* rays;
};

template <class Shape>
void analyticBoundsCallback(const RTCBoundsFunctionArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  glm::vec3 lo, hi;
  analyticBounds(shapesOf<Shape>(*data->scene)[args->primID], *data->scene, lo, hi);
  *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0.0f, hi.x, hi.y, hi.z, 0.0f};
}

// Flattened: the shape's routine inlined here, as when these callbacks were its only caller (the
// analytic loop calls it too, and GCC then kept it out of line: +2% instructions on whitted.json).
template <class Shape>
[[gnu::flatten]] AnalyticHits laneHits(const GeometryData& data, unsigned prim, RTCRayN* ray,
                                       unsigned N, unsigned i) {
  const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
  const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
  return intersectAnalytic(shapesOf<Shape>(*data.scene)[prim], *data.scene, o, d,
                           RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), data.forms);
}

// Lane i's roots where the lanes found none and flagged the inside rescue: the scalar routine's
// stable form finds none there too (the same bits), so intersectSphere would go straight on to
// sphere_detail::exitFromInside, which this calls alone.
inline AnalyticHits insideRescue(const Sphere& sphere, RTCRayN* ray, unsigned N, unsigned i) {
  const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
  const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
  return sphereHits(sphere_detail::exitFromInside(
      o, d, sphere.center, sphere.radius, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i)));
}

// For a packet of 8 or 16 rays against an untransformed sphere with the stable routine: each eight
// lanes' roots through sphere_intersect_lanes.h (the scalar routine's bits), found[k] set where
// lane first + k (active) has a root; a lane that may need the inside rescue, and whose origin
// passes the rescue's first test (insideLanes), runs the scalar rescue alone (insideRescue). False
// where the lanes do not apply: the caller runs the scalar routine per lane. Eight lanes with
// fewer active rays than this take the scalar routine per ray. Lanes at 1, 3 or more: the same
// 3.5% fewer instructions on whitted.json (callgrind), 0.97 of its render time.
inline constexpr int kMinLanes = 3;
template <class Shape>
bool sphereLaneHits(const GeometryData& data, unsigned prim, RTCRayN* ray, unsigned N,
                    const int* valid, unsigned first, AnalyticHits* out, bool* found) {
  if constexpr (!std::is_same_v<Shape, Sphere>) {
    return false;
  } else {
    const Sphere& sphere = data.scene->spheres[prim];
    if (N % kFloatLanes != 0 || sphere.transform != kNoTransform ||
        data.forms.sphere != QuadraticForm::Stable)
      return false;
    int active = 0;
    for (unsigned k = 0; k < kFloatLanes; ++k) active += valid[first + k] != 0;
    if (active < kMinLanes) return false;
    const float* f = reinterpret_cast<const float*>(ray);
    const auto lane = [&](unsigned row) {
      return FloatLanes(f + row * N + first, std::experimental::element_aligned);
    };
    // RTCRayN's rows: org x, y, z, tnear, dir x, y, z, time, tfar
    const RayLanes rays{lane(0), lane(1), lane(2), lane(4), lane(5), lane(6)};
    const SphereLaneRoots roots =
        intersectSphereLanes(rays, sphere.center, sphere.radius, lane(3), lane(8));
    // most lanes flagged for the rescue start outside (leaving the surface): no root there
    const unsigned inside =
        any_of(roots.rescue) ? insideLanes(rays, sphere.center, sphere.radius) : 0u;
    for (unsigned k = 0; k < kFloatLanes; ++k) {
      found[k] = false;
      if (valid[first + k] == 0 || !(roots.one[k] || roots.rescue[k])) continue;
      AnalyticHits& h = out[k];
      h = AnalyticHits{};
      h.count = laneRoots(roots, int(k), h.t);
      if (roots.rescue[k] && (inside >> k & 1u)) h = insideRescue(sphere, ray, N, first + k);
      found[k] = h.count > 0;
    }
    return true;
  }
}

// The N-wide callback runs the scalar routine per active lane. The hit's u carries the part
// (cap, face); the integrator rebuilds the normal from the scene, so Ng is left as a placeholder.
template <class Shape>
void analyticIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  AnalyticHits lanes[kFloatLanes];
  bool found[kFloatLanes];
  bool inLanes = false;
  for (unsigned i = 0; i < args->N; ++i) {
    if (i % kFloatLanes == 0)
      inLanes =
          sphereLaneHits<Shape>(*data, args->primID, ray, args->N, args->valid, i, lanes, found);
    if (inLanes && !found[i % kFloatLanes]) continue;
    if (!inLanes && args->valid[i] == 0) continue;
    const AnalyticHits hits =
        inLanes ? lanes[i % kFloatLanes] : laneHits<Shape>(*data, args->primID, ray, args->N, i);
    if (hits.count == 0) continue;
    RTCRayN_tfar(ray, args->N, i) = hits.t[0];
    RTCHitN_Ng_x(hit, args->N, i) = 0.0f;
    RTCHitN_Ng_y(hit, args->N, i) = 0.0f;
    RTCHitN_Ng_z(hit, args->N, i) = 1.0f;
    RTCHitN_u(hit, args->N, i) = float(hits.part[0]);
    RTCHitN_v(hit, args->N, i) = 0.0f;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

// Offers each root to the shadow rules (offerAnalytic) as its own candidate, directly: Embree
// calls no filter for user geometry on its own, and rt sets no context filter, so no candidate is
// built for rtcFilterOcclusion. A shadow query that reaches a translucent shape's roots needs a
// ShadowContext.
template <class Shape>
void analyticOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  const Scene& scene = *data->scene;
  const Shape& shape = shapesOf<Shape>(scene)[args->primID];
  // An opaque shape blocks at its first root, as offerAnalytic would answer.
  const bool opaque = !scene.materials[shape.material].translucent();
  AnalyticHits lanes[kFloatLanes];
  bool found[kFloatLanes];
  bool inLanes = false;
  for (unsigned i = 0; i < args->N; ++i) {
    if (i % kFloatLanes == 0)
      inLanes = sphereLaneHits<Shape>(*data, args->primID, args->ray, args->N, args->valid, i,
                                      lanes, found);
    if (inLanes && !found[i % kFloatLanes]) continue;
    if (!inLanes && args->valid[i] == 0) continue;
    const AnalyticHits hits = inLanes ? lanes[i % kFloatLanes]
                                      : laneHits<Shape>(*data, args->primID, args->ray, args->N, i);
    if (hits.count == 0) continue;
    if (opaque) {
      RTCRayN_tfar(args->ray, args->N, i) = -kInfinity;
      continue;
    }
    auto* context = reinterpret_cast<ShadowContext*>(args->context);
    const unsigned id = RTCRayN_id(args->ray, args->N, i);
    for (int k = 0; k < hits.count; ++k)
      if (offerAnalytic(scene, shape, args->primID, uint32_t(k), hits.part[k], hits.t[k],
                        context->rays[id], context->crossings[id]) == Offer::Blocks) {
        RTCRayN_tfar(args->ray, args->N, i) = -kInfinity;
        break;
      }
  }
}

// Shadow rays keep what a triangle candidate offers (backend_rules.h): a cut-out's transparent part
// and a translucent crossing are rejected, so traversal goes on; an opaque hit is accepted, which
// ends the query.
inline void triangleShadowFilter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  auto* context = reinterpret_cast<ShadowContext*>(args->context);
  const Scene& scene = *data->scene;
  const TriangleMesh& mesh = scene.meshes[data->shape];
  const uint32_t instance = contextInstance(*data, args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i),
                   id = RTCRayN_id(args->ray, args->N, i);
    const Offer offer = offerTriangle(
        scene, mesh, prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i),
        triangleObjectId(*data, args->context), trianglePlacement(data->shape, instance),
        RTCRayN_tfar(args->ray, args->N, i), context->rays[id], context->crossings[id]);
    if (offer != Offer::Blocks) args->valid[i] = 0;
  }
}

// A cut-out mesh's closest-hit filter: candidates where the coverage is below the cutoff do not
// count.
inline void cutoutIntersectFilter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  const TriangleMesh& mesh = data->scene->meshes[data->shape];
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    if (!acceptsHit(*data->scene, mesh, RTCHitN_primID(args->hit, args->N, i),
                    RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i)))
      args->valid[i] = 0;
  }
}

}  // namespace embree_callbacks
}  // namespace rt
