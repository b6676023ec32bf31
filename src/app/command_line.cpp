#include "command_line.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "distributed_render.h"
#include "input_error.h"
#include "mpi_communicator.h"
#include "run_command_line.h"
#include "terminal_text.h"

namespace rt {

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

inline constexpr EnumName<bool> kOnOffNames[] = {{"on", true}, {"off", false}};

// What --help says of an enumerated option's default: the value its struct starts with, or for an
// override of the scene's setting, that.
template <class Names, class Enum>
std::string defaultOf(const Names& names, const Enum& value) {
  return "default " + std::string(nameOf(names, value));
}
template <class Names, class Enum>
std::string defaultOf(const Names&, const std::optional<Enum>&) {
  return "default: the scene's";
}

// An enumerated option spelled by its enum's name table: --help shows the names (a|b|c) and the
// default, and a value outside them is a parse error naming them.
template <class Target, class Names>
CLI::Option* addEnum(CLI::App& app, const std::string& flags, Target& target, const Names& names,
                     const std::string& help) {
  const CLI::Validator byName(
      [&names](std::string& text) {
        const auto value = enumFromName(names, text);
        if (!value) return "must be " + joinNames(names, ", ", " or ") + ", got " + text;
        text = std::to_string(static_cast<long long>(*value));  // what CLI11 converts to the enum
        return std::string();
      },
      "");
  return app.add_option(flags, target, help + " (" + defaultOf(names, target) + ")")
      ->transform(byName)
      ->option_text(joinNames(names));
}

// "a,b,c" as `count` integers; InputError naming the option otherwise.
std::vector<int> integerList(const std::string& text, size_t count, const char* option,
                             const char* form) {
  std::vector<int> values;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    char* stop = nullptr;
    errno = 0;
    const long v = std::strtol(item.c_str(), &stop, 10);
    const bool plain =
        !item.empty() && (std::isdigit(static_cast<unsigned char>(item[0])) || item[0] == '-');
    if (!plain || *stop != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX)
      throw InputError(std::string(option) + ": expected " + form + ", got \"" + text + "\"");
    values.push_back(int(v));
    at = end + 1;
  }
  if (values.size() != count)
    throw InputError(std::string(option) + ": expected " + form + ", got \"" + text + "\"");
  return values;
}

AovSelection aovSelection(const std::string& text) {
  if (text.empty()) throw InputError("--aov: no channel named");
  AovSelection s;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string name = text.substr(at, end - at);
    if (!addAovChannel(s, name))
      throw InputError("--aov: unknown channel \"" + name + "\" (expected any of " +
                       kAovChannelList + ")");
    at = end + 1;
  }
  return s;
}

}  // namespace

CommandLine::CommandLine() : app_("rt: a Whitted ray tracer on Embree", "rt") {
  app_.set_version_flag("--version", std::string("rt ") + RT_VERSION);
  app_.require_subcommand(1);
  renderApp_ = app_.add_subcommand("render", "Render a scene file to images");
  addRenderOptions();
  addFileAccessOptions();
  addBackendOptions();

  stabilityApp_ =
      app_.add_subcommand("stability", "Run the numerical stability suite: stability.csv");
  stabilityApp_->add_flag("--quick", stability_.quick,
                          "Fewer trials (for ctest); the rates stay meaningful");
  stabilityApp_
      ->add_option("--out", stability_.out,
                   "Directory for stability.csv (default: the current directory)")
      ->option_text("DIR");
  stabilityApp_->add_option("--case", stability_.cases, "Only these cases, comma-separated")
      ->option_text("S1,S5,...");
}

void CommandLine::addRenderOptions() {
  CLI::App& app = *renderApp_;
  RenderCommand& c = render_;
  SceneOverrides& o = c.overrides;
  app.add_option("SCENE", c.scene,
                 "The file to render: a JSON scene (.json, or no extension), a glTF 2.0 model "
                 "(.gltf, .glb) or an OBJ mesh (.obj)")
      ->required();
  imageOptions_.push_back(
      app.add_option(
             "-o,--output", c.outputs,
             "Output image, .png or .exr by extension; repeatable (default out/<scene>.png)")
          ->option_text("FILE"));
  app.add_option("--width", o.width, "Image width in pixels, 1-32768 (overrides image.width)")
      ->check(CLI::Range(1, 32768))
      ->option_text("W");
  app.add_option("--height", o.height, "Image height in pixels, 1-32768 (overrides image.height)")
      ->check(CLI::Range(1, 32768))
      ->option_text("H");
  app.add_option(
         "--max-depth", o.maxDepth,
         "Deepest secondary ray, 0-" + std::to_string(kMaxDepth) + " (overrides render.max_depth)")
      ->check(CLI::Range(0, kMaxDepth))
      ->option_text("D");
  app.add_option("--min-weight", o.minWeight,
                 "Cut a ray whose path weight is below this in every channel, >= 0 (overrides "
                 "render.min_weight)")
      ->check(kFiniteNonNegative)
      ->option_text("W");
  app.add_option("--ray-budget", o.rayBudget,
                 "Rays one camera ray may cost in all, 1-" + std::to_string(kMaxRayBudget) +
                     " (overrides render.ray_budget)")
      ->check(CLI::Range(1, kMaxRayBudget))
      ->option_text("N");
  addEnum(app, "--aa", o.aa, kAntialiasingNames, "Antialiasing, overriding image.aa");
  addEnum(app, "--texture-filter", o.textureFilter, kTextureFilteringNames,
          "Texture and checker filtering, overriding render.texture_filter");
  app.add_option(
         "--spp", o.spp,
         "Stratified samples per pixel, 1-" + std::to_string(kMaxSpp) + " (overrides image.spp)")
      ->check(CLI::Range(1, kMaxSpp))
      ->option_text("N");
  app.add_option("--aa-threshold", o.aaThreshold,
                 "Adaptive: split where corners differ by more than this, >= 0 (overrides "
                 "image.aa_threshold)")
      ->check(kFiniteNonNegative)
      ->option_text("T");
  app.add_option("--aa-depth", o.aaDepth,
                 "Adaptive: deepest split, 0-" + std::to_string(kMaxAaDepth) +
                     " (overrides image.aa_depth)")
      ->check(CLI::Range(0, kMaxAaDepth))
      ->option_text("D");
  app.add_option("--threads", c.threads,
                 "Threads for rendering and the BVH build, 1-4096 (default: all cores)")
      ->check(CLI::Range(1, 4096))
      ->option_text("N");
  app.add_option("--scene", c.load.scene,
                 "glTF: the scene to render, by index (default: the file's)")
      ->check(CLI::NonNegativeNumber)
      ->option_text("INDEX");
  app.add_option("--camera", c.load.camera,
                 "glTF: the camera to use, by name or index (default: the first)")
      ->option_text("NAME|INDEX");
  app.add_option("--exposure", o.exposure,
                 "Scale every light, emission, ambient and background by 2^EV, -64 to 64 (default "
                 "0: as the scene says)")
      ->check(CLI::Range(-64.0f, 64.0f))
      ->option_text("EV");
  imageOptions_.push_back(
      app.add_option_function<std::string>(
             "--aov", [&c](const std::string& text) { c.render.aovs = aovSelection(text); },
             "First-hit channels added to EXR outputs: any of z,n,albedo,id, comma-separated")
          ->option_text("LIST"));
  imageOptions_.push_back(app.add_option_function<std::string>(
                                 "--crop",
                                 [&c](const std::string& text) {
                                   const auto v = integerList(text, 4, "--crop", "x0,y0,x1,y1");
                                   c.render.crop = PixelWindow{v[0], v[1], v[2], v[3]};
                                 },
                                 "Render only pixels x0..x1-1, y0..y1-1 (the rest black)")
                              ->option_text("x0,y0,x1,y1"));
  pixelOption_ = app.add_option_function<std::string>(
                        "--pixel",
                        [&c](const std::string& text) {
                          const auto v = integerList(text, 2, "--pixel", "x,y");
                          c.pixel = PixelPosition{v[0], v[1]};
                        },
                        "Trace pixel x,y's centre ray and print its ray tree; no image")
                     ->option_text("x,y");
  imageOptions_.push_back(
      app.add_option("--compare", c.compare,
                     "After rendering, compare with this EXR: print RMSE, max difference and "
                     "pixels over --tolerance; exit 3 if any pixel is over")
          ->option_text("FILE.exr"));
  app.add_option("--tolerance", c.tolerance,
                 "Largest allowed per-channel difference for --compare, >= 0")
      ->check(kFiniteNonNegative)
      ->option_text("T");
  addEnum(app, "--ray-offset", o.rayOffset, kRayOffsetNames,
          "How spawned rays leave their surface");
  app.add_option("--ray-epsilon", o.rayEpsilon, "The distance for --ray-offset epsilon, >= 0")
      ->check(kFiniteNonNegative)
      ->option_text("E");
  app.add_flag_callback(
      "--eye-light", [&c] { c.render.shading = CameraShading::EyeLight; },
      "Camera rays only, shaded k_d·|N·D| as by a light at the eye: no shadow or secondary rays");
  app.add_flag("--exr-half", c.write.exrHalf, "Write EXR channels as half floats");
  app.add_option("--stats", c.statsFile, "Write the render's figures to this JSON file")
      ->option_text("FILE");
  app.add_flag("-q,--quiet", c.quiet, "No progress bar");
  app.add_flag("--coordinator-only", c.coordinatorOnly,
               "Under mpirun: rank 0 only hands out and gathers tiles, rendering none (with no "
               "other rank it renders them all)");
}

void CommandLine::addFileAccessOptions() {
  CLI::App& app = *renderApp_;
  FileAccess& files = render_.load.files;
  app.add_flag("--allow-outside-paths", files.allowOutsidePaths,
               "Let the scene read files outside its folder (mesh files, glTF buffers and images)");
  const std::string texelsHelp =
      "Texels all of the scene's images may decode to together, "
      "checked from their headers (default " +
      std::to_string(kDefaultMaxTexels) + ", 4 GiB of texels)";
  app.add_option("--max-texels", files.maxTexels, texelsHelp)
      ->check(CLI::PositiveNumber)
      ->option_text("N");
}

void CommandLine::addBackendOptions() {
  CLI::App& app = *renderApp_;
  BackendOptions& b = render_.backend;
  addEnum(app, "--backend", b.backend, kBackendNames,
          "Geometry backend: Embree's BVH, or naive (every ray against every primitive)");
  addEnum(app, "--sphere-test", b.forms.sphere, kQuadraticFormNames,
          "Sphere quadratic: cancellation-free (stable) or textbook (naive), in every backend");
  addEnum(app, "--cylinder-test", b.forms.cylinder, kQuadraticFormNames,
          "Cylinder side quadratic, in every backend");
  const auto naiveOnly = [&](CLI::Option* option) {
    backendOptions_.push_back({option, Backend::Naive});
  };
  const auto embreeOnly = [&](CLI::Option* option) {
    backendOptions_.push_back({option, Backend::Embree});
  };
  naiveOnly(addEnum(app, "--tri-test", b.naive.triangleTest, kTriangleTestNames,
                    "Naive backend's ray/triangle test"));
  naiveOnly(addEnum(app, "--precision", b.naive.precision, kPrecisionNames,
                    "Naive backend's arithmetic"));
  embreeOnly(addEnum(app, "--embree-quality", b.embree.quality, kBuildQualityNames,
                     "Embree BVH build quality (high is applied only with --embree-fast)"));
  CLI::Option* robust =
      app.add_flag("--embree-robust", b.embree.robust,
                   "Embree's robust traversal (RTC_SCENE_FLAG_ROBUST), the default");
  CLI::Option* fast = app.add_flag_callback(
      "--embree-fast", [&b] { b.embree.robust = false; },
      "Embree's fast traversal instead, which can leak through shared mesh edges");
  fast->excludes(robust);
  embreeOnly(robust);
  embreeOnly(fast);
  embreeOnly(addEnum(app, "--packets", b.embree.packets, kOnOffNames,
                     "Embree: trace camera rays and their shadow rays as 16-wide packets (on) or "
                     "one by one (off)"));
}

void CommandLine::checkCombinations() const {
  const Backend chosen = render_.backend.backend;
  for (const BackendOption& b : backendOptions_)
    if (b.option->count() > 0 && b.backend != chosen)
      throw InputError(b.option->get_name() + " applies to --backend " +
                       std::string(nameOf(kBackendNames, b.backend)) + ", not to --backend " +
                       std::string(nameOf(kBackendNames, chosen)));
  if (pixelOption_->count() > 0)
    for (const CLI::Option* option : imageOptions_)
      if (option->count() > 0)
        throw InputError(
            "--pixel prints one pixel's ray tree and writes no image: it takes no -o, --crop, "
            "--compare or --aov");
}

std::optional<int> CommandLine::parse(int argc, char** argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    for (const std::string& line : printableLines(e.what()))
      std::fprintf(stderr, "rt: %s\n", line.c_str());
    std::fprintf(stderr, "Run 'rt --help' for usage.\n");
    return kBadInput;  // CLI11's own codes are ≥ 100
  }
  if (renderApp_->parsed()) checkCombinations();
  return std::nullopt;
}

namespace {

// While one lives (on a worker of a distributed render), stdout and stderr go to /dev/null: every
// rank parses the same command line, and rank 0 alone prints what it says.
class SilencedOutput {
 public:
  explicit SilencedOutput(bool silence) {
    if (!silence) return;
    std::fflush(stdout);
    std::fflush(stderr);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null < 0) return;
    for (int fd : {STDOUT_FILENO, STDERR_FILENO}) {
      saved_[fd] = ::dup(fd);
      ::dup2(null, fd);
    }
    ::close(null);
  }
  ~SilencedOutput() {
    std::fflush(stdout);
    std::fflush(stderr);
    for (int fd : {STDOUT_FILENO, STDERR_FILENO})
      if (saved_[fd] >= 0) {
        ::dup2(saved_[fd], fd);
        ::close(saved_[fd]);
      }
  }
  SilencedOutput(const SilencedOutput&) = delete;
  SilencedOutput& operator=(const SilencedOutput&) = delete;

 private:
  int saved_[3] = {-1, -1, -1};
};

// rt started by mpirun: the command line parsed by every rank, any failure before rendering
// settled among them (one message, rank 0's or the failed worker's), then the shared render.
int runDistributed(Communicator& comm, int argc, char** argv) {
  try {
    CommandLine commandLine;
    std::optional<int> status;
    std::vector<std::string> messages;
    std::optional<RenderCommand> command;
    try {
      const SilencedOutput silenced(comm.rank() != 0);
      status = commandLine.parse(argc, argv);
      if (!status && commandLine.stabilityChosen()) {
        status = kBadInput;
        messages = {"rt stability runs in one process: start it without mpirun"};
      }
      if (!status) command = commandLine.render();
    } catch (const InputError& e) {
      status = kBadInput;
      messages = e.errors();
    }
    if (status) return settle(comm, *status, messages, 1).status;
    return runRender(*command, comm);
  } catch (const std::exception& e) {
    // After the settlement: this rank cannot finish its part, so the job ends.
    for (const std::string& line : printableLines(e.what()))
      std::fprintf(stderr, "rt: rank %d: error: %s\n", comm.rank(), line.c_str());
    std::fflush(stderr);
    comm.abort(1);
    return 1;  // abort ends the job; a communicator whose abort returns still fails the run
  }
}

}  // namespace

int runCommandLine(int argc, char** argv) {
  std::unique_ptr<Communicator> comm;
  try {
    comm = openMpiCommunicator();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt: error: %s\n", printable(e.what()).c_str());
    return 1;
  }
  if (comm) return runDistributed(*comm, argc, argv);
  try {
    CommandLine commandLine;
    if (const auto status = commandLine.parse(argc, argv)) return *status;
    if (commandLine.stabilityChosen()) return runStability(commandLine.stability());
    return runRender(commandLine.render());
  } catch (const InputError& e) {
    for (const std::string& error : e.errors())
      std::fprintf(stderr, "rt: %s\n", printable(error).c_str());
    return kBadInput;
  } catch (const std::exception& e) {
    for (const std::string& line : printableLines(e.what()))
      std::fprintf(stderr, "rt: error: %s\n", line.c_str());
    return 1;
  }
}

}  // namespace rt
