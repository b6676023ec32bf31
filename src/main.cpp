// rt: the command line. Exit status 0 on success, 2 on bad input, 1 on any other failure.
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include "embree_intersector.h"
#include "gltf_loader.h"
#include "naive_intersector.h"
#include "image_compare.h"
#include "image_output.h"
#include "input_error.h"
#include "render_stats.h"
#include "ray_tree_report.h"
#include "renderer.h"
#include "scene_loader.h"
#include "stability/stability_report.h"

namespace {

constexpr int kBadInput = 2;
using Clock = std::chrono::steady_clock;

struct RenderCommand {
  std::string scene;
  std::vector<std::string> outputs;
  std::optional<int> width, height, maxDepth, threads;
  std::optional<float> minWeight, aaThreshold;
  std::optional<int> spp, aaDepth;
  std::optional<rt::Antialiasing> aa;
  bool exrHalf = false;
  bool quiet = false;
  std::string statsFile;
  std::string aovs, crop, pixel, compare;
  double tolerance = 0.0;
  std::string backend = "embree";
  std::string triangleTest = "watertight";
  rt::Precision precision = rt::Precision::Float;
  rt::BuildQuality embreeQuality = rt::BuildQuality::Medium;
  bool embreeRobust = false;
  rt::QuadraticForm sphereForm = rt::QuadraticForm::Stable, cylinderForm = rt::QuadraticForm::Stable;
  bool aovGiven = false;
  std::optional<int> gltfScene;
  std::string gltfCamera;
  rt::RayOffset rayOffset = rt::RayOffset::ErrorBound;
  float rayEpsilon = 1e-4f;
};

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
const CLI::Validator kFiniteNonNegative(
    [](std::string& text) {
      double v = 0;
      if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || v < 0 || v > 3.4e38)
        return std::string("must be a finite number >= 0, got ") + text;
      return std::string();
    },
    "FINITE >= 0");

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

int runRender(const RenderCommand& command) {
  std::vector<std::filesystem::path> outputs(command.outputs.begin(), command.outputs.end());
  for (const auto& out : outputs) rt::imageFormatFor(out);  // a bad -o fails before any work

  std::optional<tbb::global_control> threadLimit;
  if (command.threads) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, size_t(*command.threads));

  rt::RenderStats stats;
  auto start = Clock::now();
  std::vector<std::string> warnings;
  const bool gltf = rt::isGltfPath(command.scene);
  if (!gltf && (command.gltfScene || !command.gltfCamera.empty()))
    throw rt::InputError("--scene and --camera apply to .gltf and .glb files only");
  rt::Scene scene = gltf ? rt::loadGltf(command.scene, warnings, command.gltfScene,
                                        command.gltfCamera.empty() ? std::nullopt
                                                                   : std::optional<std::string>(command.gltfCamera))
                         : rt::loadScene(command.scene, warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "rt: warning: %s\n", w.c_str());
  stats.loadSeconds = secondsSince(start);
  if (command.width) scene.render.width = *command.width;
  if (command.height) scene.render.height = *command.height;
  if (command.maxDepth) scene.render.maxDepth = *command.maxDepth;
  if (command.minWeight) scene.render.minWeight = *command.minWeight;
  if (command.aa) scene.render.aa = *command.aa;
  if (command.spp) scene.render.spp = *command.spp;
  if (command.aaThreshold) scene.render.aaThreshold = *command.aaThreshold;
  if (command.aaDepth) scene.render.aaDepth = *command.aaDepth;
  const int width = scene.render.width, height = scene.render.height;

  rt::RenderOptions options;
  options.progress = !command.quiet && isatty(STDERR_FILENO);
  options.integrator.offset = command.rayOffset;
  options.integrator.epsilon = command.rayEpsilon;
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
    embreeOptions.sphereForm = command.sphereForm;
    embreeOptions.cylinderForm = command.cylinderForm;
    backend = std::make_unique<rt::EmbreeIntersector>(scene, embreeOptions);
  }
  const rt::Intersector& intersector = *backend;
  stats.buildSeconds = secondsSince(start);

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

struct StabilityCommand {
  bool quick = false;
  std::string out = "bench/results";
  std::string cases;
};

int runStability(const StabilityCommand& command) {
  rt::stability::Options options;
  options.quick = command.quick;
  std::vector<std::string> only;
  for (size_t at = 0; !command.cases.empty() && at <= command.cases.size();) {
    const size_t end = std::min(command.cases.find(',', at), command.cases.size());
    only.push_back(command.cases.substr(at, end - at));
    at = end + 1;
  }
  const auto results = rt::stability::runSuite(options, only);
  const std::filesystem::path csv = std::filesystem::path(command.out) / "stability.csv";
  rt::stability::writeCsv(csv, results);
  std::printf("%swrote %s (%zu rows)\n", rt::stability::summary(results).c_str(), csv.c_str(), results.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rt: a Whitted ray tracer on Embree", "rt"};
  app.set_version_flag("--version", std::string("rt ") + RT_VERSION);
  app.require_subcommand(1);

  RenderCommand command;
  CLI::App* renderApp = app.add_subcommand("render", "Render a scene file to images");
  renderApp->add_option("scene", command.scene, "Scene file (.json)")->required();
  renderApp->add_option("-o,--output", command.outputs,
                        "Output image, .png or .exr by extension; repeatable (default out/<scene>.png)");
  renderApp->add_option("--width", command.width, "Image width in pixels (overrides image.width)")
      ->check(CLI::Range(1, 32768));
  renderApp->add_option("--height", command.height, "Image height in pixels (overrides image.height)")
      ->check(CLI::Range(1, 32768));
  renderApp->add_option("--max-depth", command.maxDepth, "Deepest secondary ray (overrides render.max_depth)")
      ->check(CLI::Range(0, rt::kMaxDepth));
  renderApp->add_option("--min-weight", command.minWeight,
                        "Cut a ray whose path weight is below this in every channel (overrides render.min_weight)")
      ->check(kFiniteNonNegative);
  const std::map<std::string, rt::Antialiasing> aaNames{{"stratified", rt::Antialiasing::Stratified},
                                                        {"adaptive", rt::Antialiasing::Adaptive}};
  renderApp->add_option("--aa", command.aa, "Antialiasing: stratified or adaptive (overrides image.aa)")
      ->transform(CLI::CheckedTransformer(aaNames, CLI::ignore_case));
  renderApp->add_option("--spp", command.spp, "Stratified samples per pixel (overrides image.spp)")
      ->check(CLI::Range(1, rt::kMaxSpp));
  renderApp->add_option("--aa-threshold", command.aaThreshold,
                        "Adaptive: split where corners differ by more than this (overrides image.aa_threshold)")
      ->check(kFiniteNonNegative);
  renderApp->add_option("--aa-depth", command.aaDepth, "Adaptive: deepest split (overrides image.aa_depth)")
      ->check(CLI::Range(0, rt::kMaxAaDepth));
  renderApp->add_option("--threads", command.threads, "Threads for rendering and the BVH build (default: all cores)")
      ->check(CLI::Range(1, 4096));
  renderApp->add_option("--scene", command.gltfScene, "glTF: the scene to render, by index (default: the file's)")
      ->check(CLI::NonNegativeNumber);
  renderApp->add_option("--camera", command.gltfCamera, "glTF: the camera to use, by name or index (default: the first)");
  CLI::Option* aovOption = renderApp->add_option(
      "--aov", command.aovs, "First-hit channels added to EXR outputs: any of z,n,albedo,id, comma-separated");
  renderApp->add_option("--crop", command.crop, "Render only pixels x0..x1-1, y0..y1-1 (the rest black): x0,y0,x1,y1");
  renderApp->add_option("--pixel", command.pixel, "Trace pixel x,y's centre ray and print its ray tree; no image");
  renderApp->add_option("--compare", command.compare,
                        "After rendering, compare with this EXR: print RMSE, max difference and pixels over "
                        "--tolerance; exit 3 if any pixel is over");
  renderApp->add_option("--tolerance", command.tolerance, "Largest allowed per-channel difference for --compare")
      ->check(kFiniteNonNegative);
  renderApp->add_option("--backend", command.backend, "Geometry backend: embree, or naive (every ray against every primitive)")
      ->check(CLI::IsMember({"embree", "naive"}));
  std::vector<std::string> triangleTests;
  for (auto t : {rt::TriangleTest::InsideOutside, rt::TriangleTest::Barycentric, rt::TriangleTest::Projection,
                 rt::TriangleTest::MollerTrumbore, rt::TriangleTest::MollerTrumboreEps, rt::TriangleTest::Watertight})
    triangleTests.push_back(rt::triangleTestName(t));
  renderApp->add_option("--tri-test", command.triangleTest, "Naive backend's ray/triangle test")
      ->check(CLI::IsMember(triangleTests));
  const std::map<std::string, rt::Precision> precisions{{"float", rt::Precision::Float}, {"double", rt::Precision::Double}};
  renderApp->add_option("--precision", command.precision, "Naive backend's arithmetic: float or double")
      ->transform(CLI::CheckedTransformer(precisions));
  const std::map<std::string, rt::BuildQuality> qualities{
      {"low", rt::BuildQuality::Low}, {"medium", rt::BuildQuality::Medium}, {"high", rt::BuildQuality::High}};
  renderApp->add_option("--embree-quality", command.embreeQuality,
                        "Embree BVH build quality: low, medium or high (high is not applied with --embree-robust)")
      ->transform(CLI::CheckedTransformer(qualities));
  const std::map<std::string, rt::QuadraticForm> forms{{"stable", rt::QuadraticForm::Stable},
                                                       {"naive", rt::QuadraticForm::Naive}};
  renderApp->add_option("--sphere-test", command.sphereForm,
                        "Sphere quadratic: stable (cancellation-free) or naive (textbook), in every backend")
      ->transform(CLI::CheckedTransformer(forms));
  renderApp->add_option("--cylinder-test", command.cylinderForm, "Cylinder side quadratic: stable or naive")
      ->transform(CLI::CheckedTransformer(forms));
  const std::map<std::string, rt::RayOffset> offsets{
      {"error-bound", rt::RayOffset::ErrorBound}, {"epsilon", rt::RayOffset::Epsilon}, {"ulp256", rt::RayOffset::Ulp256}};
  renderApp->add_option("--ray-offset", command.rayOffset,
                        "How spawned rays leave their surface: error-bound (default), epsilon, ulp256")
      ->transform(CLI::CheckedTransformer(offsets));
  renderApp->add_option("--ray-epsilon", command.rayEpsilon, "The distance for --ray-offset epsilon")
      ->check(kFiniteNonNegative);
  renderApp->add_flag("--embree-robust", command.embreeRobust, "Embree's robust traversal (RTC_SCENE_FLAG_ROBUST)");
  renderApp->add_flag("--exr-half", command.exrHalf, "Write EXR channels as half floats");
  renderApp->add_option("--stats", command.statsFile, "Write the render's figures to this JSON file");
  renderApp->add_flag("-q,--quiet", command.quiet, "No progress bar");

  StabilityCommand stability;
  CLI::App* stabilityApp = app.add_subcommand("stability", "Run the numerical stability suite: stability.csv");
  stabilityApp->add_flag("--quick", stability.quick, "Fewer trials (for ctest); the rates stay meaningful");
  stabilityApp->add_option("--out", stability.out, "Directory for stability.csv (default bench/results)");
  stabilityApp->add_option("--case", stability.cases, "Only these cases, comma-separated (e.g. S1,S5)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "rt: %s\nRun 'rt --help' for usage.\n", e.what());
    return kBadInput;  // CLI11's own codes are ≥ 100
  }

  command.aovGiven = aovOption->count() > 0;
  try {
    if (stabilityApp->parsed()) return runStability(stability);
    return runRender(command);
  } catch (const rt::InputError& e) {
    std::fprintf(stderr, "rt: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt: error: %s\n", e.what());
    return 1;
  }
}
