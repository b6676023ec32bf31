#include "embree_intersector.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "analytic_loop.h"
#include "analytic_shapes.h"
#include "backend_rules.h"
#include "embree_callbacks.h"
#include "embree_instance_array.h"
#include "embree_rays.h"
#include "plane_lanes.h"

namespace rt {

namespace {

using namespace embree_callbacks;

// Embree's error callback keeps the first message, thrown by our code after the call returns.
struct DeviceErrors {
  std::string first;
};

void deviceError(void* user, RTCError code, const char* message) {
  auto* errors = static_cast<DeviceErrors*>(user);
  if (errors->first.empty())
    errors->first = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

// Bytes the device holds: Embree reports each allocation (> 0) and release (< 0), possibly from
// several build threads at once. We never cancel, so every report is of memory really taken.
bool countMemory(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
  return true;
}

RTCBuildQuality toEmbree(BuildQuality q) {
  switch (q) {
    case BuildQuality::Low: return RTC_BUILD_QUALITY_LOW;
    case BuildQuality::Medium: return RTC_BUILD_QUALITY_MEDIUM;
    case BuildQuality::High: return RTC_BUILD_QUALITY_HIGH;
  }
  return RTC_BUILD_QUALITY_MEDIUM;  // not reached: the switch names every quality
}

}  // namespace

struct EmbreeIntersector::Impl {
  const Scene& scene;
  RTCDevice device = nullptr;
  RTCScene rtcScene = nullptr;
  std::vector<GeometryData> geometries;  // indexed by the top scene's geometry id
  // Instanced meshes, each built once in its own scene, and every placement of them.
  EmbreeInstanceArray instanceArray;
  std::vector<GeometryData> meshGeometries;  // the user data of those scenes' one geometry
  DeviceErrors errors;
  QuadraticForms forms;
  std::atomic<int64_t> deviceBytes{0};
  int64_t bytesAfterBuild = 0;
  uint64_t storedTriangles = 0;
  bool packets = true;
  float tNear = 0.0f;  // every traced ray's (embreeTNear)
  size_t instanceArrayFrom = 0;
  AnalyticLoop loop;  // the few analytic shapes tested beside the BVH

  Impl(const Scene& s, const EmbreeOptions& options, const QuadraticForms& quadratics)
      : scene(s),
        forms(quadratics),
        packets(options.packets),
        tNear(embreeTNear(options.robust)),
        instanceArrayFrom(options.instanceArrayFrom),
        loop(s, options.analyticLoopUpTo) {
    const std::string config =
        (options.threads > 0 ? "threads=" + std::to_string(options.threads) + "," : "") +
        (options.maxIsa.empty() ? "" : "max_isa=" + options.maxIsa + ",") + "verbose=0";
    device = rtcNewDevice(config.c_str());
    if (!device)
      throw std::runtime_error("cannot create the Embree device (error " +
                               std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(device, deviceError, &errors);
    rtcSetDeviceMemoryMonitorFunction(device, countMemory, &deviceBytes);
    try {
      build(options);
    } catch (...) {
      release();
      throw;
    }
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE || !errors.first.empty()) {
      const std::string message =
          errors.first.empty() ? "Embree failed to build the scene" : errors.first;
      release();
      throw std::runtime_error(message);
    }
    bytesAfterBuild = deviceBytes.load();
  }

  ~Impl() { release(); }

  void release() {
    if (rtcScene) rtcReleaseScene(rtcScene);
    rtcScene = nullptr;
    for (RTCScene& child : instanceArray.meshScenes)
      if (child) rtcReleaseScene(child);
    instanceArray.meshScenes.clear();
    if (device) rtcReleaseDevice(device);
    device = nullptr;
  }

  RTCScene newScene(const EmbreeOptions& options) {
    RTCScene sc = rtcNewScene(device);
    rtcSetSceneBuildQuality(sc, toEmbree(options.quality));
    if (options.robust) rtcSetSceneFlags(sc, RTC_SCENE_FLAG_ROBUST);
    return sc;
  }

  // Two passes: every geometry's user data is laid out first, and only then handed to Embree, so
  // that no table a callback points into grows afterwards.
  void build(const EmbreeOptions& options) {
    validateForBackends(scene);
    rtcScene = newScene(options);
    buildInstancedMeshes(options);
    geometries = plannedGeometries();
    if (!arrayInstances()) instanceArray.topLevel = &geometries;  // instance ids are geometry ids
    // At medium quality the instance array's BVH is built by Embree's Morton builder: a low-
    // quality top scene builds a BVH per geometry, each at its own quality (medium, SAH, for the
    // rest), under one over them. For 10^6 placements on a grid or scattered at random, the build
    // takes 0.4-0.6x the time, and the render is no slower, with the same bits; the meshes' own
    // scenes stay medium.
    // At low quality the scene is low already, and the array must be told too. Embree's two-level
    // build fills its top-level references in parallel, so the order of meshes under it may vary:
    // only exact ties in t between two geometries could show that.
    const bool mortonArray = arrayInstances() && options.quality != BuildQuality::High;
    if (mortonArray) rtcSetSceneBuildQuality(rtcScene, RTC_BUILD_QUALITY_LOW);
    for (GeometryData& data : geometries) {
      RTCGeometry g = newGeometry(data);
      if (mortonArray && data.kind == ShapeKind::None)
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_LOW);
      rtcCommitGeometry(g);
      const unsigned id = rtcAttachGeometry(rtcScene, g);
      rtcReleaseGeometry(g);  // the scene's reference keeps it
      if (id != unsigned(&data - geometries.data()))
        throw std::logic_error("Embree geometry ids are not dense");
    }
    rtcCommitScene(rtcScene);
    std::vector<std::array<float, 6>>().swap(instanceArray.worldBoxes);  // the build's alone
  }

  // The meshes placed by instances, each in a scene of its own, committed before the array that
  // places them; then every placement's transform.
  void buildInstancedMeshes(const EmbreeOptions& options) {
    EmbreeInstanceArray& array = instanceArray;
    array.scene = &scene;
    array.meshScenes.assign(scene.meshes.size(), nullptr);
    array.meshBoxes.assign(scene.meshes.size(), Bounds3d{});
    std::vector<uint8_t> placed(scene.meshes.size(), 0);
    for (const MeshInstance& instance : scene.instances)
      if (!placed[instance.mesh] && !scene.meshes[instance.mesh].triangles.empty()) {
        placed[instance.mesh] = 1;
        meshGeometries.push_back(
            {&scene, ShapeKind::Triangle, instance.mesh, forms, kNoInstance, &array});
      }
    for (GeometryData& data : meshGeometries) {  // complete: its addresses are now fixed
      RTCScene child = array.meshScenes[data.shape] = newScene(options);
      RTCGeometry g = newMeshGeometry(scene.meshes[data.shape], &data);
      rtcCommitGeometry(g);
      rtcAttachGeometry(child, g);
      rtcReleaseGeometry(g);
      rtcCommitScene(child);
      RTCBounds b;
      rtcGetSceneBounds(child, &b);
      array.meshBoxes[data.shape] =
          Bounds3d{{b.lower_x, b.lower_y, b.lower_z}, {b.upper_x, b.upper_y, b.upper_z}};
    }
    if (arrayInstances()) prepareInstanceTransforms(array);
  }

  // Whether the placements go as the instance array rather than as Embree's own instances.
  bool arrayInstances() const {
    return !meshGeometries.empty() && scene.instances.size() >= instanceArrayFrom;
  }

  // The top scene's geometries in attach order (so geometries[id] is id's): baked meshes, the
  // instances (Embree's own, or the array), then one user geometry per analytic shape kind.
  std::vector<GeometryData> plannedGeometries() const {
    std::vector<GeometryData> planned;
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      if (!scene.meshes[m].instanced && !scene.meshes[m].triangles.empty())
        planned.push_back({&scene, ShapeKind::Triangle, uint32_t(m), forms});
    if (arrayInstances()) {
      planned.push_back({&scene, ShapeKind::None, 0, forms});
    } else if (!meshGeometries.empty()) {
      for (size_t i = 0; i < scene.instances.size(); ++i)
        if (instanceArray.meshScenes[scene.instances[i].mesh])  // not an empty mesh
          planned.push_back(
              {&scene, ShapeKind::Triangle, scene.instances[i].mesh, forms, uint32_t(i)});
    }
    forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
      if (!shapesOf<Shape>(scene).empty() && !loop.loops(ShapeTraits<Shape>::kind))
        planned.push_back({&scene, ShapeTraits<Shape>::kind, 0, forms});
    });
    return planned;
  }

  // The Embree geometry for one planned entry.
  RTCGeometry newGeometry(GeometryData& data) {
    RTCGeometry g = nullptr;
    if (data.kind == ShapeKind::Triangle) {
      g = data.instance == kNoInstance ? newMeshGeometry(scene.meshes[data.shape], &data)
                                       : newInstanceGeometry(data);
    } else if (data.kind == ShapeKind::None) {
      g = newInstanceArray();
    } else {
      forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
        if (data.kind == ShapeTraits<Shape>::kind) g = newAnalyticGeometry<Shape>(data);
      });
    }
    if (!g) throw std::logic_error("no Embree geometry for a planned entry");
    return g;
  }

  RTCGeometry newMeshGeometry(const TriangleMesh& mesh, GeometryData* data) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Shared, not copied: the scene outlives the intersector, and its position array carries
    // the spare element Embree's 16-byte vertex loads need.
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float) &&
                  sizeof(glm::uvec3) == 3 * sizeof(unsigned));
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh.positions.data(), 0, sizeof(glm::vec3), mesh.positions.size());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(),
                               0, sizeof(glm::uvec3), mesh.triangles.size());
    const Material& m = scene.materials[mesh.material];
    if (m.cutout()) rtcSetGeometryIntersectFilterFunction(g, cutoutIntersectFilter);
    if (m.cutout() || m.translucent())
      rtcSetGeometryOccludedFilterFunction(g, triangleShadowFilter);
    rtcSetGeometryUserData(g, data);
    storedTriangles += mesh.triangles.size();
    return g;
  }

  RTCGeometry newInstanceGeometry(GeometryData& data) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, instanceArray.meshScenes[data.shape]);
    // Embree's 3×4 column-major layout: the three axes, then the translation.
    const glm::dmat4 m = scene.instanceWorld(scene.instances[data.instance]);
    float xfm[12];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) xfm[3 * c + r] = float(m[c][r]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcSetGeometryUserData(g, &data);
    return g;
  }

  RTCGeometry newInstanceArray() {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(scene.instances.size()));
    rtcSetGeometryUserData(g, &instanceArray);
    rtcSetGeometryBoundsFunction(g, instanceBounds, nullptr);
    rtcSetGeometryIntersectFunction(g, instanceIntersect);
    rtcSetGeometryOccludedFunction(g, instanceOccluded);
    return g;
  }

  template <class Shape>
  RTCGeometry newAnalyticGeometry(GeometryData& data) {
    const std::vector<Shape>& shapes = shapesOf<Shape>(scene);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(shapes.size()));
    rtcSetGeometryUserData(g, &data);
    rtcSetGeometryBoundsFunction(g, analyticBoundsCallback<Shape>, nullptr);
    rtcSetGeometryIntersectFunction(g, analyticIntersect<Shape>);
    // no occlusion filter: analyticOccluded offers the roots to the shadow rules itself
    rtcSetGeometryOccludedFunction(g, analyticOccluded<Shape>);
    return g;
  }

  // Planes, and the few analytic shapes of a looped kind, sit outside the BVH: their tests are
  // merged with Embree's closest hit.
  void closestBeside(const Ray& ray, Hit& hit) const {
    if (loop.kinds()) [[unlikely]]
      loop.closest(scene, ray, tNear, forms, hit);
    float tMax = hit.found() ? hit.t : ray.tMax;
    rt::closestPlane(scene, ray, tMax, hit);
  }

  // Planes first, then the looped shapes: true when an opaque one settles the shadow ray
  // without the traversal.
  bool besideBlocks(const Ray& ray, ShadowAccumulator& crossings) const {
    return planesBlock(scene, ray, crossings) ||
           (loop.kinds() && loop.blocks(scene, ray, tNear, forms, crossings));
  }

  // The hit Embree reports for one ray, from the fields of its RTCRayHit (or of its packet lane);
  // Hit{} on a miss.
  Hit hitFrom(unsigned geomID, unsigned primID, unsigned instID, float t, float u, float v,
              float ngX, float ngY, float ngZ) const {
    if (geomID == RTC_INVALID_GEOMETRY_ID) return Hit{};
    if (instID != RTC_INVALID_GEOMETRY_ID) {
      // Inside an instance geomID is the mesh scene's own (0); the instance id names the
      // placement.
      const uint32_t instance = placementOf(instanceArray, instID);
      return Hit{.t = t,
                 .kind = ShapeKind::Triangle,
                 .shape = scene.instances[instance].mesh,
                 .prim = primID,
                 .u = u,
                 .v = v,
                 .instance = instance};
    }
    const GeometryData& g = geometries[geomID];
    const bool analytic = g.kind != ShapeKind::Triangle;
    return Hit{.t = t,
               .kind = g.kind,
               .shape = analytic ? primID : g.shape,
               .prim = analytic ? uint32_t(u) : primID,  // analytic: the part, carried in u
               .u = u,
               .v = v,
               .ng = analytic ? glm::vec3(0.0f) : glm::vec3(ngX, ngY, ngZ)};
  }
  Hit toHit(const RTCRayHit& rh) const {
    return hitFrom(rh.hit.geomID, rh.hit.primID, rh.hit.instID[0], rh.ray.tfar, rh.hit.u, rh.hit.v,
                   rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  }

  // Up to 16 coherent rays as one packet, with the coherent flag (Embree's frustum traversal:
  // camera rays with eye-light shading on a 1M-triangle mesh went from 10.4 to 11.3 Mrays/s).
  // Shadow packets (transmittance16) keep the default flag: with it set, Embree 3.13.5's AVX-512
  // rtcOccluded16 was seen to loop forever (a shadow packet in the SimpleMeshes sample, after
  // the NegativeScaleTest sample had rendered in the same process; never on its own, never with
  // AVX2 kernels, never without the flag).
  void trace16(const Ray* rays, size_t n, Hit* hits, RTCIntersectContextFlags flags) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kPacket];
    for (size_t i = 0; i < kPacket; ++i) {
      valid[i] = i < n ? -1 : 0;
      if (i < n)
        setLane(rh.ray, i, rays[i], tNear);
      else
        clearLane(rh.ray, i);
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    rtcIntersect16(valid, rtcScene, &context, &rh);
    for (size_t i = 0; i < n; ++i)
      hits[i] = hitFrom(rh.hit.geomID[i], rh.hit.primID[i], rh.hit.instID[0][i], rh.ray.tfar[i],
                        rh.hit.u[i], rh.hit.v[i], rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
    if (loop.kinds()) [[unlikely]]
      loop.closestLanes(scene, rays, n, tNear, forms, hits);
    if (!scene.planes.empty()) closestPlanes(rh.ray, rays, n, hits);
  }

  // closestPlane for each of the first n rays of packet r (`rays`: the same rays; their hits so
  // far in `hits`), every plane tested on the packet's lanes at once.
  void closestPlanes(const RTCRay16& r, const Ray* rays, size_t n, Hit* hits) const {
    alignas(64) float tMax[kPacket];
    alignas(64) double t[kPacket];
    for (size_t i = 0; i < kPacket; ++i)
      tMax[i] = i >= n ? 0.0f : hits[i].found() ? hits[i].t : rays[i].tMax;
    const RayRows rows{{r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, kPacket};
    for (size_t p = 0; p < scene.planes.size(); ++p)
      for (uint32_t bits = intersectPlaneRows(scene.planes[p], rows, tMax, t); bits != 0;
           bits &= bits - 1) {
        const int i = std::countr_zero(bits);
        if (!(float(t[i]) > 0.0f)) continue;
        tMax[i] = float(t[i]);
        hits[i] = Hit{.t = float(t[i]), .kind = ShapeKind::Plane, .shape = uint32_t(p)};
      }
  }

  // Up to 16 coherent shadow rays as one occlusion packet.
  void transmittance16(const Ray* rays, size_t n, Color* out) const {
    std::array<ShadowAccumulator, kPacket> crossings;
    alignas(64) RTCRay16 r;
    for (size_t i = 0; i < kPacket; ++i)
      if (i < n)
        setLane(r, i, rays[i], tNear);
      else
        clearLane(r, i);
    // Planes first, then the looped shapes, as besideBlocks() takes them.
    bool blocked[kPacket] = {};
    if (!scene.planes.empty()) planesBlockLanes(r, rays, n, crossings.data(), blocked);
    if (loop.kinds()) [[unlikely]]
      loop.blocksLanes(scene, rays, n, tNear, forms, crossings.data(), blocked);
    alignas(64) int valid[kPacket];
    bool any = false;
    for (size_t i = 0; i < kPacket; ++i) {
      valid[i] = i < n && !blocked[i] ? -1 : 0;
      any |= valid[i] != 0;
    }
    if (any) {
      ShadowContext context;
      rtcInitIntersectContext(&context.base);
      context.crossings = crossings.data();
      context.rays = rays;
      rtcOccluded16(valid, rtcScene, &context.base, &r);
    }
    for (size_t i = 0; i < n; ++i)
      out[i] = !valid[i] || r.tfar[i] == -kInfinity ? Color(0.0f) : crossings[i].product();
  }

  // planesBlock for each of the first n rays of packet r (`rays`: the same rays), every plane
  // tested on the packet's lanes at once: a ray's planes are offered in order until one blocks.
  void planesBlockLanes(const RTCRay16& r, const Ray* rays, size_t n, ShadowAccumulator* crossings,
                        bool* blocked) const {
    alignas(64) double t[kPacket];
    const RayRows rows{{r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, kPacket};
    uint32_t open = (1u << n) - 1u;  // the rays not blocked yet (n ≤ 16)
    for (size_t p = 0; p < scene.planes.size() && open != 0; ++p)
      for (uint32_t bits = intersectPlaneRows(scene.planes[p], rows, r.tfar, t) & open; bits != 0;
           bits &= bits - 1) {
        const int i = std::countr_zero(bits);
        if (offerPlane(scene, uint32_t(p), float(t[i]), rays[i], crossings[i]) == Offer::Blocks) {
          blocked[i] = true;
          open &= ~(1u << i);
        }
      }
  }

  // A batch: packets of 16, or one ray at a time with packets off.
  void traceAll(std::span<const Ray> rays, std::span<Hit> hits,
                RTCIntersectContextFlags flags) const {
    if (!packets) {
      for (size_t i = 0; i < rays.size(); ++i) trace(rays[i], hits[i], flags);
      return;
    }
    for (size_t first = 0; first < rays.size(); first += kPacket)
      trace16(rays.data() + first, std::min(kPacket, rays.size() - first), hits.data() + first,
              flags);
  }

  void trace(const Ray& ray, Hit& hit, RTCIntersectContextFlags flags) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    RTCRayHit rh;
    initRay(rh.ray, ray, tNear);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtcScene, &context, &rh);
    hit = toHit(rh);
    closestBeside(ray, hit);
  }
};

EmbreeIntersector::EmbreeIntersector(const Scene& scene, const EmbreeOptions& options,
                                     const QuadraticForms& forms)
    : impl_(std::make_unique<Impl>(scene, options, forms)) {}

EmbreeIntersector::~EmbreeIntersector() = default;

IntersectorStats EmbreeIntersector::stats() const { return {"embree", memoryBytes(), 0}; }

uint64_t EmbreeIntersector::memoryBytes() const {
  return uint64_t(std::max<int64_t>(impl_->bytesAfterBuild, 0));
}

uint64_t EmbreeIntersector::storedTriangles() const { return impl_->storedTriangles; }

bool EmbreeIntersector::intersect(const Ray& ray, Hit& hit) const {
  impl_->trace(ray, hit, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
  return hit.found();
}

void EmbreeIntersector::intersectCoherent(std::span<const Ray> rays, std::span<Hit> hits) const {
  impl_->traceAll(rays, hits, RTC_INTERSECT_CONTEXT_FLAG_COHERENT);
}

void EmbreeIntersector::intersectBatch(std::span<const Ray> rays, std::span<Hit> hits) const {
  impl_->traceAll(rays, hits, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
}

void EmbreeIntersector::transmittanceBatch(std::span<const Ray> rays, std::span<Color> out) const {
  transmittanceCoherent(rays, out);  // shadow packets take Embree's default flag either way
}

void* EmbreeIntersector::nativeScene() const { return impl_->rtcScene; }

void EmbreeIntersector::transmittanceCoherent(std::span<const Ray> rays,
                                              std::span<Color> out) const {
  if (!impl_->packets) {
    for (size_t i = 0; i < rays.size(); ++i) out[i] = transmittance(rays[i]);
    return;
  }
  for (size_t first = 0; first < rays.size(); first += kPacket)
    impl_->transmittance16(rays.data() + first, std::min(kPacket, rays.size() - first),
                           out.data() + first);
}

Color EmbreeIntersector::transmittance(const Ray& ray) const {
  ShadowAccumulator crossings;
  if (impl_->besideBlocks(ray, crossings)) return Color(0.0f);
  ShadowContext context;
  rtcInitIntersectContext(&context.base);
  context.crossings = &crossings;
  context.rays = &ray;
  RTCRay r;
  initRay(r, ray, impl_->tNear);
  rtcOccluded1(impl_->rtcScene, &context.base, &r);
  if (r.tfar == -kInfinity) return Color(0.0f);
  return crossings.product();
}

}  // namespace rt
