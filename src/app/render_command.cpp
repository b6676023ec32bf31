#include "render_command.h"

#include "process_clock.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <tbb/global_control.h>

#include "gltf_loader.h"
#include "image_compare.h"
#include "image_output.h"
#include "input_error.h"
#include "process_clock.h"
#include "ray_tree_report.h"
#include "render_stats.h"
#include "renderer.h"
#include "scene_loader.h"
#include "exposure.h"

namespace rt {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kOverTolerance = 3;

// "a,b,c" as `count` integers; InputError naming the option otherwise.
std::vector<int> integerList(const std::string& text, size_t count, const char* option, const char* form) {
  std::vector<int> values;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    char* stop = nullptr;
    errno = 0;
    const long v = std::strtol(item.c_str(), &stop, 10);
    const bool plain = !item.empty() && (std::isdigit(static_cast<unsigned char>(item[0])) || item[0] == '-');
    if (!plain || *stop != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX)
      throw rt::InputError(std::string(option) + ": expected " + form + ", got \"" + text + "\"");
    values.push_back(int(v));
    at = end + 1;
  }
  if (values.size() != count) throw rt::InputError(std::string(option) + ": expected " + form + ", got \"" + text + "\"");
  return values;
}

rt::AovSelection aovSelection(const std::string& text) {
  rt::AovSelection s;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string name = text.substr(at, end - at);
    if (name == "z") s.z = true;
    else if (name == "n") s.normal = true;
    else if (name == "albedo") s.albedo = true;
    else if (name == "id") s.id = true;
    else throw rt::InputError("--aov: unknown channel \"" + name + "\" (expected any of z, n, albedo, id)");
    at = end + 1;
  }
  return s;
}

// CLI11's NonNegativeNumber lets NaN through and prints DBL_MAX in full.
double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

int runRender(const RenderCommand& command) {
  std::vector<std::filesystem::path> outputs(command.outputs.begin(), command.outputs.end());
  for (const auto& out : outputs) rt::imageFormatFor(out);  // a bad -o fails before any work

  std::optional<tbb::global_control> threadLimit;
  if (command.threads) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, size_t(*command.threads));

  rt::RenderStats stats;
  stats.atCommand = rt::secondsSinceProcessStart();
  auto start = Clock::now();
  std::vector<std::string> warnings;
  const bool gltf = rt::isGltfPath(command.scene);
  if (!gltf && (command.gltfScene || !command.gltfCamera.empty()))
    throw rt::InputError("--scene and --camera apply to .gltf and .glb files only");
  rt::Scene scene = gltf ? rt::loadGltf(command.scene, warnings,
                                        {.scene = command.gltfScene,
                                         .camera = command.gltfCamera.empty() ? std::nullopt
                                                                              : std::optional(command.gltfCamera),
                                         .files = command.files})
                         : rt::loadScene(command.scene, warnings, command.files);
  // Identical warnings (one per mesh, for a file of many copies) print once, in first-seen order,
  // with their count.
  {
    std::map<std::string, size_t> counts;
    std::vector<const std::string*> order;
    for (const auto& w : warnings)
      if (counts[w]++ == 0) order.push_back(&w);
    for (const std::string* w : order) {
      const size_t n = counts[*w];
      if (n > 1) std::fprintf(stderr, "rt: warning: %s (%zu times)\n", w->c_str(), n);
      else std::fprintf(stderr, "rt: warning: %s\n", w->c_str());
    }
  }
  stats.loadSeconds = secondsSince(start);
  stats.atLoaded = rt::secondsSinceProcessStart();
  if (command.width) scene.render.width = *command.width;
  if (command.height) scene.render.height = *command.height;
  if (command.maxDepth) scene.render.maxDepth = *command.maxDepth;
  if (command.minWeight) scene.render.minWeight = *command.minWeight;
  if (command.aa) scene.render.aa = *command.aa;
  if (command.spp) scene.render.spp = *command.spp;
  if (command.aaThreshold) scene.render.aaThreshold = *command.aaThreshold;
  if (command.aaDepth) scene.render.aaDepth = *command.aaDepth;
  if (command.exposure != 0.0f) rt::applyExposure(scene, command.exposure);
  const int width = scene.render.width, height = scene.render.height;

  rt::RenderOptions options;
  options.progress = !command.quiet && isatty(STDERR_FILENO);
  options.integrator.offset = command.rayOffset;
  options.integrator.epsilon = command.rayEpsilon;
  options.integrator.eyeLight = command.eyeLight;
  if (command.aovGiven && command.aovs.empty()) throw rt::InputError("--aov: no channel named");
  if (!command.aovs.empty()) {
    options.aovs = aovSelection(command.aovs);
    bool anyExr = false;
    for (const auto& out : outputs) anyExr |= rt::imageFormatFor(out) == rt::ImageFormat::Exr;
    if (!anyExr) std::fprintf(stderr, "rt: warning: --aov channels are written only to .exr outputs\n");
  }
  if (!command.crop.empty()) {
    const auto c = integerList(command.crop, 4, "--crop", "x0,y0,x1,y1");
    if (!(0 <= c[0] && c[0] < c[2] && c[2] <= width && 0 <= c[1] && c[1] < c[3] && c[3] <= height))
      throw rt::InputError("--crop: the window " + command.crop + " must satisfy 0 <= x0 < x1 <= " +
                           std::to_string(width) + " and 0 <= y0 < y1 <= " + std::to_string(height));
    options.crop = rt::PixelWindow{c[0], c[1], c[2], c[3]};
  }
  std::optional<std::pair<int, int>> pixel;
  if (!command.pixel.empty()) {
    const auto p = integerList(command.pixel, 2, "--pixel", "x,y");
    if (!(0 <= p[0] && p[0] < width && 0 <= p[1] && p[1] < height))
      throw rt::InputError("--pixel: (" + command.pixel + ") is outside the " + std::to_string(width) + "x" +
                           std::to_string(height) + " image");
    pixel = {p[0], p[1]};
    if (!command.outputs.empty() || !command.crop.empty() || !command.compare.empty() || !command.aovs.empty())
      throw rt::InputError("--pixel prints one pixel's ray tree and writes no image: it takes no -o, --crop, "
                           "--compare or --aov");
  }
  std::optional<rt::Framebuffer> reference;
  if (!command.compare.empty()) {
    reference = rt::readExr(command.compare);
    if (reference->width != width || reference->height != height)
      throw rt::InputError(command.compare + ": the reference is " + std::to_string(reference->width) + "x" +
                           std::to_string(reference->height) + ", the render " + std::to_string(width) + "x" +
                           std::to_string(height));
  }
  if (outputs.empty()) outputs.push_back(std::filesystem::path("out") / (scene.name + ".png"));

  std::unique_ptr<rt::Intersector> backend;
  const rt::NaiveIntersector* naive = nullptr;
  const rt::EmbreeIntersector* embree = nullptr;
  start = Clock::now();
  if (command.backend == "naive") {
    rt::NaiveOptions naiveOptions;
    naiveOptions.triangleTest = *rt::triangleTestFromName(command.triangleTest);  // validated by the parser
    naiveOptions.precision = command.precision;
    naiveOptions.sphereForm = command.sphereForm;
    naiveOptions.cylinderForm = command.cylinderForm;
    auto n = std::make_unique<rt::NaiveIntersector>(scene, naiveOptions);
    naive = n.get();
    backend = std::move(n);
  } else {
    rt::EmbreeOptions embreeOptions;
    embreeOptions.quality = command.embreeQuality;
    embreeOptions.robust = command.embreeRobust;
    embreeOptions.packets = command.packets;
    embreeOptions.threads = command.threads.value_or(0);
    embreeOptions.sphereForm = command.sphereForm;
    embreeOptions.cylinderForm = command.cylinderForm;
    auto e = std::make_unique<rt::EmbreeIntersector>(scene, embreeOptions);
    embree = e.get();
    backend = std::move(e);
  }
  const rt::Intersector& intersector = *backend;
  stats.buildSeconds = secondsSince(start);
  stats.atBuilt = rt::secondsSinceProcessStart();

  if (pixel) {
    rt::Color value;
    const auto rays = rt::tracePixel(scene, intersector, pixel->first, pixel->second, value, options.integrator);
    rt::printRayTree(stdout, scene, pixel->first, pixel->second, rays, value);
    return 0;
  }

  const rt::RenderResult result = rt::render(scene, intersector, options);

  rt::ImageWriteOptions writeOptions;
  writeOptions.exrHalf = command.exrHalf;
  if (options.aovs.any()) writeOptions.aovs = &result.aovs;
  for (const auto& out : outputs) rt::writeImage(out, result.image, writeOptions);
  stats.atWritten = rt::secondsSinceProcessStart();
  stats.atFirstTile = result.firstTileSinceStart;
  stats.firstTileUnix = result.firstTileUnix;

  stats.width = scene.render.width;
  stats.height = scene.render.height;
  stats.rays = result.rays;
  stats.renderSeconds = result.seconds;
  stats.spheres = scene.spheres.size();
  stats.cylinders = scene.cylinders.size();
  stats.boxes = scene.boxes.size();
  stats.planes = scene.planes.size();
  stats.meshes = scene.meshes.size();
  stats.triangles = scene.triangleCount();
  stats.instances = scene.instances.size();
  stats.storedTriangles = scene.storedTriangleCount();
  if (embree) stats.accelerationBytes = embree->memoryBytes();
  if (rusage usage{}; getrusage(RUSAGE_SELF, &usage) == 0) stats.peakRssBytes = uint64_t(usage.ru_maxrss) * 1024;
  stats.lights = scene.lights.size();
  if (naive) stats.primitiveTests = naive->primitiveTests();
  stats.backend = naive ? "naive" : "embree";
  std::printf("%s\n", stats.line().c_str());
  if (!command.statsFile.empty()) {
    std::ofstream file(command.statsFile, std::ios::binary | std::ios::trunc);
    file << stats.json();
    if (!file) throw std::runtime_error("cannot write " + command.statsFile);
  }
  if (reference) {
    const rt::ImageComparison c = rt::compareImages(result.image, *reference, command.tolerance);
    std::printf("%s\n", rt::describe(c, command.compare, command.tolerance).c_str());
    if (c.pixelsOver > 0) return kOverTolerance;
  }
  return 0;
}

}  // namespace rt
