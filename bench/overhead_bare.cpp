// The bare copy of rt's Embree geometry for rt_overhead_bench: meshes and analytic shapes, no rt filters.
#include "overhead_bare.h"

#include <stdexcept>

namespace overhead {

// A translucent mesh: the shadow ray goes on through every hit.
void BareScene::passThrough(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

template <class Shape>
rt::AnalyticHits BareScene::roots(const Shapes<Shape>& s, unsigned prim, RTCRayN* ray, unsigned N, unsigned i) {
  const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
  const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
  return rt::intersectAnalytic((*s.shapes)[prim], *s.scene, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i));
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
    data->opaque.push_back(translucency_ == Translucency::Blocks || !scene_.materials[shape.material].translucent());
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
  if (!scene.instances.empty()) throw std::runtime_error("the bare copy does not place mesh instances");
  device_ = rtcNewDevice("verbose=0");
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  rtc_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_MEDIUM);  // rt's default
  for (const rt::TriangleMesh& mesh : scene.meshes) {
    if (mesh.triangles.empty()) continue;
    const rt::Material& m = scene.materials[mesh.material];
    if (m.cutout()) throw std::runtime_error("the bare copy has no cut-out meshes");
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                               sizeof(glm::vec3), mesh.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                               sizeof(glm::uvec3), mesh.triangles.size());
    if (m.translucent() && translucency == Translucency::PassThrough)
      rtcSetGeometryOccludedFilterFunction(g, passThrough);
    commit(g);
  }
  addShapes<rt::Sphere>(scene.spheres);
  addShapes<rt::Cylinder>(scene.cylinders);
  addShapes<rt::Box>(scene.boxes);
  rtcCommitScene(rtc_);
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw std::runtime_error("Embree failed to build the bare copy");
}

BareScene::~BareScene() {
  rtcReleaseScene(rtc_);
  rtcReleaseDevice(device_);
}

}  // namespace overhead
