// Loading a million-triangle mesh: what rt's loaders and BVH build cost against bare Embree and
// bare tinyobjloader, in time and memory, on one and two threads.
//
//   rt_load_bench --data DIR [--name mesh1m] [--reps N] [--out FILE.csv] [--md FILE.md]
//
// DIR holds what rt_gen_mesh wrote: NAME.glb, NAME.obj and NAME.json (a scene naming the OBJ).
//
// Every measurement runs in a child process of its own (this program re-executed with --child), so
// each starts from the same baseline: resident memory is read from /proc/self/status (VmRSS) at
// the child's start, after loading and after the build, and the peak (VmHWM) is reset between the
// phases by writing "5" to /proc/self/clear_refs (Linux ≥ 4.0). Memory figures are those
// differences divided by the triangle count. The runs:
//
//   gltf     rt::loadGltf(NAME.glb), then rt::EmbreeIntersector over the scene (default options:
//            medium build quality, not robust; threads = N, as `rt render --threads N` sets it);
//            also the intersector's memoryBytes()
//   bare     NAME.glb loaded by rt and its triangles copied out, untimed; the copy is the baseline.
//            Timed: rtcNewDevice("threads=N,verbose=0"), one RTC_GEOMETRY_TYPE_TRIANGLE geometry
//            with shared vertex and index buffers (as rt shares its arrays), rtcCommitScene at
//            RTC_BUILD_QUALITY_MEDIUM: the same calls rt's intersector makes, nothing else
//   obj      rt::loadScene(NAME.json): the JSON scene and its OBJ mesh, as `rt render` loads it
//   obj-mesh rt::loadObj(NAME.obj) and rt::removeInvalidTriangles, the mesh part of the above
//   tinyobj  tinyobj::ObjReader::ParseFromFile(NAME.obj), no triangulation: tinyobjloader's parse alone
//
// Threads: every child runs under tbb::global_control(max_allowed_parallelism, N), as `rt render
// --threads N` does; both devices (rt's through EmbreeOptions::threads) get "threads=N". Loading is serial in rt; the builds
// run at N = 1 and 2. Repetitions are interleaved (each round runs every configuration once, the
// starting one rotating), after one discarded warm-up round; medians, minima and maxima.
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tiny_obj_loader.h>

#include "embree_intersector.h"
#include "gltf_loader.h"
#include "mesh_validation.h"
#include "obj_loader.h"
#include "scene_loader.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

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
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The kernel's share of cpuSeconds(): page faults, among them the zeroing of huge pages.
double systemSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

// ---------------------------------------------------------------------------------------------
// The child: one measurement, printed as "key value" lines.

// A field of /proc/self/status in bytes (the file gives kB), or -1.
long long statusBytes(const char* field) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(field);
  while (std::getline(f, line))
    if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':') return std::atoll(line.c_str() + n + 1) * 1024;
  return -1;
}

// Resets VmHWM to the current VmRSS; false where the kernel refuses.
bool resetPeak() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.close();
  return bool(f);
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
  std::vector<float> positions;  // x, y, z per vertex, then one spare float for Embree's 16-byte loads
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
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions.data(), 0, 3 * sizeof(float),
                             vertexCount);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(), 0, 3 * sizeof(unsigned),
                             triangleCount);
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

int childMain(const std::string& kind, int threads, const fs::path& data, const std::string& name) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  Report r;
  if (kind == "gltf") childGltf(data / (name + ".glb"), threads, r);
  else if (kind == "bare") childBare(data / (name + ".glb"), threads, r);
  else if (kind == "obj") childObjScene(data / (name + ".json"), r);
  else if (kind == "obj-mesh") childObjMesh(data / (name + ".obj"), r);
  else if (kind == "tinyobj") childTinyobj(data / (name + ".obj"), r);
  else throw std::runtime_error("unknown child kind " + kind);
  r.print();
  return 0;
}

// ---------------------------------------------------------------------------------------------
// The parent: runs the children, interleaved, and writes the CSV and the markdown.

struct Options {
  fs::path data;
  std::string name = "mesh1m";
  int reps = 11;
  std::string out = RT_SOURCE_DIR "/bench/results/load.csv";
  std::string md = RT_SOURCE_DIR "/bench/results/load.md";
};

[[noreturn]] void usage(const std::string& message) {
  std::fprintf(stderr,
               "rt_load_bench: %s\nusage: rt_load_bench --data DIR [--name mesh1m] [--reps N] [--out FILE.csv] "
               "[--md FILE.md]\n",
               message.c_str());
  std::exit(2);
}

struct Config {
  std::string kind;
  int threads;
  std::map<std::string, std::vector<double>> samples;
};

// Runs this program as a child measuring `kind` and returns its key-value lines.
std::map<std::string, double> runChild(const Options& o, const std::string& kind, int threads) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const std::string threadText = std::to_string(threads), dataText = o.data.string();
  std::vector<std::string> args = {"rt_load_bench", "--child", kind, "--threads", threadText, "--data", dataText,
                                   "--name", o.name};
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the " + kind + " child (" + threadText + " threads) failed");
  std::map<std::string, double> values;
  std::istringstream in(text);
  std::string key;
  double v;
  while (in >> key >> v) values[key] = v;
  return values;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "?";
  return a + " " + b + " " + c;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

int parentMain(const Options& o) {
  const fs::path glb = o.data / (o.name + ".glb"), obj = o.data / (o.name + ".obj"), json = o.data / (o.name + ".json");
  for (const fs::path& p : {glb, obj, json})
    if (!fs::is_regular_file(p)) throw std::runtime_error(p.string() + " is missing (run rt_gen_mesh first)");

  std::vector<Config> configs = {{"gltf", 1, {}}, {"gltf", 2, {}}, {"bare", 1, {}}, {"bare", 2, {}},
                                 {"obj", 2, {}},  {"obj-mesh", 2, {}}, {"tinyobj", 2, {}}};
  const std::string loadBefore = loadAverage();
  const auto totalStart = Clock::now();
  std::printf("rt_load_bench: %s, %d repetitions after one warm-up round, %zu configurations\n", o.data.c_str(),
              o.reps, configs.size());
  std::fflush(stdout);
  for (int rep = -1; rep < o.reps; ++rep) {
    for (size_t j = 0; j < configs.size(); ++j) {
      Config& c = configs[(j + size_t(std::max(rep, 0))) % configs.size()];
      const auto values = runChild(o, c.kind, c.threads);
      if (rep < 0) continue;  // warm-up: page cache, CPU frequency
      for (const auto& [k, v] : values) c.samples[k].push_back(v);
    }
    if (rep >= 0) std::printf("  round %d of %d done\n", rep + 1, o.reps), std::fflush(stdout);
  }
  const double total = secondsSince(totalStart);

  const auto find = [&](const std::string& kind, int threads) -> Config& {
    for (Config& c : configs)
      if (c.kind == kind && c.threads == threads) return c;
    throw std::logic_error("no configuration " + kind);
  };
  const auto med = [&](const std::string& kind, int threads, const std::string& key) {
    return median(find(kind, threads).samples[key]);
  };
  const double triangles = med("gltf", 2, "triangles");
  const double vertices = med("gltf", 2, "vertices");
  for (const Config& c : configs) {
    const auto it = c.samples.find("triangles");
    if (it == c.samples.end() || *std::min_element(it->second.begin(), it->second.end()) != triangles ||
        *std::max_element(it->second.begin(), it->second.end()) != triangles)
      throw std::runtime_error(c.kind + " saw a different triangle count");
  }
  bool peakOk = true;
  for (Config& c : configs)
    for (double v : c.samples["peak_reset_ok"]) peakOk = peakOk && v == 1;

  // The CSV: one row per configuration and figure.
  fs::create_directories(fs::path(o.out).parent_path());
  std::ofstream csv(o.out);
  csv << "run,threads,figure,median,min,max,repetitions,per_triangle_median\n";
  for (Config& c : configs) {
    for (const auto& [key, v] : c.samples) {
      if (key == "triangles" || key == "peak_reset_ok" || key == "rss_base" || key == "warnings" || key == "vertices")
        continue;
      const bool bytes = !key.ends_with("_s");
      csv << c.kind << "," << c.threads << "," << key << "," << fmt("%.6g", median(v)) << ","
          << fmt("%.6g", *std::min_element(v.begin(), v.end())) << "," << fmt("%.6g", *std::max_element(v.begin(), v.end()))
          << "," << v.size() << "," << (bytes ? fmt("%.2f", median(v) / triangles) : "") << "\n";
    }
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + o.out);

  // The markdown section.
  const auto range = [&](const std::string& kind, int threads, const std::string& key, const char* format) {
    std::vector<double>& v = find(kind, threads).samples[key];
    return fmt(format, median(v)) + " (" + fmt(format, *std::min_element(v.begin(), v.end())) + "–" +
           fmt(format, *std::max_element(v.begin(), v.end())) + ")";
  };
  const auto perTri = [&](const std::string& kind, int threads, const std::string& key) {
    return fmt("%.1f", med(kind, threads, key) / triangles);
  };
  const auto least = [&](const std::string& kind, int threads, const std::string& key) {
    const std::vector<double>& v = find(kind, threads).samples[key];
    return *std::min_element(v.begin(), v.end());
  };
  const double ratio1 = med("gltf", 1, "load_build_s") / med("bare", 1, "bare_s");
  const double ratio2 = med("gltf", 2, "load_build_s") / med("bare", 2, "bare_s");
  const double held2 = med("gltf", 2, "held_after_build") / triangles;
  std::ostringstream md;
  md << "# Loading a 1M-triangle mesh\n\n"
     << "Written by `rt_load_bench` (bench/load_bench.cpp) from `rt_gen_mesh`'s closed cube-sphere of "
     << fmt("%.0f", triangles) << " triangles and " << fmt("%.0f", vertices) << " vertices (GLB "
     << fmt("%.1f", double(fs::file_size(glb)) / 1e6) << " MB, OBJ " << fmt("%.1f", double(fs::file_size(obj)) / 1e6)
     << " MB). Each figure is the median (minimum–maximum) of " << o.reps
     << " interleaved runs, each run a fresh process; " << std::thread::hardware_concurrency()
     << " hardware threads, load average " << loadBefore << " before and " << loadAverage() << " after ("
     << fmt("%.0f", total) << " s in all).\n\n"
     << "## GLB: rt's load and build against a bare Embree build\n\n"
     << "Seconds. Bare Embree: `rtcNewDevice(\"threads=N\")`, one triangle geometry over shared buffers of the same "
        "triangles, `rtcCommitScene` at medium quality (what rt's intersector calls, without rt's loader).\n\n"
     << "| | 1 thread | 2 threads |\n|---|---|---|\n"
     << "| rt `loadGltf` | " << range("gltf", 1, "load_s", "%.3f") << " | " << range("gltf", 2, "load_s", "%.3f") << " |\n"
     << "| rt `EmbreeIntersector` build | " << range("gltf", 1, "build_s", "%.3f") << " | "
     << range("gltf", 2, "build_s", "%.3f") << " |\n"
     << "| rt load + build | " << range("gltf", 1, "load_build_s", "%.3f") << " | "
     << range("gltf", 2, "load_build_s", "%.3f") << " |\n"
     << "| bare Embree: device + geometry + commit | " << range("bare", 1, "bare_s", "%.3f") << " | "
     << range("bare", 2, "bare_s", "%.3f") << " |\n"
     << "| of which `rtcCommitScene` | " << range("bare", 1, "commit_s", "%.3f") << " | "
     << range("bare", 2, "commit_s", "%.3f") << " |\n"
     << "| **(load + build) / bare** (goal ≤ 1.5) | **" << fmt("%.2f", ratio1) << "** | **" << fmt("%.2f", ratio2)
     << "** |\n"
     << "| the same ratio from the fastest runs | " << fmt("%.2f", least("gltf", 1, "load_build_s") / least("bare", 1, "bare_s"))
     << " | " << fmt("%.2f", least("gltf", 2, "load_build_s") / least("bare", 2, "bare_s")) << " |\n"
     << "| the same ratio in CPU seconds (all threads; robust to other load, blind to scaling) | "
     << fmt("%.2f", med("gltf", 1, "load_build_cpu_s") / med("bare", 1, "bare_cpu_s")) << " | "
     << fmt("%.2f", med("gltf", 2, "load_build_cpu_s") / med("bare", 2, "bare_cpu_s")) << " |\n"
     << "| the same ratio in user CPU seconds (without the kernel's page-fault time) | "
     << fmt("%.2f", med("gltf", 1, "load_build_user_s") / med("bare", 1, "bare_user_s")) << " | "
     << fmt("%.2f", med("gltf", 2, "load_build_user_s") / med("bare", 2, "bare_user_s")) << " |\n"
     << "| build / bare | " << fmt("%.2f", med("gltf", 1, "build_s") / med("bare", 1, "bare_s")) << " | "
     << fmt("%.2f", med("gltf", 2, "build_s") / med("bare", 2, "bare_s")) << " |\n"
     << "| load / bare | " << fmt("%.2f", med("gltf", 1, "load_s") / med("bare", 1, "bare_s")) << " | "
     << fmt("%.2f", med("gltf", 2, "load_s") / med("bare", 2, "bare_s")) << " |\n\n"
     << "## Thread scaling of the build, 1 → 2 threads\n\n"
     << "| | 1 thread (M triangles/s) | 2 threads (M triangles/s) | speed-up |\n|---|---|---|---|\n"
     << "| rt `EmbreeIntersector` | " << fmt("%.2f", triangles / med("gltf", 1, "build_s") * 1e-6) << " | "
     << fmt("%.2f", triangles / med("gltf", 2, "build_s") * 1e-6) << " | "
     << fmt("%.2f", med("gltf", 1, "build_s") / med("gltf", 2, "build_s")) << "× |\n"
     << "| bare `rtcCommitScene` | " << fmt("%.2f", triangles / med("bare", 1, "commit_s") * 1e-6) << " | "
     << fmt("%.2f", triangles / med("bare", 2, "commit_s") * 1e-6) << " | "
     << fmt("%.2f", med("bare", 1, "commit_s") / med("bare", 2, "commit_s")) << "× |\n"
     << "| rt `EmbreeIntersector`, fastest run | " << fmt("%.2f", triangles / least("gltf", 1, "build_s") * 1e-6) << " | "
     << fmt("%.2f", triangles / least("gltf", 2, "build_s") * 1e-6) << " | "
     << fmt("%.2f", least("gltf", 1, "build_s") / least("gltf", 2, "build_s")) << "× |\n"
     << "| bare `rtcCommitScene`, fastest run | " << fmt("%.2f", triangles / least("bare", 1, "commit_s") * 1e-6) << " | "
     << fmt("%.2f", triangles / least("bare", 2, "commit_s") * 1e-6) << " | "
     << fmt("%.2f", least("bare", 1, "commit_s") / least("bare", 2, "commit_s")) << "× |\n\n"
     << "CPU seconds per wall second during the build (median; 2.0 would be both threads busy throughout): rt "
     << fmt("%.2f", med("gltf", 1, "build_cpu_s") / med("gltf", 1, "build_s")) << " and "
     << fmt("%.2f", med("gltf", 2, "build_cpu_s") / med("gltf", 2, "build_s")) << ", bare "
     << fmt("%.2f", med("bare", 1, "commit_cpu_s") / med("bare", 1, "commit_s")) << " and "
     << fmt("%.2f", med("bare", 2, "commit_cpu_s") / med("bare", 2, "commit_s"))
     << " at 1 and 2 threads. Under a load average above the core count, the wall-clock figures measure the "
        "machine's other work as much as ours; the fastest runs are the least disturbed.\n\n"
     << "Kernel (system) CPU seconds during the build, median (min–max): rt " << range("gltf", 1, "build_sys_s", "%.3f")
     << " and " << range("gltf", 2, "build_sys_s", "%.3f") << ", bare " << range("bare", 1, "commit_sys_s", "%.3f")
     << " and " << range("bare", 2, "commit_sys_s", "%.3f") << " at 1 and 2 threads; page faults during the build: rt "
     << fmt("%.0f", med("gltf", 1, "build_page_faults")) << ", bare " << fmt("%.0f", med("bare", 1, "commit_page_faults"))
     << ". Embree asks for transparent huge pages for its BVH memory (madvise), so most of those faults each zero "
        "a 2 MB page; a build far above its fastest run spends the difference there, in the kernel, not in Embree's "
        "or rt's code.\n\n"
     << "## OBJ: rt's load against tinyobjloader's parse\n\n"
     << "Seconds, 2 threads (loading is serial).\n\n"
     << "| | seconds | × tinyobjloader |\n|---|---|---|\n"
     << "| rt `loadScene` (the JSON scene and its OBJ mesh: what `rt render` loads) | " << range("obj", 2, "load_s", "%.3f")
     << " | " << fmt("%.2f", med("obj", 2, "load_s") / med("tinyobj", 2, "parse_s")) << " |\n"
     << "| rt `loadObj` + `removeInvalidTriangles` | " << range("obj-mesh", 2, "load_s", "%.3f") << " | "
     << fmt("%.2f", med("obj-mesh", 2, "load_s") / med("tinyobj", 2, "parse_s")) << " |\n"
     << "| tinyobjloader `ObjReader::ParseFromFile` alone | " << range("tinyobj", 2, "parse_s", "%.3f") << " | 1 |\n\n"
     << "## Memory, bytes per triangle\n\n"
     << "Resident memory (VmRSS) above the process's baseline before loading; peaks from VmHWM, reset between "
        "the phases"
     << (peakOk ? "" : " (**the reset failed in some runs: those peaks are the whole process's**)") << ". The mesh's "
     << "own arrays (positions and indices) are " << fmt("%.1f", (12.0 * vertices + 12.0 * triangles) / triangles)
     << " bytes per triangle.\n\n"
     << "| | 1 thread | 2 threads |\n|---|---|---|\n"
     << "| rt: held after load (the scene) | " << perTri("gltf", 1, "held_after_load") << " | "
     << perTri("gltf", 2, "held_after_load") << " |\n"
     << "| **rt: held after load + build** (goal ≤ 100) | " << perTri("gltf", 1, "held_after_build") << " | **"
     << perTri("gltf", 2, "held_after_build") << "** |\n"
     << "| rt: the same once `malloc_trim(0)` has returned the allocator's free pages (a diagnostic) | "
     << perTri("gltf", 1, "held_after_build_trimmed") << " | " << perTri("gltf", 2, "held_after_build_trimmed") << " |\n"
     << "| rt: peak during `loadGltf` | " << perTri("gltf", 1, "peak_load") << " | " << perTri("gltf", 2, "peak_load")
     << " |\n"
     << "| rt: peak during the build | " << perTri("gltf", 1, "peak_build") << " | " << perTri("gltf", 2, "peak_build")
     << " |\n"
     << "| rt: Embree `memoryBytes()` | " << perTri("gltf", 1, "embree_bytes") << " | "
     << perTri("gltf", 2, "embree_bytes") << " |\n"
     << "| bare Embree: held after the build (its BVH; the triangles are the baseline) | "
     << perTri("bare", 1, "held_after_build") << " | " << perTri("bare", 2, "held_after_build") << " |\n"
     << "| bare Embree: peak during the build | " << perTri("bare", 1, "peak_build") << " | "
     << perTri("bare", 2, "peak_build") << " |\n"
     << "| bare Embree: memory monitor | " << perTri("bare", 1, "embree_bytes") << " | "
     << perTri("bare", 2, "embree_bytes") << " |\n"
     << "| rt `loadScene` (OBJ): held after load | | " << perTri("obj", 2, "held_after_load") << " |\n"
     << "| rt `loadScene` (OBJ): peak during load | | " << perTri("obj", 2, "peak_load") << " |\n"
     << "| tinyobjloader: held after parse | | " << perTri("tinyobj", 2, "held_after_load") << " |\n"
     << "| tinyobjloader: peak during parse | | " << perTri("tinyobj", 2, "peak_load") << " |\n\n"
     << "Goals at 2 threads: (load + build) / bare = " << fmt("%.2f", ratio2) << (ratio2 <= 1.5 ? " (met)" : " (**missed**)")
     << "; held " << fmt("%.1f", held2) << " bytes per triangle" << (held2 <= 100 ? " (met)" : " (**missed**)") << ".\n";
  std::ofstream mdFile(o.md);
  mdFile << md.str();
  mdFile.close();
  if (!mdFile) throw std::runtime_error("cannot write " + o.md);
  std::fputs(md.str().c_str(), stdout);
  std::printf("\nwrote %s and %s\n", o.out.c_str(), o.md.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string child;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--data") o.data = value;
    else if (arg == "--name") o.name = value;
    else if (arg == "--out") o.out = value;
    else if (arg == "--md") o.md = value;
    else if (arg == "--child") child = value;
    else if (arg == "--reps" || arg == "--threads") {
      char* end = nullptr;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || v < 1 || v > 100) usage(arg + " wants an integer from 1 to 100");
      (arg == "--reps" ? o.reps : threads) = int(v);
    } else {
      usage("unknown option " + arg);
    }
  }
  if (o.data.empty()) usage("--data DIR is required");
  try {
    if (!child.empty()) return childMain(child, threads > 0 ? threads : 1, o.data, o.name);
    return parentMain(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_load_bench: %s\n", e.what());
    return 1;
  }
}
