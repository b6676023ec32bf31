// Bare Embree for rt_overhead_bench: the 1- and 16-wide queries, and the filter-free copy of rt's
// geometry.
#include "overhead_bare.h"

#include <algorithm>
#include <stdexcept>

namespace overhead {

void bareIntersect1(RTCScene scene, const rt::Ray* rays, size_t n, RTCIntersectContextFlags flags,
                    BareHit* out) {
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
void bareIntersect16(RTCScene scene, const rt::Ray* rays, size_t n, BareHit* out) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      if (i < m)
        setLane(rh.ray, i, rays[first + i]);
      else
        clearLane(rh.ray, i);
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &context, &rh);
    for (size_t i = 0; i < m; ++i) {
      const bool found = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      out[first + i] = {found ? rh.ray.tfar[i] : kInf, rh.hit.geomID[i],
                        found ? rh.hit.primID[i] : 0u};
    }
  }
}

void bareOccluded1(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t i = 0; i < n; ++i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's transmittance()
    RTCRay r;
    setRay(r, rays[i]);
    rtcOccluded1(scene, &context, &r);
    blocked[i] = r.tfar == -kInf;
  }
}

void bareOccluded16(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      if (i < m)
        setLane(r, i, rays[first + i]);
      else
        clearLane(r, i);
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's shadow packets
    rtcOccluded16(valid, scene, &context, &r);
    for (size_t i = 0; i < m; ++i) blocked[first + i] = r.tfar[i] == -kInf;
  }
}

void passThrough(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

template <class Shape>
rt::AnalyticHits BareScene::roots(const Shapes<Shape>& s, unsigned prim, RTCRayN* ray, unsigned N,
                                  unsigned i) {
  const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
  const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
  return rt::intersectAnalytic((*s.shapes)[prim], *s.scene, o, d, RTCRayN_tnear(ray, N, i),
                               RTCRayN_tfar(ray, N, i));
}

template <class Shape>
void BareScene::bounds(const RTCBoundsFunctionArguments* args) {
  const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
  glm::vec3 lo, hi;
  rt::analyticBounds((*s.shapes)[args->primID], *s.scene, lo, hi);
  *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0.0f, hi.x, hi.y, hi.z, 0.0f};
}

template <class Shape>
void BareScene::intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (!args->valid[i]) continue;
    const rt::AnalyticHits h = roots(s, args->primID, ray, args->N, i);
    if (h.count == 0) continue;
    RTCRayN_tfar(ray, args->N, i) = h.t[0];
    RTCHitN_Ng_x(hit, args->N, i) = 0.0f;
    RTCHitN_Ng_y(hit, args->N, i) = 0.0f;
    RTCHitN_Ng_z(hit, args->N, i) = 1.0f;
    RTCHitN_u(hit, args->N, i) = float(h.part[0]);
    RTCHitN_v(hit, args->N, i) = 0.0f;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

template <class Shape>
void BareScene::occluded(const RTCOccludedFunctionNArguments* args) {
  const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
  const bool opaque = s.opaque[args->primID];
  for (unsigned i = 0; i < args->N; ++i) {
    if (!args->valid[i]) continue;
    const int count = roots(s, args->primID, args->ray, args->N, i).count;
    asm volatile("" : : "r"(count));  // a translucent shape's roots are computed too, as rt does
    if (opaque && count > 0) RTCRayN_tfar(args->ray, args->N, i) = -kInf;
  }
}

template <class Shape>
void BareScene::addShapes(const std::vector<Shape>& shapes) {
  if (shapes.empty()) return;
  auto data = std::make_shared<Shapes<Shape>>(Shapes<Shape>{&scene_, &shapes, {}});
  for (const Shape& shape : shapes)
    data->opaque.push_back(translucency_ == Translucency::Blocks ||
                           !scene_.materials[shape.material].translucent());
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(shapes.size()));
  rtcSetGeometryUserData(g, data.get());
  rtcSetGeometryBoundsFunction(g, bounds<Shape>, nullptr);
  rtcSetGeometryIntersectFunction(g, intersect<Shape>);
  rtcSetGeometryOccludedFunction(g, occluded<Shape>);
  commit(g);
  keep_.push_back(std::move(data));
}

void BareScene::commit(RTCGeometry g) {
  rtcCommitGeometry(g);
  rtcAttachGeometry(rtc_, g);
  rtcReleaseGeometry(g);
}

BareScene::BareScene(const rt::Scene& scene, Translucency translucency)
    : scene_(scene), translucency_(translucency) {
  if (!scene.instances.empty())
    throw std::runtime_error("the bare copy does not place mesh instances");
  device_ = rtcNewDevice("verbose=0");
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  rtc_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_MEDIUM);  // rt's default
  for (const rt::TriangleMesh& mesh : scene.meshes) {
    if (mesh.triangles.empty()) continue;
    const rt::Material& m = scene.materials[mesh.material];
    if (m.cutout()) throw std::runtime_error("the bare copy has no cut-out meshes");
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh.positions.data(), 0, sizeof(glm::vec3), mesh.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(),
                               0, sizeof(glm::uvec3), mesh.triangles.size());
    if (m.translucent() && translucency == Translucency::PassThrough)
      rtcSetGeometryOccludedFilterFunction(g, passThrough);
    commit(g);
  }
  addShapes<rt::Sphere>(scene.spheres);
  addShapes<rt::Cylinder>(scene.cylinders);
  addShapes<rt::Box>(scene.boxes);
  rtcCommitScene(rtc_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the bare copy");
}

BareScene::~BareScene() {
  rtcReleaseScene(rtc_);
  rtcReleaseDevice(device_);
}

}  // namespace overhead
