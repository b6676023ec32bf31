// rt: the command line. Exit status 0 on success, 2 on bad input, 1 on any other failure.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include "embree_intersector.h"
#include "image_output.h"
#include "input_error.h"
#include "render_stats.h"
#include "renderer.h"
#include "scene_loader.h"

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
};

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
  rt::Scene scene = rt::loadScene(command.scene, warnings);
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
  if (outputs.empty()) outputs.push_back(std::filesystem::path("out") / (scene.name + ".png"));

  start = Clock::now();
  const rt::EmbreeIntersector intersector(scene);
  stats.buildSeconds = secondsSince(start);

  rt::RenderOptions options;
  options.progress = !command.quiet && isatty(STDERR_FILENO);
  const rt::RenderResult result = rt::render(scene, intersector, options);

  rt::ImageWriteOptions writeOptions;
  writeOptions.exrHalf = command.exrHalf;
  for (const auto& out : outputs) rt::writeImage(out, result.image, writeOptions);

  stats.width = scene.render.width;
  stats.height = scene.render.height;
  stats.rays = result.rays;
  stats.renderSeconds = result.seconds;
  stats.spheres = scene.spheres.size();
  stats.planes = scene.planes.size();
  stats.meshes = scene.meshes.size();
  stats.triangles = scene.triangleCount();
  stats.lights = scene.lights.size();
  std::printf("%s\n", stats.line().c_str());
  if (!command.statsFile.empty()) {
    std::ofstream file(command.statsFile, std::ios::binary | std::ios::trunc);
    file << stats.json();
    if (!file) throw std::runtime_error("cannot write " + command.statsFile);
  }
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
  renderApp->add_flag("--exr-half", command.exrHalf, "Write EXR channels as half floats");
  renderApp->add_option("--stats", command.statsFile, "Write the render's figures to this JSON file");
  renderApp->add_flag("-q,--quiet", command.quiet, "No progress bar");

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

  try {
    return runRender(command);
  } catch (const rt::InputError& e) {
    std::fprintf(stderr, "rt: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt: error: %s\n", e.what());
    return 1;
  }
}
