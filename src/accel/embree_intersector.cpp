#include "embree_intersector.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "analytic_shapes.h"
#include "coverage.h"
#include "plane_intersect.h"
#include "shadow_accumulator.h"

namespace rt {

namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// What a geometry's callbacks need; reached through the geometry user pointer. The top scene's
// table holds one per geometry id; an instance's entry names its placement, and the triangle
// geometry inside an instanced mesh's own scene reaches the top table to map the context's
// instance id back to that placement.
struct GeometryData {
  const Scene* scene = nullptr;
  ShapeKind kind = ShapeKind::None;
  uint32_t shape = 0;  // mesh index for triangles; unused for analytic shapes (primID is the shape)
  QuadraticForms forms;
  uint32_t instance = kNoInstance;                    // an instance geometry: its index in Scene::instances
  const std::vector<GeometryData>* topLevel = nullptr;  // the top scene's table, for instanced meshes
};

// The object id a triangle crossing counts under: the placement's for an instanced mesh (the
// context's instance id is the instance geometry's id in the top scene), else the mesh's own.
uint32_t triangleObjectId(const GeometryData& data, const RTCIntersectContext* context) {
  const Scene& scene = *data.scene;
  if (data.topLevel && context->instID[0] != RTC_INVALID_GEOMETRY_ID)
    return scene.instances[(*data.topLevel)[context->instID[0]].instance].objectId;
  return scene.meshes[data.shape].objectId;
}

// The occlusion context: Embree's context first, so a callback's context pointer casts back.
// `crossings` holds one accumulator per ray of the query, indexed by the ray's id (0 for a
// single ray, the lane in a packet): Embree may regroup a packet's lanes before a callback,
// the id travels with the ray.
struct ShadowContext {
  RTCIntersectContext base;
  ShadowAccumulator* crossings;
};

// Embree reports errors through this callback; we keep the first message and throw it from our
// own code after the call returns, never through Embree's frames.
struct DeviceErrors {
  std::string first;
};

void deviceError(void* user, RTCError code, const char* message) {
  auto* errors = static_cast<DeviceErrors*>(user);
  if (errors->first.empty()) errors->first = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

// The analytic shapes of one kind, as Embree sees them: one user geometry per kind, one
// primitive per shape.
template <class Shape>
const std::vector<Shape>& shapesOf(const Scene& scene);
template <>
const std::vector<Sphere>& shapesOf<Sphere>(const Scene& scene) { return scene.spheres; }
template <>
const std::vector<Cylinder>& shapesOf<Cylinder>(const Scene& scene) { return scene.cylinders; }
template <>
const std::vector<Box>& shapesOf<Box>(const Scene& scene) { return scene.boxes; }

template <class Shape>
void analyticBoundsCallback(const RTCBoundsFunctionArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  glm::vec3 lo, hi;
  analyticBounds(shapesOf<Shape>(*data->scene)[args->primID], *data->scene, lo, hi);
  args->bounds_o->lower_x = lo.x;
  args->bounds_o->lower_y = lo.y;
  args->bounds_o->lower_z = lo.z;
  args->bounds_o->upper_x = hi.x;
  args->bounds_o->upper_y = hi.y;
  args->bounds_o->upper_z = hi.z;
}

template <class Shape>
AnalyticHits laneHits(const GeometryData& data, unsigned prim, RTCRayN* ray, unsigned N, unsigned i) {
  const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
  const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
  return intersectAnalytic(shapesOf<Shape>(*data.scene)[prim], *data.scene, o, d, RTCRayN_tnear(ray, N, i),
                           RTCRayN_tfar(ray, N, i), data.forms);
}

// The N-wide callback runs the scalar routine per active lane. The hit's u carries the part
// (cap, face); the integrator rebuilds the normal from the scene, so Ng is left as a placeholder.
template <class Shape>
void analyticIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const AnalyticHits hits = laneHits<Shape>(*data, args->primID, ray, args->N, i);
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

// Offers each root to the occlusion filter as its own candidate (filters are not called
// automatically for user geometry); the root index travels in the hit's u.
template <class Shape>
void analyticOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const AnalyticHits hits = laneHits<Shape>(*data, args->primID, args->ray, args->N, i);
    for (int k = 0; k < hits.count; ++k) {
      RTCRay single = rtcGetRayFromRayN(args->ray, args->N, i);
      single.tfar = hits.t[k];
      RTCHit candidate{};
      candidate.u = float(k);
      candidate.primID = args->primID;
      candidate.geomID = args->geomID;
      candidate.instID[0] = args->context->instID[0];
      int valid = -1;
      const RTCFilterFunctionNArguments filterArgs{&valid, args->geometryUserPtr, args->context,
                                                   reinterpret_cast<RTCRayN*>(&single),
                                                   reinterpret_cast<RTCHitN*>(&candidate), 1};
      rtcFilterOcclusion(args, &filterArgs);
      if (valid != 0) {
        RTCRayN_tfar(args->ray, args->N, i) = -kInfinity;
        break;
      }
    }
  }
}

template <class Shape>
void shapeIdentity(const Scene& scene, unsigned prim, uint32_t& objectId, uint32_t& material) {
  const Shape& shape = shapesOf<Shape>(scene)[prim];
  objectId = shape.objectId;
  material = shape.material;
}

// Records a translucent surface's crossing and rejects the hit, so traversal goes on. On a cut-out
// mesh a candidate the coverage rejects is dropped first, as if the surface were not there.
void shadowFilter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  auto* context = reinterpret_cast<ShadowContext*>(args->context);
  const Scene& scene = *data->scene;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    const float t = RTCRayN_tfar(args->ray, args->N, i);
    if (data->kind == ShapeKind::Triangle) {
      const TriangleMesh& mesh = scene.meshes[data->shape];
      const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
      if (!acceptsHit(scene, mesh, prim, u, v)) {
        args->valid[i] = 0;
        continue;
      }
      if (!scene.materials[mesh.material].translucent()) continue;  // opaque: accept, which ends the query
      const uint32_t instance = data->topLevel && args->context->instID[0] != RTC_INVALID_GEOMETRY_ID
                                    ? (*data->topLevel)[args->context->instID[0]].instance
                                    : kNoInstance;
      context->crossings[RTCRayN_id(args->ray, args->N, i)].add(
          triangleObjectId(*data, args->context), prim, trianglePlacement(data->shape, instance), t,
          transmitAt(scene, mesh, prim, u, v));
      args->valid[i] = 0;
      continue;
    }
    uint32_t objectId = 0, material = 0;
    switch (data->kind) {
      case ShapeKind::Sphere: shapeIdentity<Sphere>(scene, prim, objectId, material); break;
      case ShapeKind::Cylinder: shapeIdentity<Cylinder>(scene, prim, objectId, material); break;
      default: shapeIdentity<Box>(scene, prim, objectId, material); break;
    }
    const Material& m = scene.materials[material];
    if (!m.translucent()) continue;
    const uint32_t root = uint32_t(RTCHitN_u(args->hit, args->N, i));
    context->crossings[RTCRayN_id(args->ray, args->N, i)].add(objectId, prim, root, t, m.transmit);
    args->valid[i] = 0;
  }
}

// A cut-out mesh's closest-hit filter: candidates where the coverage is below the cutoff do not count.
void cutoutIntersectFilter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  const TriangleMesh& mesh = data->scene->meshes[data->shape];
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    if (!acceptsHit(*data->scene, mesh, RTCHitN_primID(args->hit, args->N, i), RTCHitN_u(args->hit, args->N, i),
                    RTCHitN_v(args->hit, args->N, i)))
      args->valid[i] = 0;
  }
}

// Bytes the device holds: Embree reports each allocation (> 0) and release (< 0), possibly from
// several build threads at once. We never cancel, so every report is of memory really taken.
bool countMemory(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
  return true;
}

// Embree's 3×4 column-major layout: the three axes, then the translation.
void toEmbreeTransform(const AffineTransform& transform, float xfm[12]) {
  const glm::dmat4& m = transform.worldFromObject();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) xfm[3 * c + r] = float(m[c][r]);
}

RTCBuildQuality toEmbree(BuildQuality q) {
  switch (q) {
    case BuildQuality::Low: return RTC_BUILD_QUALITY_LOW;
    case BuildQuality::High: return RTC_BUILD_QUALITY_HIGH;
    default: return RTC_BUILD_QUALITY_MEDIUM;
  }
}

void initRay(RTCRay& r, const Ray& ray) {
  r.org_x = ray.origin.x;
  r.org_y = ray.origin.y;
  r.org_z = ray.origin.z;
  r.tnear = 0.0f;
  r.dir_x = ray.direction.x;
  r.dir_y = ray.direction.y;
  r.dir_z = ray.direction.z;
  r.time = 0.0f;
  r.tfar = ray.tMax;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

constexpr size_t kPacket = 16;

// Lane i of a 16-wide packet from `ray`, with the lane as its id.
void setLane(RTCRay16& r, size_t i, const Ray& ray) {
  r.org_x[i] = ray.origin.x;
  r.org_y[i] = ray.origin.y;
  r.org_z[i] = ray.origin.z;
  r.tnear[i] = 0.0f;
  r.dir_x[i] = ray.direction.x;
  r.dir_y[i] = ray.direction.y;
  r.dir_z[i] = ray.direction.z;
  r.time[i] = 0.0f;
  r.tfar[i] = ray.tMax;
  r.mask[i] = ~0u;
  r.id[i] = unsigned(i);
  r.flags[i] = 0;
}

// An unused lane: valid = 0 keeps Embree off it; its fields are still finite.
void clearLane(RTCRay16& r, size_t i) { setLane(r, i, Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f}); }

}  // namespace

struct EmbreeIntersector::Impl {
  const Scene& scene;
  RTCDevice device = nullptr;
  RTCScene rtcScene = nullptr;
  std::vector<GeometryData> geometries;  // indexed by the top scene's geometry id
  // Instanced meshes: each built once in its own scene, indexed by mesh (null where unused).
  std::vector<RTCScene> meshScenes;
  std::vector<GeometryData> meshGeometries;  // the user data of those scenes' one geometry
  DeviceErrors errors;
  QuadraticForms forms;
  std::atomic<int64_t> deviceBytes{0};
  int64_t bytesAfterBuild = 0;
  uint64_t storedTriangles = 0;
  bool packets = true;

  Impl(const Scene& s, const EmbreeOptions& options, const QuadraticForms& quadratics)
      : scene(s), forms(quadratics), packets(options.packets) {
    const std::string config = (options.threads > 0 ? "threads=" + std::to_string(options.threads) + "," : "") + "verbose=0";
    device = rtcNewDevice(config.c_str());
    if (!device) throw std::runtime_error("cannot create the Embree device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(device, deviceError, &errors);
    rtcSetDeviceMemoryMonitorFunction(device, countMemory, &deviceBytes);
    try {
      build(options);
    } catch (...) {
      release();
      throw;
    }
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE || !errors.first.empty()) {
      const std::string message = errors.first.empty() ? "Embree failed to build the scene" : errors.first;
      release();
      throw std::runtime_error(message);
    }
    bytesAfterBuild = deviceBytes.load();
  }

  ~Impl() { release(); }

  void release() {
    if (rtcScene) rtcReleaseScene(rtcScene);
    rtcScene = nullptr;
    for (RTCScene& child : meshScenes)
      if (child) rtcReleaseScene(child);
    meshScenes.clear();
    if (device) rtcReleaseDevice(device);
    device = nullptr;
  }

  RTCScene newScene(const EmbreeOptions& options) {
    RTCScene sc = rtcNewScene(device);
    rtcSetSceneBuildQuality(sc, toEmbree(options.quality));
    if (options.robust) rtcSetSceneFlags(sc, RTC_SCENE_FLAG_ROBUST);
    return sc;
  }

  void build(const EmbreeOptions& options) {
    // Validated before any Embree call, so a bad index cannot reach a callback.
    for (size_t i = 0; i < scene.instances.size(); ++i)
      if (scene.instances[i].mesh >= scene.meshes.size())
        throw std::runtime_error("instance " + std::to_string(i) + " refers to mesh " +
                                 std::to_string(scene.instances[i].mesh) + ", which does not exist");
    rtcScene = newScene(options);
    // The meshes placed by instances, each in a scene of its own, committed before any instance.
    meshScenes.assign(scene.meshes.size(), nullptr);
    meshGeometries.reserve(scene.meshes.size());  // callbacks keep pointers into it
    for (const MeshInstance& instance : scene.instances) {
      const uint32_t m = instance.mesh;
      if (meshScenes[m] || scene.meshes[m].triangles.empty()) continue;
      meshScenes[m] = newScene(options);
      meshGeometries.push_back({&scene, ShapeKind::Triangle, m, forms, kNoInstance, &geometries});
      RTCGeometry g = newMeshGeometry(scene.meshes[m], &meshGeometries.back());
      rtcCommitGeometry(g);
      rtcAttachGeometry(meshScenes[m], g);
      rtcReleaseGeometry(g);
      rtcCommitScene(meshScenes[m]);
    }

    // Geometry ids are dense and in attach order, so geometries[] can be sized up front.
    geometries.reserve(scene.meshes.size() + scene.instances.size() + 3);
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      if (!scene.meshes[m].instanced) attachMesh(uint32_t(m));
    for (size_t i = 0; i < scene.instances.size(); ++i) attachInstance(uint32_t(i));
    attachAnalytic<Sphere>(ShapeKind::Sphere);
    attachAnalytic<Cylinder>(ShapeKind::Cylinder);
    attachAnalytic<Box>(ShapeKind::Box);
    rtcCommitScene(rtcScene);
  }

  // Ids of a new scene are dense from 0, so geometries[id] is the data attached with it.
  void attach(RTCGeometry g) {
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtcScene, g);
    rtcReleaseGeometry(g);
    if (id != geometries.size() - 1) throw std::logic_error("Embree geometry ids are not dense");
  }

  RTCGeometry newMeshGeometry(const TriangleMesh& mesh, GeometryData* data) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Shared, not copied: the scene outlives the intersector, and its position array carries
    // the spare element Embree's 16-byte vertex loads need.
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float) && sizeof(glm::uvec3) == 3 * sizeof(unsigned));
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                               sizeof(glm::vec3), mesh.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                               sizeof(glm::uvec3), mesh.triangles.size());
    const Material& m = scene.materials[mesh.material];
    if (m.cutout()) rtcSetGeometryIntersectFilterFunction(g, cutoutIntersectFilter);
    if (m.cutout() || m.translucent()) rtcSetGeometryOccludedFilterFunction(g, shadowFilter);
    rtcSetGeometryUserData(g, data);
    storedTriangles += mesh.triangles.size();
    return g;
  }

  void attachMesh(uint32_t index) {
    const TriangleMesh& mesh = scene.meshes[index];
    if (mesh.triangles.empty()) return;
    geometries.push_back({&scene, ShapeKind::Triangle, index, forms});
    attach(newMeshGeometry(mesh, &geometries.back()));
  }

  void attachInstance(uint32_t index) {
    const MeshInstance& instance = scene.instances[index];
    if (!meshScenes[instance.mesh]) return;  // an empty mesh
    geometries.push_back({&scene, ShapeKind::Triangle, instance.mesh, forms, index});
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, meshScenes[instance.mesh]);
    float xfm[12];
    toEmbreeTransform(instance.transform, xfm);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcSetGeometryUserData(g, &geometries.back());
    attach(g);
  }

  template <class Shape>
  void attachAnalytic(ShapeKind kind) {
    const std::vector<Shape>& shapes = shapesOf<Shape>(scene);
    if (shapes.empty()) return;
    geometries.push_back({&scene, kind, 0, forms});
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(shapes.size()));
    rtcSetGeometryUserData(g, &geometries.back());
    rtcSetGeometryBoundsFunction(g, analyticBoundsCallback<Shape>, nullptr);
    rtcSetGeometryIntersectFunction(g, analyticIntersect<Shape>);
    rtcSetGeometryOccludedFunction(g, analyticOccluded<Shape>);
    bool anyTranslucent = false;
    for (const Shape& s : shapes) anyTranslucent |= scene.materials[s.material].translucent();
    if (anyTranslucent) rtcSetGeometryOccludedFilterFunction(g, shadowFilter);
    attach(g);
  }

  // Planes sit outside the BVH: a few analytic tests merged with Embree's closest hit.
  void closestPlane(const Ray& ray, Hit& hit) const {
    for (size_t i = 0; i < scene.planes.size(); ++i) {
      const double t = intersectPlane(scene.planes[i], ray.origin, ray.direction, hit.found() ? hit.t : ray.tMax);
      if (t > 0.0 && float(t) > 0.0f) {
        hit = Hit{float(t), ShapeKind::Plane, uint32_t(i), 0, 0.0f, 0.0f};
      }
    }
  }

  void toHit(const RTCRayHit& rh, Hit& hit) const {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
      // Inside an instance geomID is the mesh scene's own (0); the instance's id names the placement.
      const GeometryData& g = geometries[rh.hit.instID[0]];
      hit = Hit{rh.ray.tfar, ShapeKind::Triangle, g.shape, rh.hit.primID, rh.hit.u, rh.hit.v, g.instance};
      return;
    }
    const GeometryData& g = geometries[rh.hit.geomID];
    hit.t = rh.ray.tfar;
    hit.kind = g.kind;
    const bool analytic = g.kind != ShapeKind::Triangle;
    hit.shape = analytic ? rh.hit.primID : g.shape;
    hit.prim = analytic ? uint32_t(rh.hit.u) : rh.hit.primID;  // analytic: the part, carried in u
    hit.u = rh.hit.u;
    hit.v = rh.hit.v;
    if (!analytic) hit.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  }

  // Up to 16 coherent rays as one packet, with the coherent flag (Embree's frustum traversal:
  // camera rays with eye-light shading on a 1M-triangle mesh went from 10.4 to 11.3 Mrays/s).
  // Shadow packets (transmittance16) keep the default flag: with it set, Embree 3.13.5's AVX-512
  // rtcOccluded16 was seen to loop forever (a shadow packet in the SimpleMeshes sample, after
  // the NegativeScaleTest sample had rendered in the same process; never on its own, never with
  // AVX2 kernels, never without the flag).
  void trace16(const Ray* rays, size_t n, Hit* hits) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    for (size_t i = 0; i < kPacket; ++i) {
      valid[i] = i < n ? -1 : 0;
      if (i < n) setLane(rh.ray, i, rays[i]);
      else clearLane(rh.ray, i);
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, rtcScene, &context, &rh);
    for (size_t i = 0; i < n; ++i) {
      RTCRayHit lane;
      lane.ray.tfar = rh.ray.tfar[i];
      lane.hit.geomID = rh.hit.geomID[i];
      lane.hit.primID = rh.hit.primID[i];
      lane.hit.instID[0] = rh.hit.instID[0][i];
      lane.hit.u = rh.hit.u[i];
      lane.hit.v = rh.hit.v[i];
      lane.hit.Ng_x = rh.hit.Ng_x[i];
      lane.hit.Ng_y = rh.hit.Ng_y[i];
      lane.hit.Ng_z = rh.hit.Ng_z[i];
      hits[i] = Hit{};
      toHit(lane, hits[i]);
      closestPlane(rays[i], hits[i]);
    }
  }

  // Planes first, per ray: an opaque one settles the ray without the BVH. True when it did.
  bool planesBlock(const Ray& ray, ShadowAccumulator& crossings) const {
    for (const Plane& plane : scene.planes) {
      const double t = intersectPlane(plane, ray.origin, ray.direction, ray.tMax);
      if (t <= 0.0) continue;
      const Material& m = scene.materials[plane.material];
      if (!m.translucent()) return true;
      crossings.add(plane.objectId, 0, 0, float(t), m.transmit);
    }
    return false;
  }

  // Up to 16 coherent shadow rays as one occlusion packet.
  void transmittance16(const Ray* rays, size_t n, Color* out) const {
    std::array<ShadowAccumulator, kPacket> crossings;
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kPacket];
    bool any = false;
    for (size_t i = 0; i < kPacket; ++i) {
      valid[i] = i < n && !planesBlock(rays[i], crossings[i]) ? -1 : 0;
      any |= valid[i] != 0;
      if (valid[i]) setLane(r, i, rays[i]);
      else clearLane(r, i);
    }
    if (any) {
      ShadowContext context;
      rtcInitIntersectContext(&context.base);
      context.crossings = crossings.data();
      rtcOccluded16(valid, rtcScene, &context.base, &r);
    }
    for (size_t i = 0; i < n; ++i)
      out[i] = !valid[i] || r.tfar[i] == -kInfinity ? Color(0.0f) : crossings[i].product();
  }

  void trace(const Ray& ray, Hit& hit, RTCIntersectContextFlags flags) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    RTCRayHit rh;
    initRay(rh.ray, ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtcScene, &context, &rh);
    hit = Hit{};
    toHit(rh, hit);
    closestPlane(ray, hit);
  }
};

EmbreeIntersector::EmbreeIntersector(const Scene& scene, const EmbreeOptions& options, const QuadraticForms& forms)
    : impl_(std::make_unique<Impl>(scene, options, forms)) {}

EmbreeIntersector::~EmbreeIntersector() = default;

IntersectorStats EmbreeIntersector::stats() const { return {"embree", memoryBytes(), 0}; }

uint64_t EmbreeIntersector::memoryBytes() const { return uint64_t(std::max<int64_t>(impl_->bytesAfterBuild, 0)); }

uint64_t EmbreeIntersector::storedTriangles() const { return impl_->storedTriangles; }

bool EmbreeIntersector::intersect(const Ray& ray, Hit& hit) const {
  impl_->trace(ray, hit, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
  return hit.found();
}

void EmbreeIntersector::intersectCoherent(std::span<const Ray> rays, std::span<Hit> hits) const {
  if (!impl_->packets) {
    for (size_t i = 0; i < rays.size(); ++i) impl_->trace(rays[i], hits[i], RTC_INTERSECT_CONTEXT_FLAG_COHERENT);
    return;
  }
  for (size_t first = 0; first < rays.size(); first += kPacket)
    impl_->trace16(rays.data() + first, std::min(kPacket, rays.size() - first), hits.data() + first);
}

void* EmbreeIntersector::nativeScene() const { return impl_->rtcScene; }

void EmbreeIntersector::transmittanceCoherent(std::span<const Ray> rays, std::span<Color> out) const {
  if (!impl_->packets) {
    for (size_t i = 0; i < rays.size(); ++i) out[i] = transmittance(rays[i]);
    return;
  }
  for (size_t first = 0; first < rays.size(); first += kPacket)
    impl_->transmittance16(rays.data() + first, std::min(kPacket, rays.size() - first), out.data() + first);
}

Color EmbreeIntersector::transmittance(const Ray& ray) const {
  ShadowAccumulator crossings;
  if (impl_->planesBlock(ray, crossings)) return Color(0.0f);
  ShadowContext context;
  rtcInitIntersectContext(&context.base);
  context.crossings = &crossings;
  RTCRay r;
  initRay(r, ray);
  rtcOccluded1(impl_->rtcScene, &context.base, &r);
  if (r.tfar == -kInfinity) return Color(0.0f);
  return crossings.product();
}

}  // namespace rt
