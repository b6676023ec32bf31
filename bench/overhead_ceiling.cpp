// The fixed ceiling of rt_overhead_bench (overhead_ceiling.h says what it holds and why).
#include "overhead_ceiling.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "overhead_bare.h"

namespace overhead {

namespace {

// rt's sphere routine for float rays as it was at commit 8995596 (geometry/sphere_intersect.h:
// intersectSphere with QuadraticForm::Stable), copied so that the ceiling stays fixed.
namespace frozen {

template <class T>
constexpr T gamma(int n) {
  constexpr T u = std::numeric_limits<T>::epsilon() * T(0.5);
  return (T(n) * u) / (T(1) - T(n) * u);
}

struct Roots {
  int count = 0;
  float t[2] = {0, 0};
};

Roots stable(const glm::vec3& o, const glm::vec3& d, const glm::vec3& center, float radius,
             float tMin, float tMax) {
  Roots result;
  const glm::vec3 f = o - center;
  const float a = glm::dot(d, d);
  if (!(a > 0.0f)) return result;
  const float bHalf = -glm::dot(f, d);
  const glm::vec3 l = f + (bHalf / a) * d;
  const float r2 = radius * radius;
  const float disc = a * (r2 - glm::dot(l, l));
  if (disc < 0.0f) return result;
  const float c = glm::dot(f, f) - r2;
  const float q = bHalf + std::copysign(std::sqrt(disc), bHalf);
  if (q == 0.0f) return result;
  float t0 = c / q;
  float t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  const float cError = gamma<float>(6) * (glm::dot(f, f) + r2);
  const float base = cError / std::abs(q);
  for (float t : {t0, t1}) {
    const float tError = base + gamma<float>(8) * std::abs(t);
    if (t > tMin && t > tError && t < tMax) result.t[result.count++] = t;
  }
  return result;
}

Roots exitFromInside(const glm::vec3& o, const glm::vec3& d, const glm::vec3& center, float radius,
                     float tMin, float tMax) {
  using V = glm::dvec3;
  Roots result;
  const V f = V(o) - V(center);
  const double ff = glm::dot(f, f), r2 = double(radius) * double(radius);
  const double c = ff - r2;
  if (!(c < -gamma<double>(6) * (ff + r2))) return result;
  const V dw(d);
  const double a = glm::dot(dw, dw);
  if (!(a > 0.0)) return result;
  const double bHalf = -glm::dot(f, dw);
  const bool heading = bHalf >= -double(gamma<float>(8)) *
                                    glm::dot(glm::abs(V(o)) + glm::abs(V(center)), glm::abs(dw));
  if (!heading && !(-c > double(gamma<float>(8)) * (ff + r2))) return result;
  const double root = std::sqrt(bHalf * bHalf - a * c);
  const float t = float(bHalf >= 0.0 ? (bHalf + root) / a : c / (bHalf - root));
  if (t > tMin && t < tMax) result.t[result.count++] = t;
  return result;
}

Roots sphere(const glm::vec3& o, const glm::vec3& d, const glm::vec3& center, float radius,
             float tMin, float tMax) {
  const Roots r = stable(o, d, center, radius, tMin, tMax);
  return r.count > 0 ? r : exitFromInside(o, d, center, radius, tMin, tMax);
}

// rt's intersectPlane of that commit (geometry/plane_intersect.h).
double plane(const glm::dvec3& point, const glm::dvec3& n, const glm::vec3& o, const glm::vec3& d,
             double tMax) {
  const double nd = glm::dot(n, glm::dvec3(d));
  if (nd == 0.0) return -1.0;
  const double t = glm::dot(n, point - glm::dvec3(o)) / nd;
  return (t > 0.0 && t < tMax) ? t : -1.0;
}

}  // namespace frozen

constexpr float kTNear = std::numeric_limits<float>::min();  // rt's with the ROBUST flag
constexpr unsigned kInvalid = RTC_INVALID_GEOMETRY_ID;

}  // namespace

struct Ceiling::Spheres {
  std::vector<rt::Sphere> shapes;
  std::vector<uint8_t> opaque;

  frozen::Roots roots(unsigned prim, RTCRayN* ray, unsigned N, unsigned i) const {
    const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    const rt::Sphere& s = shapes[prim];
    return frozen::sphere(o, d, s.center, s.radius, RTCRayN_tnear(ray, N, i),
                          RTCRayN_tfar(ray, N, i));
  }

  static void bounds(const RTCBoundsFunctionArguments* args) {
    const auto& s = static_cast<const Spheres*>(args->geometryUserPtr)->shapes[args->primID];
    // rt's analyticBounds of that commit: the box padded by a relative 1e-6.
    const glm::dvec3 lo = glm::dvec3(s.center) - double(s.radius),
                     hi = glm::dvec3(s.center) + double(s.radius);
    const double pad = 1e-6 * (glm::length(hi - lo) + std::max(glm::length(lo), glm::length(hi)));
    const glm::vec3 l(lo - pad), h(hi + pad);
    *args->bounds_o = RTCBounds{l.x, l.y, l.z, 0.0f, h.x, h.y, h.z, 0.0f};
  }

  static void intersect(const RTCIntersectFunctionNArguments* args) {
    const auto& self = *static_cast<const Spheres*>(args->geometryUserPtr);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
      if (!args->valid[i]) continue;
      const frozen::Roots r = self.roots(args->primID, ray, args->N, i);
      if (r.count == 0) continue;
      RTCRayN_tfar(ray, args->N, i) = r.t[0];
      RTCHitN_Ng_x(hit, args->N, i) = 0.0f;
      RTCHitN_Ng_y(hit, args->N, i) = 0.0f;
      RTCHitN_Ng_z(hit, args->N, i) = 1.0f;
      RTCHitN_u(hit, args->N, i) = 0.0f;
      RTCHitN_v(hit, args->N, i) = 0.0f;
      RTCHitN_primID(hit, args->N, i) = args->primID;
      RTCHitN_geomID(hit, args->N, i) = args->geomID;
      RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
    }
  }

  // An opaque sphere's root occludes; a translucent one's roots are found and passed over.
  static void occluded(const RTCOccludedFunctionNArguments* args) {
    const auto& self = *static_cast<const Spheres*>(args->geometryUserPtr);
    const bool opaque = self.opaque[args->primID];
    for (unsigned i = 0; i < args->N; ++i) {
      if (!args->valid[i]) continue;
      const int count = self.roots(args->primID, args->ray, args->N, i).count;
      asm volatile("" : : "r"(count));
      if (opaque && count > 0) RTCRayN_tfar(args->ray, args->N, i) = -kInf;
    }
  }
};

Ceiling::Ceiling(const rt::Scene& scene) {
  if (!scene.instances.empty()) throw std::runtime_error("the ceiling places no mesh instances");
  if (!scene.cylinders.empty() || !scene.boxes.empty())
    throw std::runtime_error("the ceiling holds meshes, spheres and planes only");
  device_ = rtcNewDevice("verbose=0");
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  rtc_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_MEDIUM);
  rtcSetSceneFlags(rtc_, RTC_SCENE_FLAG_ROBUST);
  addMeshes(scene);
  addSpheres(scene);
  rtcCommitScene(rtc_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the ceiling's scene");
  for (const rt::Plane& p : scene.planes)
    planes_.push_back(
        {glm::dvec3(p.point), glm::dvec3(p.normal), !scene.materials[p.material].translucent()});
}

Ceiling::~Ceiling() {
  rtcReleaseScene(rtc_);
  rtcReleaseDevice(device_);
}

void Ceiling::addMeshes(const rt::Scene& scene) {
  for (size_t k = 0; k < scene.meshes.size(); ++k) {
    const rt::TriangleMesh& mesh = scene.meshes[k];
    if (mesh.triangles.empty()) continue;
    const rt::Material& m = scene.materials[mesh.material];
    if (m.cutout()) throw std::runtime_error("the ceiling has no cut-out meshes");
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh.positions.data(), 0, sizeof(glm::vec3), mesh.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(),
                               0, sizeof(glm::uvec3), mesh.triangles.size());
    if (m.translucent()) rtcSetGeometryOccludedFilterFunction(g, passThrough);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
    geometries_.resize(std::max<size_t>(geometries_.size(), id + 1));
    geometries_[id] = {rt::ShapeKind::Triangle, uint32_t(k)};
  }
}

void Ceiling::addSpheres(const rt::Scene& scene) {
  if (scene.spheres.empty()) return;
  spheres_ = std::make_unique<Spheres>();
  for (const rt::Sphere& s : scene.spheres) {
    if (s.transform != rt::kNoTransform)
      throw std::runtime_error("the ceiling holds unmoved spheres only");
    spheres_->shapes.push_back(s);
    spheres_->opaque.push_back(!scene.materials[s.material].translucent());
  }
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(scene.spheres.size()));
  rtcSetGeometryUserData(g, spheres_.get());
  rtcSetGeometryBoundsFunction(g, Spheres::bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, Spheres::intersect);
  rtcSetGeometryOccludedFunction(g, Spheres::occluded);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(rtc_, g);
  rtcReleaseGeometry(g);
  geometries_.resize(std::max<size_t>(geometries_.size(), id + 1));
  geometries_[id] = {rt::ShapeKind::Sphere, 0};
}

void Ceiling::toHit(unsigned geomID, unsigned primID, float t, CeilingHit& hit) const {
  hit = CeilingHit{};
  if (geomID == kInvalid) return;
  const Geometry& g = geometries_[geomID];
  hit = {t, g.kind, g.kind == rt::ShapeKind::Sphere ? uint32_t(primID) : g.shape};
}

// As rt's closestPlane: each plane in turn lowers tMax (in float, the query's precision).
void Ceiling::closestPlane(const rt::Ray& ray, CeilingHit& hit) const {
  float tMax = hit.kind != rt::ShapeKind::None ? hit.t : ray.tMax;
  for (size_t i = 0; i < planes_.size(); ++i) {
    const double t =
        frozen::plane(planes_[i].point, planes_[i].normal, ray.origin, ray.direction, tMax);
    if (t > 0.0 && float(t) > 0.0f) {
      tMax = float(t);
      hit = {float(t), rt::ShapeKind::Plane, uint32_t(i)};
    }
  }
}

bool Ceiling::planesBlock(const rt::Ray& ray) const {
  for (const PlaneData& p : planes_)
    if (p.opaque && frozen::plane(p.point, p.normal, ray.origin, ray.direction, ray.tMax) > 0.0)
      return true;
  return false;
}

void Ceiling::closest1(const rt::Ray& ray, CeilingHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRayHit rh;
  setRay(rh.ray, ray, kTNear);
  rh.hit.geomID = kInvalid;
  rh.hit.instID[0] = kInvalid;
  rtcIntersect1(rtc_, &context, &rh);
  toHit(rh.hit.geomID, rh.hit.primID, rh.ray.tfar, hit);
  closestPlane(ray, hit);
}

void Ceiling::closest16(const rt::Ray* rays, size_t n, CeilingHit* hits) const {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kLanes];
  for (size_t i = 0; i < kLanes; ++i) {
    valid[i] = i < n ? -1 : 0;
    if (i < n)
      setLane(rh.ray, i, rays[i], kTNear);
    else
      clearLane(rh.ray, i, kTNear);
    rh.hit.geomID[i] = kInvalid;
    rh.hit.instID[0][i] = kInvalid;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, rtc_, &context, &rh);
  for (size_t i = 0; i < n; ++i) {
    toHit(rh.hit.geomID[i], rh.hit.primID[i], rh.ray.tfar[i], hits[i]);
    closestPlane(rays[i], hits[i]);
  }
}

void Ceiling::blocked1(const rt::Ray& ray, uint8_t& blocked) const {
  if (planesBlock(ray)) {
    blocked = 1;
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  setRay(r, ray, kTNear);
  rtcOccluded1(rtc_, &context, &r);
  blocked = r.tfar == -kInf;
}

void Ceiling::blocked16(const rt::Ray* rays, size_t n, uint8_t* blocked) const {
  alignas(64) RTCRay16 r;
  alignas(64) int valid[kLanes];
  bool any = false;
  for (size_t i = 0; i < kLanes; ++i) {
    const bool byPlane = i < n && planesBlock(rays[i]);
    valid[i] = i < n && !byPlane ? -1 : 0;
    any |= valid[i] != 0;
    if (valid[i])
      setLane(r, i, rays[i], kTNear);
    else
      clearLane(r, i, kTNear);
  }
  if (any) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded16(valid, rtc_, &context, &r);
  }
  for (size_t i = 0; i < n; ++i) blocked[i] = !valid[i] || r.tfar[i] == -kInf;
}

void Ceiling::replayTile(const RenderReplay& replay, size_t tile, CeilingAnswers& out) const {
  for (uint32_t c = replay.tiles[tile]; c < replay.tiles[tile + 1]; ++c) {
    const ReplayCall& call = replay.calls[c];
    const rt::Ray* rays = replay.rays.data() + call.first;
    if (!call.coherent) {
      if (call.shadow)
        blocked1(*rays, out.blocked[call.first]);
      else
        closest1(*rays, out.hits[call.first]);
      continue;
    }
    for (uint32_t k = 0; k < call.count; k += kLanes) {
      const size_t n = std::min<size_t>(kLanes, call.count - k);
      if (call.shadow)
        blocked16(rays + k, n, out.blocked.data() + call.first + k);
      else
        closest16(rays + k, n, out.hits.data() + call.first + k);
    }
  }
}

std::string compareCeiling(const RenderReplay& replay, const CeilingAnswers& answers) {
  size_t closest = 0, shadow = 0, closestBad = 0, shadowBad = 0;
  for (const ReplayCall& call : replay.calls)
    for (uint32_t i = call.first; i < call.first + call.count; ++i) {
      if (call.shadow) {
        const rt::Color& c = replay.transmitted[i];
        const bool black = c.x == 0.0f && c.y == 0.0f && c.z == 0.0f;
        ++shadow;
        shadowBad += size_t(black != (answers.blocked[i] != 0));
        continue;
      }
      const rt::Hit& h = replay.hits[i];
      const CeilingHit& b = answers.hits[i];
      ++closest;
      const bool same = h.kind == b.kind &&
                        (!h.found() || (h.shape == b.shape && std::memcmp(&h.t, &b.t, 4) == 0));
      closestBad += size_t(!same);
    }
  if (closestBad == 0 && shadowBad == 0) return "";
  return std::to_string(closestBad) + " of " + std::to_string(closest) + " closest-hit rays and " +
         std::to_string(shadowBad) + " of " + std::to_string(shadow) + " shadow rays differ";
}

}  // namespace overhead
