// Bare Embree for rt_overhead_bench: rt's rays through rtcIntersect/rtcOccluded, and a filter-free copy.
// The 1- and 16-wide queries convert rt::Ray in the loop; BareScene copies rt's Embree geometry.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

#include "analytic_shapes.h"
#include "overhead.h"
#include "ray.h"
#include "scene.h"

namespace overhead {

// The query loops are inline: the timed loops of overhead_runs.cpp call them, and their
// conversion from rt::Ray is part of what is timed.

inline void setRay(RTCRay& r, const rt::Ray& ray) {
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = 0.0f;
  r.tfar = ray.tMax;
  r.time = 0.0f;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

template <class Packet>
inline void setLane(Packet& r, size_t i, const rt::Ray& ray) {
  r.org_x[i] = ray.origin.x, r.org_y[i] = ray.origin.y, r.org_z[i] = ray.origin.z;
  r.dir_x[i] = ray.direction.x, r.dir_y[i] = ray.direction.y, r.dir_z[i] = ray.direction.z;
  r.tnear[i] = 0.0f;
  r.tfar[i] = ray.tMax;
  r.time[i] = 0.0f;
  r.mask[i] = ~0u;
  r.id[i] = unsigned(i);
  r.flags[i] = 0;
}

// What a bare closest-hit query returns; enough to compare with rt's answer.
struct BareHit {
  float t = kInf;
  unsigned geomID = RTC_INVALID_GEOMETRY_ID, primID = 0;
};

inline void bareIntersect1(RTCScene scene, const rt::Ray* rays, size_t n, RTCIntersectContextFlags flags, BareHit* out) {
  for (size_t i = 0; i < n; ++i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    RTCRayHit rh;
    setRay(rh.ray, rays[i]);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    const bool found = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;  // a miss leaves the hit untouched
    out[i] = {found ? rh.ray.tfar : kInf, rh.hit.geomID, found ? rh.hit.primID : 0u};
  }
}

// Consecutive groups of 16; the last may be partial (valid mask).
inline void bareIntersect16(RTCScene scene, const rt::Ray* rays, size_t n, BareHit* out) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      setLane(rh.ray, i, i < m ? rays[first + i] : rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f});
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &context, &rh);
    for (size_t i = 0; i < m; ++i) {
      const bool found = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      out[first + i] = {found ? rh.ray.tfar[i] : kInf, rh.hit.geomID[i], found ? rh.hit.primID[i] : 0u};
    }
  }
}

inline void bareOccluded1(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t i = 0; i < n; ++i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's transmittance()
    RTCRay r;
    setRay(r, rays[i]);
    rtcOccluded1(scene, &context, &r);
    blocked[i] = r.tfar == -kInf;
  }
}

inline void bareOccluded16(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      setLane(r, i, i < m ? rays[first + i] : rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f});
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's shadow packets
    rtcOccluded16(valid, scene, &context, &r);
    for (size_t i = 0; i < m; ++i) blocked[first + i] = r.tfar[i] == -kInf;
  }
}

// The bare copy of the geometry rt puts in Embree (meshes baked into world space and analytic
// shapes; planes stay outside, as in rt), with no occlusion filter on analytic shapes.
class BareScene {
 public:
  // Translucency::PassThrough: a translucent surface's hits are found and passed over, so answers
  // match rt's; Translucency::Blocks: every surface occludes (a plain any-hit query).
  enum class Translucency { PassThrough, Blocks };

  BareScene(const rt::Scene& scene, Translucency translucency);
  ~BareScene();
  BareScene(const BareScene&) = delete;
  BareScene& operator=(const BareScene&) = delete;

  RTCScene scene() const { return rtc_; }

 private:
  template <class Shape>
  struct Shapes {
    const rt::Scene* scene;
    const std::vector<Shape>* shapes;
    std::vector<uint8_t> opaque;
  };

  // A translucent mesh: the shadow ray goes on through every hit.
  static void passThrough(const RTCFilterFunctionNArguments* args);
  template <class Shape>
  static rt::AnalyticHits roots(const Shapes<Shape>& s, unsigned prim, RTCRayN* ray, unsigned N, unsigned i);
  template <class Shape>
  static void bounds(const RTCBoundsFunctionArguments* args);
  template <class Shape>
  static void intersect(const RTCIntersectFunctionNArguments* args);
  template <class Shape>
  static void occluded(const RTCOccludedFunctionNArguments* args);
  template <class Shape>
  void addShapes(const std::vector<Shape>& shapes);
  void commit(RTCGeometry g);

  const rt::Scene& scene_;
  Translucency translucency_;
  RTCDevice device_ = nullptr;
  RTCScene rtc_ = nullptr;
  std::vector<std::shared_ptr<void>> keep_;
};

}  // namespace overhead
