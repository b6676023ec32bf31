// rt: the command line. Exit status 0 on success, 2 on bad input, 1 on any other failure.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "input_error.h"
#include "render_command.h"
#include "stability_report.h"

namespace {

constexpr int kBadInput = 2;

const CLI::Validator kFiniteNonNegative(
    [](std::string& text) {
      double v = 0;
      if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || v < 0 || v > 3.4e38)
        return std::string("must be a finite number >= 0, got ") + text;
      return std::string();
    },
    "FINITE >= 0");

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

  rt::RenderCommand command;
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
  renderApp->add_option("--exposure", command.exposure,
                        "Scale every light, emission, ambient and background by 2^EV (default 0: as the scene says)")
      ->check(CLI::Range(-64.0f, 64.0f));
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
  renderApp->add_option("--packets", command.packets,
                        "Embree: trace camera rays and their shadow rays as 16-wide packets (on, the default) or one by one (off)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"on", true}, {"off", false}}));
  renderApp->add_flag("--eye-light", command.eyeLight,
                      "Camera rays only, shaded k_d·|N·D| as by a light at the eye: no shadow or secondary rays");
  renderApp->add_flag("--exr-half", command.exrHalf, "Write EXR channels as half floats");
  renderApp->add_option("--stats", command.statsFile, "Write the render's figures to this JSON file");
  renderApp->add_flag("-q,--quiet", command.quiet, "No progress bar");
  renderApp->add_flag("--allow-outside-paths", command.files.allowOutsidePaths,
                      "Let the scene read files outside its folder (mesh files, glTF buffers and images)");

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
    return rt::runRender(command);
  } catch (const rt::InputError& e) {
    std::fprintf(stderr, "rt: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt: error: %s\n", e.what());
    return 1;
  }
}
