// The fixed ceiling of rt_overhead_bench: bare Embree on the geometry as rt traced it at commit
// 8995596, replaying the calls of one whole rt::render in their own order.
//
// Fixed once so that it does not move with rt's own work: RTC_SCENE_FLAG_ROBUST, medium build
// quality and tnear = FLT_MIN (rt's defaults then); meshes share rt's arrays; spheres are one
// Embree user geometry whose callbacks run a copy of rt's float sphere routine of that commit
// (the cancellation-free quadratic and the exit from inside), kept here so that a later change to
// rt's routine does not change the ceiling; the planes are tested beside Embree in double as rt
// tested them (after the traversal for a closest hit, before it for a shadow ray). Closest hits of
// a coherent call (a tile's camera rays) go as rtcIntersect16 packets (COHERENT), of a single call
// through rtcIntersect1 (INCOHERENT); shadow rays of a coherent call (a tile's rays to one light)
// as rtcOccluded16 packets, single ones through rtcOccluded1, both INCOHERENT. No shading, no
// transmittance product: a translucent surface is found and passed over.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <embree3/rtcore.h>

#include "overhead.h"
#include "overhead_record.h"
#include "ray.h"
#include "scene.h"

namespace overhead {

// What the ceiling answers for a closest-hit ray, comparable with rt's Hit.
struct CeilingHit {
  float t = kInf;
  rt::ShapeKind kind = rt::ShapeKind::None;
  uint32_t shape = 0;  // the mesh, sphere or plane
};

// The ceiling's answers to every ray of a RenderReplay, by the ray's index.
struct CeilingAnswers {
  std::vector<CeilingHit> hits;  // closest-hit rays
  std::vector<uint8_t> blocked;  // shadow rays
  explicit CeilingAnswers(size_t rays = 0) : hits(rays), blocked(rays) {}
};

class Ceiling {
 public:
  // Throws std::runtime_error for what it does not hold: mesh instances, cut-out meshes,
  // cylinders, boxes and moved spheres.
  explicit Ceiling(const rt::Scene& scene);
  ~Ceiling();
  Ceiling(const Ceiling&) = delete;
  Ceiling& operator=(const Ceiling&) = delete;

  // Every call of tile `tile` of `replay`, in order; the answers go to out at the rays' indices.
  void replayTile(const RenderReplay& replay, size_t tile, CeilingAnswers& out) const;

  struct Spheres;  // the user geometry's data (overhead_ceiling.cpp)

 private:
  void closest1(const rt::Ray& ray, CeilingHit& hit) const;
  void closest16(const rt::Ray* rays, size_t n, CeilingHit* hits) const;
  void blocked1(const rt::Ray& ray, uint8_t& blocked) const;
  void blocked16(const rt::Ray* rays, size_t n, uint8_t* blocked) const;
  void closestPlane(const rt::Ray& ray, CeilingHit& hit) const;
  bool planesBlock(const rt::Ray& ray) const;
  void toHit(unsigned geomID, unsigned primID, float t, CeilingHit& hit) const;
  void addMeshes(const rt::Scene& scene);
  void addSpheres(const rt::Scene& scene);

  struct Geometry {
    rt::ShapeKind kind;
    uint32_t shape;  // the mesh; spheres are their primID
  };
  struct PlaneData {
    glm::dvec3 point, normal;
    bool opaque;
  };
  RTCDevice device_ = nullptr;
  RTCScene rtc_ = nullptr;
  std::vector<Geometry> geometries_;  // by geomID
  std::vector<PlaneData> planes_;
  std::unique_ptr<Spheres> spheres_;
};

// How the ceiling's answers compare with rt's on the same rays: "" when they agree on every ray
// (the same kind, shape and t bits for a closest hit; blocked exactly where rt's transmittance is
// black), else the count of rays that differ.
std::string compareCeiling(const RenderReplay& replay, const CeilingAnswers& answers);

}  // namespace overhead
