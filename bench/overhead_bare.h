// Bare Embree for rt_overhead_bench: rt's rays through rtcIntersect/rtcOccluded, and a filter-free
// copy. The 1- and 16-wide queries convert rt::Ray in the loop; BareScene copies rt's Embree
// geometry.
#pragma once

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

// What a bare closest-hit query returns; enough to compare with rt's answer.
struct BareHit {
  float t = kInf;
  unsigned geomID = RTC_INVALID_GEOMETRY_ID, primID = 0;
};

// rt::Ray as Embree's ray: mask −1, time 0, id and flags 0, tnear as given (0 for the bare
// queries; FLT_MIN for the ceiling, as rt with its ROBUST flag).
inline void setRay(RTCRay& r, const rt::Ray& ray, float tnear = 0.0f) {
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = tnear;
  r.tfar = ray.tMax;
  r.time = 0.0f;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

// The same into lane i of a packet (its id is the lane).
template <class Packet>
void setLane(Packet& r, size_t i, const rt::Ray& ray, float tnear = 0.0f) {
  r.org_x[i] = ray.origin.x, r.org_y[i] = ray.origin.y, r.org_z[i] = ray.origin.z;
  r.dir_x[i] = ray.direction.x, r.dir_y[i] = ray.direction.y, r.dir_z[i] = ray.direction.z;
  r.tnear[i] = tnear;
  r.tfar[i] = ray.tMax;
  r.time[i] = 0.0f;
  r.mask[i] = ~0u;
  r.id[i] = unsigned(i);
  r.flags[i] = 0;
}

// An inactive lane: a finite placeholder ray of no length.
template <class Packet>
void clearLane(Packet& r, size_t i, float tnear = 0.0f) {
  setLane(r, i, rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f}, tnear);
}

// The occlusion filter of a translucent mesh: the shadow ray goes on through every hit.
void passThrough(const RTCFilterFunctionNArguments* args);

// The bare queries, rt::Ray converted to Embree's ray in the loop (tnear 0, mask −1, a fresh
// context per query). Defined in overhead_bare.cpp; the timed loops call each once per chunk of
// rays.

// rtcIntersect1 on each ray, the context flags given (COHERENT for camera rays).
void bareIntersect1(RTCScene scene, const rt::Ray* rays, size_t n, RTCIntersectContextFlags flags,
                    BareHit* out);
// rtcIntersect16 (COHERENT) on consecutive groups of 16; the last may be partial (valid mask).
void bareIntersect16(RTCScene scene, const rt::Ray* rays, size_t n, BareHit* out);
// rtcOccluded1 (INCOHERENT, as rt's transmittance()): blocked[i] when ray i is occluded.
void bareOccluded1(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked);
// rtcOccluded16 (INCOHERENT, as rt's shadow packets) on consecutive groups of 16.
void bareOccluded16(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked);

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

  template <class Shape>
  static rt::AnalyticHits roots(const Shapes<Shape>& s, unsigned prim, RTCRayN* ray, unsigned N,
                                unsigned i);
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
