// The child processes of rt_load_bench: one measurement each, printed as "key value" lines.
// Time, CPU seconds, page faults and resident memory of one load or build.
#include <malloc.h>
#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tiny_obj_loader.h>

#include "bench_report.h"
#include "embree_intersector.h"
#include "gltf_loader.h"
#include "load_bench.h"
#include "mesh_validation.h"
#include "obj_loader.h"
#include "scene_loader.h"

namespace load {

namespace {

using bench::Clock;
using bench::resetPeak;
using bench::secondsSince;
using bench::statusBytes;

// Page faults (minor: no disk) the process has taken so far.
double minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_minflt);
}

// CPU seconds (user + system) the process has used so far, over all its threads.
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The kernel's share of cpuSeconds(): page faults, among them the zeroing of huge pages.
double systemSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

struct Report {
  std::vector<std::pair<std::string, double>> values;
  void add(const std::string& key, double v) { values.emplace_back(key, v); }
  void print() const {
    for (const auto& [k, v] : values) std::printf("%s %.17g\n", k.c_str(), v);
    std::fflush(stdout);
  }
};

bool countMemory(void* user, ssize_t bytes, bool) {
  static_cast<std::atomic<long long>*>(user)->fetch_add(bytes, std::memory_order_relaxed);
  return true;
}

void embreeError(void*, RTCError code, const char* message) {
  std::fprintf(stderr, "rt_load_bench: Embree error %d: %s\n", int(code), message ? message : "");
  std::exit(1);
}

void childGltf(const fs::path& glb, int threads, Report& r) {
  const long long base = statusBytes("VmRSS");
  bool peakOk = resetPeak();
  std::vector<std::string> warnings;
  const double cpuLoadStart = cpuSeconds(), sysLoadStart = systemSeconds();
  auto start = Clock::now();
  const rt::Scene scene = rt::loadGltf(glb, warnings);
  const double load = secondsSince(start);
  const double loadCpu = cpuSeconds() - cpuLoadStart, loadSys = systemSeconds() - sysLoadStart;
  const long long rssLoad = statusBytes("VmRSS"), hwmLoad = statusBytes("VmHWM");
  peakOk = resetPeak() && peakOk;
  const double cpuStart = cpuSeconds(), sysStart = systemSeconds(), faultStart = minorFaults();
  start = Clock::now();
  rt::EmbreeOptions options;
  options.threads = threads;  // as `rt render --threads N` passes it
  const rt::EmbreeIntersector embree(scene, options);
  const double build = secondsSince(start);
  const double buildCpu = cpuSeconds() - cpuStart, buildFaults = minorFaults() - faultStart;
  const double buildSys = systemSeconds() - sysStart;
  const long long rssBuild = statusBytes("VmRSS"), hwmBuild = statusBytes("VmHWM");
  r.add("triangles", double(scene.triangleCount()));
  r.add("vertices", double(scene.meshes.empty() ? 0 : scene.meshes[0].positions.size()));
  r.add("load_s", load);
  r.add("build_s", build);
  r.add("load_cpu_s", loadCpu);
  r.add("build_cpu_s", buildCpu);
  r.add("load_build_s", load + build);
  r.add("load_build_cpu_s", loadCpu + buildCpu);
  r.add("build_page_faults", buildFaults);
  r.add("build_sys_s", buildSys);
  r.add("load_build_user_s", loadCpu + buildCpu - loadSys - buildSys);
  r.add("rss_base", double(base));
  r.add("held_after_load", double(rssLoad - base));
  r.add("held_after_build", double(rssBuild - base));
  r.add("peak_load", double(hwmLoad - base));
  r.add("peak_build", double(hwmBuild - base));
  r.add("peak_reset_ok", peakOk ? 1 : 0);
  r.add("embree_bytes", double(embree.memoryBytes()));
  r.add("warnings", double(warnings.size()));
  // A diagnostic, after every figure above: what is left once the allocator returns its free pages.
  malloc_trim(0);
  r.add("held_after_build_trimmed", double(statusBytes("VmRSS") - base));
}

void childBare(const fs::path& glb, int threads, Report& r) {
  // The same triangles rt builds, copied out of its scene before the baseline (untimed).
  // x, y, z per vertex, then one spare float for Embree's 16-byte loads
  std::vector<float> positions;
  std::vector<unsigned> indices;
  {
    std::vector<std::string> warnings;
    const rt::Scene scene = rt::loadGltf(glb, warnings);
    if (scene.meshes.size() != 1) throw std::runtime_error(glb.string() + ": expected one mesh");
    const rt::TriangleMesh& m = scene.meshes[0];
    positions.reserve(3 * m.positions.size() + 1);
    for (const glm::vec3& p : m.positions) positions.insert(positions.end(), {p.x, p.y, p.z});
    positions.push_back(0.0f);
    indices.reserve(3 * m.triangles.size());
    for (const glm::uvec3& t : m.triangles) indices.insert(indices.end(), {t.x, t.y, t.z});
  }
  malloc_trim(0);
  const size_t vertexCount = (positions.size() - 1) / 3, triangleCount = indices.size() / 3;
  const long long base = statusBytes("VmRSS");
  const bool peakOk = resetPeak();
  std::atomic<long long> deviceBytes{0};

  const std::string config = "threads=" + std::to_string(threads) + ",verbose=0";
  const double cpuBareStart = cpuSeconds(), sysBareStart = systemSeconds();
  const auto start = Clock::now();
  RTCDevice device = rtcNewDevice(config.c_str());
  if (!device) throw std::runtime_error("rtcNewDevice failed");
  rtcSetDeviceErrorFunction(device, embreeError, nullptr);
  rtcSetDeviceMemoryMonitorFunction(device, countMemory, &deviceBytes);
  const double deviceSeconds = secondsSince(start);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions.data(), 0,
                             3 * sizeof(float), vertexCount);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(), 0,
                             3 * sizeof(unsigned), triangleCount);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  const double cpuStart = cpuSeconds(), sysStart = systemSeconds(), faultStart = minorFaults();
  const auto commitStart = Clock::now();
  rtcCommitScene(scene);
  const double commit = secondsSince(commitStart);
  const double commitCpu = cpuSeconds() - cpuStart, commitFaults = minorFaults() - faultStart;
  const double commitSys = systemSeconds() - sysStart;
  const double total = secondsSince(start);
  const double totalCpu = cpuSeconds() - cpuBareStart, totalSys = systemSeconds() - sysBareStart;
  const long long rssBuild = statusBytes("VmRSS"), hwmBuild = statusBytes("VmHWM");
  r.add("triangles", double(triangleCount));
  r.add("bare_s", total);
  r.add("bare_cpu_s", totalCpu);
  r.add("device_s", deviceSeconds);
  r.add("commit_s", commit);
  r.add("commit_cpu_s", commitCpu);
  r.add("commit_page_faults", commitFaults);
  r.add("commit_sys_s", commitSys);
  r.add("bare_user_s", totalCpu - totalSys);
  r.add("rss_base", double(base));
  r.add("held_after_build", double(rssBuild - base));
  r.add("peak_build", double(hwmBuild - base));
  r.add("peak_reset_ok", peakOk ? 1 : 0);
  r.add("embree_bytes", double(deviceBytes.load()));
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
}

void childObjScene(const fs::path& json, Report& r) {
  const long long base = statusBytes("VmRSS");
  const bool peakOk = resetPeak();
  std::vector<std::string> warnings;
  const auto start = Clock::now();
  const rt::Scene scene = rt::loadScene(json, warnings);
  const double load = secondsSince(start);
  r.add("triangles", double(scene.triangleCount()));
  r.add("load_s", load);
  r.add("held_after_load", double(statusBytes("VmRSS") - base));
  r.add("peak_load", double(statusBytes("VmHWM") - base));
  r.add("peak_reset_ok", peakOk ? 1 : 0);
  r.add("warnings", double(warnings.size()));
}

void childObjMesh(const fs::path& obj, Report& r) {
  std::vector<std::string> warnings;
  const auto start = Clock::now();
  rt::TriangleMesh mesh = rt::loadObj(obj, warnings);
  rt::removeInvalidTriangles(mesh, warnings);
  const double load = secondsSince(start);
  r.add("triangles", double(mesh.triangles.size()));
  r.add("load_s", load);
}

void childTinyobj(const fs::path& obj, Report& r) {
  const long long base = statusBytes("VmRSS");
  const bool peakOk = resetPeak();
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  const auto start = Clock::now();
  const bool ok = reader.ParseFromFile(obj.string(), config);
  const double parse = secondsSince(start);
  if (!ok) throw std::runtime_error(obj.string() + ": tinyobjloader: " + reader.Error());
  size_t faces = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes()) faces += s.mesh.num_face_vertices.size();
  r.add("triangles", double(faces));
  r.add("parse_s", parse);
  r.add("held_after_load", double(statusBytes("VmRSS") - base));
  r.add("peak_load", double(statusBytes("VmHWM") - base));
  r.add("peak_reset_ok", peakOk ? 1 : 0);
}

}  // namespace

int childMain(const std::string& kind, int threads, const fs::path& data, const std::string& name) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  Report r;
  if (kind == "gltf")
    childGltf(data / (name + ".glb"), threads, r);
  else if (kind == "bare")
    childBare(data / (name + ".glb"), threads, r);
  else if (kind == "obj")
    childObjScene(data / (name + ".json"), r);
  else if (kind == "obj-mesh")
    childObjMesh(data / (name + ".obj"), r);
  else if (kind == "tinyobj")
    childTinyobj(data / (name + ".obj"), r);
  else
    throw std::runtime_error("unknown child kind " + kind);
  r.print();
  return 0;
}

}  // namespace load
