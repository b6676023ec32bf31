// rt_scaling_bench: time per ray against triangle count, naive backend and Embree.
//
// The naive backend (float, watertight test) and Embree (default options), closest-hit camera rays
// and any-hit shadow rays, on one and two threads. Embree's camera rays are timed twice, with
// 16-wide packets (its default: rtcIntersect16 on each 16 consecutive rays of a tile, backend
// `embree`) and one by one (packets off: rtcIntersect1 per ray, backend `embree-single`), so that
// the speed-up over the scalar naive test is shown with and without Embree's SIMD packets; shadow
// rays are single rays in both.
//
//   rt_scaling_bench [--out FILE.csv] [--quick] [--reps N] [--sizes N,N,...] [--budget TESTS]
//                    [--camera WxH] [--shadow-rays N] [--min-seconds S] [--meshes DIR]
//
// Meshes: procedurally displaced spheres with exactly N triangles (N even; a latitude–longitude
// sphere with two pole fans, its radius displaced by a fixed smooth noise), generated in memory,
// and the real meshes classic/stanford-bunny and classic/armadillo of DIR (default
// ../shared/scenes-ext from the project root; skipped with a message when absent).
//
// Rays, the same for both backends: camera rays from a pinhole camera looking at the mesh's
// bounding sphere, which fills the view (W×H pixel centres, ordered in 8×8 tiles, each tile one
// coherent batch: intersectCoherent); shadow rays (transmittance) from points on the mesh (random
// triangle, uniform barycentrics, lifted 1e-4 of the bounding radius along the face normal) to a
// point light outside it, so rays from the far side are blocked by the mesh and the rest are not.
//
// Naive work is N ray–triangle tests per ray: it times a strided sample of every ray set, of
// min(all, budget / N) rays (at least 16), and the CSV says how many (`rays` against
// `rays_available`). Nothing is extrapolated. Embree always times every ray.
//
// Each timed run repeats its pass over the rays until it lasts at least --min-seconds (`passes`);
// runs are interleaved: every repetition times every configuration of a mesh, the starting one
// rotating. Median, minimum and maximum over the repetitions. Threads: tbb::global_control, rays in
// blocks by tbb::parallel_for.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "bench_cli.h"
#include "bench_report.h"
#include "bench_stats.h"
#include "camera.h"
#include "embree_intersector.h"
#include "mesh_validation.h"
#include "naive_intersector.h"
#include "obj_loader.h"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string out = RT_SOURCE_DIR "/bench/results/scaling.csv";
  std::string meshes = RT_SOURCE_DIR "/../shared/scenes-ext";
  std::vector<long> sizes = {10, 100, 1000, 10000, 100000, 1000000};
  int reps = 3;
  double budget = 1e8;  // naive ray–triangle tests per timed pass
  int width = 256, height = 256;
  int shadowRays = 65536;
  double minSeconds = 0.2;
  bool quick = false;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  bench::CommandLine cli(
      "rt_scaling_bench",
      "Time per ray against triangle count: the naive backend and Embree, camera and shadow rays, "
      "on one and two threads.");
  cli.text("--out", o.out, "The CSV to write; FILE.meta.json goes beside it", "FILE.csv");
  const CLI::Option* quick = cli.app().add_flag(
      "--quick", o.quick, "Fewer rays and a smaller budget (explicit flags still win)");
  const CLI::Option* reps =
      cli.number("--reps", o.reps, 1, 100, "--reps wants an integer from 1 to 100",
                 "Timed repetitions of every configuration");
  cli.list<long>(
      "--sizes", o.sizes,
      "--sizes wants even triangle counts from 2 to 1e8 (the sphere is built of quads)",
      [](const std::string& item) -> std::optional<long> {
        const auto v = bench::numberIn(item, 2, 1e8);
        if (!v || long(*v) % 2 != 0) return std::nullopt;
        return long(*v);
      },
      "Triangle counts of the displaced spheres");
  const CLI::Option* budget = cli.number("--budget", o.budget, 1e3, 1e12,
                                         "--budget wants a number of tests from 1e3 to 1e12",
                                         "Naive ray-triangle tests per timed pass", "TESTS");
  const CLI::Option* camera =
      cli.size("--camera", o.width, o.height, 8, 4096, 8,
               "--camera wants WxH, multiples of 8, e.g. 256x256", "Camera rays, W×H pixels");
  const CLI::Option* shadow =
      cli.number("--shadow-rays", o.shadowRays, 16, 1e7,
                 "--shadow-rays wants an integer from 16 to 1e7", "Shadow rays per mesh");
  const CLI::Option* minSeconds =
      cli.number("--min-seconds", o.minSeconds, 0, 60, "--min-seconds wants seconds from 0 to 60",
                 "Each timed run repeats its pass until it lasts this long", "S");
  cli.text("--meshes", o.meshes, "Where classic/stanford-bunny and classic/armadillo are", "DIR");
  cli.parse(argc, argv);
  if (quick->count() > 0) {  // explicit flags still win
    if (reps->count() == 0) o.reps = 3;
    if (budget->count() == 0) o.budget = 2e7;
    if (camera->count() == 0) o.width = o.height = 128;
    if (shadow->count() == 0) o.shadowRays = 16384;
    if (minSeconds->count() == 0) o.minSeconds = 0.05;
  }
  return o;
}

// A smooth deterministic displacement of the unit sphere's radius, within ±12%.
float displacement(const glm::dvec3& p) {
  return float(1.0 +
               0.08 * std::sin(5.0 * p.x + 1.3) * std::sin(4.0 * p.y + 0.7) *
                   std::sin(6.0 * p.z + 2.1) +
               0.04 * std::sin(11.0 * p.x + 13.0 * p.y - 7.0 * p.z));
}

// A displaced latitude–longitude sphere of exactly n triangles (n even): s slices and b bands, the
// first and last bands pole fans of s triangles, the b − 2 between them of s quads; 2s(b − 1) in
// all. s is the divisor of n/2 nearest √n (so bands and slices have about the same angular size).
rt::TriangleMesh displacedSphere(long n) {
  const long k = n / 2;
  long slices = k;
  double best = 1e300;
  for (long s = 3; s <= k; ++s) {
    if (k % s != 0) continue;
    const double off = std::abs(std::log(double(s) / std::sqrt(double(n))));
    if (off < best) best = off, slices = s;
  }
  if (k < 3) slices = k;  // n = 2 or 4: a degenerate (flat) double fan, still n triangles
  const long bands = k / slices + 1;
  rt::TriangleMesh mesh;
  mesh.name = "displaced sphere " + std::to_string(n);
  const double pi = 3.14159265358979323846;
  const auto vertex = [&](double theta, double phi) {
    const glm::dvec3 dir(std::sin(theta) * std::cos(phi), std::cos(theta),
                         std::sin(theta) * std::sin(phi));
    mesh.positions.push_back(glm::vec3(dir * double(displacement(dir))));
  };
  mesh.positions.reserve(size_t(slices * (bands - 1) + 2));
  vertex(0.0, 0.0);  // north pole: index 0
  for (long j = 1; j < bands; ++j)
    for (long i = 0; i < slices; ++i)
      vertex(pi * double(j) / double(bands), 2.0 * pi * double(i) / double(slices));
  vertex(pi, 0.0);  // south pole: the last index
  const auto ring = [&](long j, long i) { return uint32_t(1 + (j - 1) * slices + (i % slices)); };
  const uint32_t south = uint32_t(mesh.positions.size() - 1);
  mesh.triangles.reserve(size_t(n));
  for (long i = 0; i < slices; ++i) mesh.triangles.push_back({0u, ring(1, i + 1), ring(1, i)});
  for (long j = 1; j + 1 < bands; ++j) {
    for (long i = 0; i < slices; ++i) {
      mesh.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i)});
      mesh.triangles.push_back({ring(j, i + 1), ring(j + 1, i + 1), ring(j + 1, i)});
    }
  }
  for (long i = 0; i < slices; ++i)
    mesh.triangles.push_back({south, ring(bands - 1, i), ring(bands - 1, i + 1)});
  if (long(mesh.triangles.size()) != n)
    throw std::logic_error("displaced sphere: wrong triangle count");
  return mesh;
}

struct MeshCase {
  std::string name;  // for the CSV: "displaced-sphere" or the model's directory name
  bool procedural = true;
  rt::TriangleMesh mesh;
};

struct RaySets {
  std::vector<rt::Ray> camera, shadow;
};

RaySets makeRays(const rt::TriangleMesh& mesh, const Options& opt) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : mesh.positions)
    lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const glm::dvec3 centre = 0.5 * (lo + hi);
  double radius = 0.0;
  for (const glm::vec3& p : mesh.positions)
    radius = std::max(radius, glm::length(glm::dvec3(p) - centre));
  RaySets sets;

  // The camera: at 2.6 bounding radii, the bounding sphere just filling the vertical field of view.
  const glm::dvec3 from = centre + radius * glm::dvec3(0.4, 0.3, 2.55);
  const double distance = glm::length(from - centre);
  rt::Camera cam;
  cam.from = glm::vec3(from);
  cam.to = glm::vec3(centre);
  cam.up = {0, 1, 0};
  cam.fovY = float(2.0 * std::asin(radius / distance) * 180.0 / 3.14159265358979323846);
  const rt::PinholeCamera camera(cam, opt.width, opt.height);
  sets.camera.reserve(size_t(opt.width) * size_t(opt.height));
  for (int ty = 0; ty < opt.height; ty += 8)
    for (int tx = 0; tx < opt.width; tx += 8)
      for (int y = ty; y < ty + 8; ++y)
        for (int x = tx; x < tx + 8; ++x) sets.camera.push_back(camera.ray(x + 0.5, y + 0.5));

  // Shadow rays toward a light above, right and in front of the mesh.
  const glm::dvec3 light = centre + radius * glm::dvec3(2.0, 3.0, 2.5);
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<size_t> pick(0, mesh.triangles.size() - 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  while (int(sets.shadow.size()) < opt.shadowRays) {
    const glm::uvec3 t = mesh.triangles[pick(rng)];
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double len = glm::length(n);
    if (!(len > 0.0)) continue;
    double u = u01(rng), v = u01(rng);
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
    const glm::dvec3 p = (1.0 - u - v) * a + u * b + v * c + (1e-4 * radius / len) * n;
    rt::Ray ray;
    ray.origin = glm::vec3(p);
    ray.direction = glm::vec3(light - p);
    ray.tMax = 1.0f;
    sets.shadow.push_back(ray);
  }
  return sets;
}

// Every k-th ray, k chosen so that at most `count` are kept.
std::vector<rt::Ray> strided(const std::vector<rt::Ray>& rays, size_t count) {
  if (count >= rays.size()) return rays;
  const size_t stride = (rays.size() + count - 1) / count;
  std::vector<rt::Ray> out;
  for (size_t i = 0; i < rays.size(); i += stride) out.push_back(rays[i]);
  return out;
}

enum class Backend { Naive, Embree, EmbreeSingle };
enum class RayKind { Camera, Shadow };

struct Config {
  Backend backend = Backend::Naive;
  RayKind kind = RayKind::Camera;
  int threads = 1;
  const rt::Intersector* intersector = nullptr;
  const std::vector<rt::Ray>* rays = nullptr;
  int passes = 1;
  double hitFraction = 0.0;  // camera: rays that hit; shadow: rays fully blocked
  std::vector<double> nsPerRay;
  std::vector<char> found;  // per ray of the first pass: hit (camera) or blocked (shadow)
};

// One timed run: `passes` passes over the rays; returns seconds.
double run(Config& c, bool record) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(c.threads));
  const std::vector<rt::Ray>& rays = *c.rays;
  const size_t n = rays.size();
  // Camera batches are the 8×8 tiles; a small naive sample is split finer so both threads work.
  const size_t block = std::clamp<size_t>(n / 32, 1, 64);
  const size_t blocks = (n + block - 1) / block;
  std::vector<rt::Hit> hits(n);
  std::vector<float> light(n);
  const auto start = bench::Clock::now();
  for (int p = 0; p < c.passes; ++p) {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks), [&](const tbb::blocked_range<size_t>& r) {
          for (size_t b = r.begin(); b < r.end(); ++b) {
            const size_t first = b * block, count = std::min(block, n - first);
            if (c.kind == RayKind::Camera) {
              c.intersector->intersectCoherent(std::span<const rt::Ray>(rays.data() + first, count),
                                               std::span<rt::Hit>(hits.data() + first, count));
            } else {
              for (size_t i = first; i < first + count; ++i)
                light[i] = c.intersector->transmittance(rays[i]).x;
            }
          }
        });
  }
  const double seconds = bench::secondsSince(start);
  if (record) {
    c.found.resize(n);
    size_t positive = 0;
    for (size_t i = 0; i < n; ++i) {
      c.found[i] = c.kind == RayKind::Camera ? hits[i].found() : light[i] == 0.0f;
      positive += size_t(c.found[i]);
    }
    c.hitFraction = n ? double(positive) / double(n) : 0.0;
  }
  return seconds;
}

const char* backendName(Backend b) {
  return b == Backend::Naive ? "naive" : b == Backend::Embree ? "embree" : "embree-single";
}
const char* kindName(RayKind k) { return k == RayKind::Camera ? "camera" : "shadow"; }

void measure(const MeshCase& mc, const Options& opt, std::ofstream& csv) {
  rt::Scene scene;
  scene.name = mc.name;
  scene.materials.push_back(rt::Material{});
  scene.materialNames.push_back("default");
  scene.meshes.push_back(mc.mesh);
  const size_t triangles = scene.triangleCount();
  const RaySets rays = makeRays(scene.meshes[0], opt);

  const auto buildStart = bench::Clock::now();
  const rt::EmbreeIntersector embree(scene);
  const double buildSeconds = bench::secondsSince(buildStart);
  rt::EmbreeOptions single;
  single.packets = false;
  const rt::EmbreeIntersector embreeSingle(scene, single);
  const rt::NaiveIntersector naive(scene, {rt::TriangleTest::Watertight, rt::Precision::Float});

  const size_t sampleCount = std::max<size_t>(16, size_t(opt.budget / double(triangles)));
  const std::vector<rt::Ray> naiveCamera = strided(rays.camera, sampleCount);
  const std::vector<rt::Ray> naiveShadow = strided(rays.shadow, sampleCount);

  std::vector<Config> configs;
  for (Backend b : {Backend::Naive, Backend::Embree})
    for (RayKind k : {RayKind::Camera, RayKind::Shadow})
      for (int threads : {1, 2}) {
        Config c;
        c.backend = b, c.kind = k, c.threads = threads;
        c.intersector = b == Backend::Naive ? static_cast<const rt::Intersector*>(&naive) : &embree;
        c.rays = b == Backend::Naive ? (k == RayKind::Camera ? &naiveCamera : &naiveShadow)
                                     : (k == RayKind::Camera ? &rays.camera : &rays.shadow);
        configs.push_back(std::move(c));
      }
  for (int threads : {1, 2}) {  // after the others: the checks below index them
    Config c;
    c.backend = Backend::EmbreeSingle, c.kind = RayKind::Camera, c.threads = threads;
    c.intersector = &embreeSingle;
    c.rays = &rays.camera;
    configs.push_back(std::move(c));
  }

  std::printf(
      "%s: %zu triangles, Embree build %.3f s; naive times %zu of %zu camera and %zu of %zu shadow "
      "rays\n",
      mc.mesh.name.c_str(), triangles, buildSeconds, naiveCamera.size(), rays.camera.size(),
      naiveShadow.size(), rays.shadow.size());
  std::fflush(stdout);

  // Warm-up: one pass each, which also sets the passes per run and records the results.
  for (Config& c : configs) {
    const double seconds = run(c, true);
    c.passes = int(std::clamp(std::ceil(opt.minSeconds / std::max(seconds, 1e-9)), 1.0, 100000.0));
  }
  // The naive sample against Embree's answers for the same rays (a check, not a timing).
  for (RayKind k : {RayKind::Camera, RayKind::Shadow}) {
    const Config& nv = configs[k == RayKind::Camera ? 0 : 2];
    const Config& em = configs[k == RayKind::Camera ? 4 : 6];
    const std::vector<rt::Ray>& all = k == RayKind::Camera ? rays.camera : rays.shadow;
    const size_t stride =
        nv.rays->size() >= all.size() ? 1 : (all.size() + sampleCount - 1) / sampleCount;
    size_t disagree = 0;
    for (size_t i = 0; i < nv.found.size(); ++i)
      disagree += size_t(nv.found[i] != em.found[i * stride]);
    std::printf("  %s rays: naive and Embree disagree on %zu of %zu sampled rays (hit/blocked)\n",
                kindName(k), disagree, nv.found.size());
  }

  {
    const Config& packets = configs[4];
    const Config& single = configs[8];
    size_t differ = 0;
    for (size_t i = 0; i < packets.found.size(); ++i)
      differ += size_t(packets.found[i] != single.found[i]);
    std::printf("  camera rays: Embree packets and single rays disagree on %zu of %zu (hit)\n",
                differ, packets.found.size());
  }

  bench::interleave(configs, opt.reps, [](Config& c) {
    const double seconds = run(c, false);
    c.nsPerRay.push_back(seconds * 1e9 / (double(c.passes) * double(c.rays->size())));
  });

  for (const Config& c : configs) {
    const auto [med, lo, hi] = bench::summarize(c.nsPerRay);
    const size_t available = c.kind == RayKind::Camera ? rays.camera.size() : rays.shadow.size();
    char line[512];
    std::snprintf(line, sizeof line, "%s,%zu,%s,%s,%d,%zu,%.4g,%.4g,%.4g,%zu,%d,%d,%.4f,%.4f\n",
                  mc.name.c_str(), triangles, backendName(c.backend), kindName(c.kind), c.threads,
                  c.rays->size(), med, lo, hi, available, c.passes, opt.reps, c.hitFraction,
                  c.backend != Backend::Naive ? buildSeconds : 0.0);
    csv << line;
    std::printf(
        "  %-13s %-6s %d thread%s: %10.1f ns/ray (min %.1f, max %.1f) over %zu rays x %d passes\n",
        backendName(c.backend), kindName(c.kind), c.threads, c.threads == 1 ? " " : "s", med, lo,
        hi, c.rays->size(), c.passes);
  }
  csv.flush();
  std::fflush(stdout);
}

// The real meshes of opt.meshes that are there, measured; returns their names.
std::vector<std::string> measureRealMeshes(const Options& opt, std::ofstream& csv) {
  std::vector<std::string> realMeshes;
  const fs::path dir(opt.meshes);
  if (!fs::is_directory(dir)) {
    std::printf("skipping the real meshes: %s is absent\n", dir.string().c_str());
    return realMeshes;
  }
  for (const char* model : {"classic/stanford-bunny", "classic/armadillo"}) {
    const fs::path modelDir = dir / model;
    fs::path obj;
    if (fs::is_directory(modelDir))
      for (const auto& e : fs::directory_iterator(modelDir))
        if (e.path().extension() == ".obj" && (obj.empty() || e.path() < obj)) obj = e.path();
    if (obj.empty()) {
      std::printf("skipping %s: no .obj in %s\n", model, modelDir.string().c_str());
      continue;
    }
    std::vector<std::string> warnings;
    rt::TriangleMesh mesh = rt::loadObj(obj, warnings);
    rt::removeInvalidTriangles(mesh, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    realMeshes.push_back(fs::path(model).filename().string());
    measure({fs::path(model).filename().string(), false, std::move(mesh)}, opt, csv);
  }
  return realMeshes;
}

// FILE.meta.json beside the CSV: the run's settings and the machine's load, for the plot.
std::string writeMeta(const Options& opt, const std::string& loadBefore, double total,
                      const std::vector<std::string>& realMeshes) {
  const std::string metaPath = bench::besidePath(opt.out, ".meta.json");
  std::ofstream meta(metaPath);
  meta << "{\n  \"camera_width\": " << opt.width << ",\n  \"camera_height\": " << opt.height
       << ",\n  \"shadow_rays\": " << opt.shadowRays << ",\n  \"repetitions\": " << opt.reps
       << ",\n  \"naive_budget_tests\": " << opt.budget
       << ",\n  \"min_seconds_per_run\": " << opt.minSeconds
       << ",\n  \"quick\": " << (opt.quick ? "true" : "false")
       << ",\n  \"naive\": \"float, watertight\",\n  \"embree\": \"default options (medium build "
          "quality, not robust)\""
       << ",\n  \"hardware_threads\": " << std::thread::hardware_concurrency()
       << ",\n  \"load_average_before\": " << bench::jsonString(loadBefore)
       << ",\n  \"load_average_after\": " << bench::jsonString(bench::loadAverage(""))
       << ",\n  \"total_seconds\": " << total << ",\n  \"real_meshes\": [";
  for (size_t i = 0; i < realMeshes.size(); ++i)
    meta << (i ? ", " : "") << bench::jsonString(realMeshes[i]);
  meta << "]\n}\n";
  meta.close();
  if (!meta) throw std::runtime_error("cannot write " + metaPath);
  return metaPath;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    std::ofstream csv = bench::openOutput(opt.out);
    csv << "mesh,triangles,backend,ray_kind,threads,rays,ns_per_ray_median,min,max,rays_available,"
           "passes,"
           "repetitions,hit_fraction,build_s\n";

    const std::string loadBefore = bench::loadAverage("");
    const auto totalStart = bench::Clock::now();
    std::printf(
        "rt_scaling_bench: camera %dx%d, %d shadow rays, %d repetitions, naive budget %.3g tests "
        "per pass%s\n",
        opt.width, opt.height, opt.shadowRays, opt.reps, opt.budget, opt.quick ? " (quick)" : "");
    for (long n : opt.sizes) measure({"displaced-sphere", true, displacedSphere(n)}, opt, csv);
    const std::vector<std::string> realMeshes = measureRealMeshes(opt, csv);
    csv.close();
    if (!csv) throw std::runtime_error("cannot write " + opt.out);
    const double total = bench::secondsSince(totalStart);
    const std::string metaPath = writeMeta(opt, loadBefore, total, realMeshes);
    std::printf("wrote %s and %s in %.1f s\n", opt.out.c_str(), metaPath.c_str(), total);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_scaling_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
