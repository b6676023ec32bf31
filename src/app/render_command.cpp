// `rt render` as steps: validate, load, apply overrides, make the intersector, render, write,
// report.
#include "render_command.h"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <new>
#include <string>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "distributed_render.h"
#include "image_compare.h"
#include "input_error.h"
#include "memory_budget.h"
#include "output_target.h"
#include "process_clock.h"
#include "ray_tree_report.h"
#include "render_stats.h"
#include "scene_loader.h"
#include "terminal_text.h"
#include "unlit_scene.h"

namespace rt {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kOverTolerance = 3;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Runs one step; running out of memory in it becomes an error naming the step.
template <class Step>
auto during(const char* stage, Step&& step) -> decltype(step()) {
  try {
    return step();
  } catch (const std::bad_alloc&) {
    throw outOfMemoryDuring(stage);
  }
}

// What can be checked before anything is loaded: a bad -o fails before any work.
void validate(const RenderCommand& command) {
  for (const auto& out : command.outputs) imageFormatFor(out);
  if (!isGltfPath(command.scene) && (command.load.scene || command.load.camera))
    throw InputError("--scene and --camera apply to .gltf and .glb files only");
}

// The files a render writes, each checked before any work (OutputTarget::prepare): the images
// (out/<scene>.png when none is named) and the --stats file. No two may be the same file.
struct OutputTargets {
  std::vector<OutputTarget> images;
  std::optional<OutputTarget> stats;
};

OutputTargets prepareOutputs(const RenderCommand& command) {
  OutputTargets targets;
  if (command.pixel) return targets;  // --pixel writes nothing
  if (command.outputs.empty())
    targets.images.push_back(OutputTarget::prepare(
        std::filesystem::path("out") / (command.scene.stem().string() + ".png"),
        {.refuseSymlinkedFolder = true}));
  for (const auto& out : command.outputs) targets.images.push_back(OutputTarget::prepare(out));
  if (!command.statsFile.empty()) targets.stats = OutputTarget::prepare(command.statsFile);
  std::vector<const OutputTarget*> all;
  for (const auto& image : targets.images) all.push_back(&image);
  if (targets.stats) all.push_back(&*targets.stats);
  for (size_t i = 0; i < all.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (all[i]->sameAs(*all[j]))
        throw InputError(all[i]->path().string() + ": the same file as the output " +
                         all[j]->path().string() + "; name each output once");
  return targets;
}

// No output may replace a file the render reads: the scene, its meshes, buffers and images, or
// the --compare reference.
void refuseOutputsOverInputs(const OutputTargets& targets, const Scene& scene,
                             const RenderCommand& command) {
  std::vector<FileIdentity> inputs = scene.inputFiles;
  if (struct stat st{}; !command.compare.empty() && ::stat(command.compare.c_str(), &st) == 0)
    inputs.push_back({uint64_t(st.st_dev), uint64_t(st.st_ino)});
  for (const auto& image : targets.images) image.refuseIfAnyOf(inputs, "the image");
  if (targets.stats) targets.stats->refuseIfAnyOf(inputs, "the --stats file");
}

// The image's largest buffers against the memory the process may still take, before allocating.
void checkMemory(const RenderCommand& command, const Scene& scene, const RenderOptions& options,
                 const OutputTargets& targets) {
  ImageMemoryRequest request{.width = scene.image.width,
                             .height = scene.image.height,
                             .aovs = options.aovs.any(),
                             .reference = !command.compare.empty(),
                             .exrHalf = command.write.exrHalf};
  for (const auto& image : targets.images)
    (imageFormatFor(image.path()) == ImageFormat::Png ? request.png : request.exr) = true;
  checkImageMemory(request);
}

// Identical warnings (one per mesh, for a file of many copies) print once, in first-seen order,
// with their count.
void printWarnings(const std::vector<std::string>& warnings) {
  std::map<std::string, size_t> counts;
  std::vector<const std::string*> order;
  for (const auto& w : warnings)
    if (counts[w]++ == 0) order.push_back(&w);
  for (const std::string* w : order) {
    const size_t n = counts[*w];
    if (n > 1)
      std::fprintf(stderr, "rt: warning: %s (%zu times)\n", printable(*w).c_str(), n);
    else
      std::fprintf(stderr, "rt: warning: %s\n", printable(*w).c_str());
  }
}

Scene load(const RenderCommand& command, RenderStats& stats, bool speaks = true) {
  const auto start = Clock::now();
  std::vector<std::string> warnings;
  Scene scene = isGltfPath(command.scene) ? loadGltf(command.scene, warnings, command.load)
                                          : loadScene(command.scene, warnings, command.load.files);
  // A model file has its headlight; --eye-light needs none.
  if (sceneFileKind(command.scene) == SceneFileKind::Json &&
      command.render.shading == CameraShading::Whitted)
    if (auto warning = unlitSceneWarning(scene, command.scene)) warnings.push_back(*warning);
  if (speaks) printWarnings(warnings);
  stats.loadSeconds = secondsSince(start);
  stats.atLoaded = secondsSinceProcessStart();
  return scene;
}

// The render's options once the image size is known: the crop and the pixel must lie inside it.
RenderOptions renderOptions(const RenderCommand& command, const Scene& scene, bool speaks = true) {
  const int width = scene.image.width, height = scene.image.height;
  RenderOptions options = command.render;
  options.progress = speaks && !command.quiet && isatty(STDERR_FILENO);
  if (options.crop)
    if (const auto problem = cropProblem(*options.crop, width, height))
      throw InputError("--crop: " + *problem);
  if (const auto& p = command.pixel;
      p && !(0 <= p->x && p->x < width && 0 <= p->y && p->y < height))
    throw InputError("--pixel: (" + std::to_string(p->x) + "," + std::to_string(p->y) +
                     ") is outside the " + size(width, height) + " image");
  if (options.aovs.any()) {
    bool anyExr = false;
    for (const auto& out : command.outputs) anyExr |= imageFormatFor(out) == ImageFormat::Exr;
    if (!anyExr && speaks)
      std::fprintf(stderr, "rt: warning: --aov channels are written only to .exr outputs\n");
  }
  return options;
}

std::optional<Framebuffer> readReference(const RenderCommand& command, const Scene& scene) {
  if (command.compare.empty()) return std::nullopt;
  Framebuffer reference = readExr(command.compare);
  if (reference.width != scene.image.width || reference.height != scene.image.height)
    throw InputError(command.compare.string() + ": the reference is " +
                     size(reference.width, reference.height) + ", the render " +
                     size(scene.image.width, scene.image.height));
  return reference;
}

std::unique_ptr<Intersector> build(const RenderCommand& command, const Scene& scene,
                                   RenderStats& stats) {
  const auto start = Clock::now();
  BackendOptions options = command.backend;
  options.embree.threads = command.threads.value_or(0);  // Embree's build threads follow --threads
  auto intersector = makeIntersector(scene, options);
  stats.buildSeconds = secondsSince(start);
  stats.atBuilt = secondsSinceProcessStart();
  return intersector;
}

void write(const RenderCommand& command, const OutputTargets& targets, const RenderResult& result,
           RenderStats& stats) {
  ImageWriteOptions options = command.write;
  // EXR compression follows --threads (this thread alone writes the images)
  options.threads = unsigned(command.threads.value_or(tbb::info::default_concurrency()));
  if (result.aovs.selection.any()) options.aovs = &result.aovs;
  for (const auto& image : targets.images) writeImage(image, result.image, options);
  stats.atWritten = secondsSinceProcessStart();
}

// The stats line (and --stats file), then --compare's line; the exit status.
int report(const RenderCommand& command, const OutputTargets& targets, const Scene& scene,
           const RenderResult& result, const Intersector& intersector,
           const std::optional<Framebuffer>& reference, RenderStats& stats,
           const std::vector<RankFigures>* ranks = nullptr) {
  stats.describe(scene, result);
  stats.describe(intersector.stats());
  if (ranks) {
    stats.ranks = *ranks;
    for (size_t r = 1; r < ranks->size(); ++r) stats.primitiveTests += (*ranks)[r].primitiveTests;
  }
  stats.peakRssBytes = peakResidentBytes();
  std::printf("%s\n", stats.line().c_str());
  if (targets.stats) writeTextFile(*targets.stats, stats.json());
  if (!reference) return 0;
  const ImageComparison c = compareImages(result.image, *reference, command.tolerance);
  std::printf("%s\n", printable(describe(c, command.compare.string(), command.tolerance)).c_str());
  return c.pixelsOver > 0 ? kOverTolerance : 0;
}

}  // namespace

int runRender(const RenderCommand& command) {
  validate(command);
  std::optional<tbb::global_control> threadLimit;
  if (command.threads)
    threadLimit.emplace(tbb::global_control::max_allowed_parallelism, size_t(*command.threads));
  RenderStats stats;
  stats.atCommand = secondsSinceProcessStart();
  const OutputTargets targets = prepareOutputs(command);

  Scene scene = during("loading the scene", [&] { return load(command, stats); });
  refuseOutputsOverInputs(targets, scene, command);
  command.overrides.applyTo(scene);
  const RenderOptions options = renderOptions(command, scene);
  if (!command.pixel) checkMemory(command, scene, options, targets);
  const std::optional<Framebuffer> reference =
      during("reading the --compare reference", [&] { return readReference(command, scene); });
  const std::unique_ptr<Intersector> intersector =
      during("building the acceleration structure", [&] { return build(command, scene, stats); });

  if (command.pixel) {
    Color value;
    const auto rays =
        tracePixel(scene, *intersector, command.pixel->x, command.pixel->y, value, options.shading);
    printRayTree(stdout, scene, command.pixel->x, command.pixel->y, rays, value);
    return 0;
  }
  const RenderResult result =
      during("rendering", [&] { return render(scene, *intersector, options); });
  during("writing the images", [&] { write(command, targets, result, stats); });
  return during("writing the stats", [&] {
    return report(command, targets, scene, result, *intersector, reference, stats);
  });
}

namespace {

// What a rank has ready when its steps before rendering succeeded.
struct Prepared {
  OutputTargets targets;
  Scene scene;
  RenderOptions options;
  std::optional<Framebuffer> reference;
  std::unique_ptr<Intersector> intersector;
};

}  // namespace

int runRender(const RenderCommand& command, Communicator& comm) {
  const bool root = comm.rank() == 0;
  std::optional<tbb::global_control> threadLimit;
  if (command.threads)
    threadLimit.emplace(tbb::global_control::max_allowed_parallelism, size_t(*command.threads));
  RenderStats stats;
  stats.atCommand = secondsSinceProcessStart();
  std::optional<LostRankReport> lostRanks;
  if (root && comm.size() > 1) lostRanks.emplace();
  Prepared p;
  int status = 0;
  std::vector<std::string> messages;
  try {
    validate(command);
    if (root) p.targets = prepareOutputs(command);
    p.scene = during("loading the scene", [&] { return load(command, stats, root); });
    if (root) refuseOutputsOverInputs(p.targets, p.scene, command);
    command.overrides.applyTo(p.scene);
    p.options = renderOptions(command, p.scene, root);
    // rank 0's bar would count only its own tiles
    if (comm.size() > 1) p.options.progress = false;
    if (!command.pixel) checkMemory(command, p.scene, p.options, p.targets);
    if (root)
      p.reference = during("reading the --compare reference",
                           [&] { return readReference(command, p.scene); });
    p.intersector = during("building the acceleration structure",
                           [&] { return build(command, p.scene, stats); });
  } catch (const InputError& e) {
    status = 2;
    messages = e.errors();
  } catch (const std::exception& e) {
    status = 1;
    const std::string what = e.what();
    for (size_t at = 0; at <= what.size();) {
      const size_t end = std::min(what.find('\n', at), what.size());
      messages.push_back("error: " + what.substr(at, end - at));
      at = end + 1;
    }
  }
  // TBB's arena still reports the machine's cores under a global_control limit
  const int threads = command.threads.value_or(tbb::this_task_arena::max_concurrency());
  const Settlement settled = settle(comm, status, messages, threads);
  if (settled.status != 0) return settled.status;

  if (command.pixel) {  // one ray tree: rank 0 traces it alone
    if (!root) return 0;
    Color value;
    const auto rays = tracePixel(p.scene, *p.intersector, command.pixel->x, command.pixel->y, value,
                                 p.options.shading);
    printRayTree(stdout, p.scene, command.pixel->x, command.pixel->y, rays, value);
    return 0;
  }
  const int width = p.scene.image.width, height = p.scene.image.height;
  const PixelWindow window = p.options.crop.value_or(PixelWindow{0, 0, width, height});
  std::optional<CoordinatorFeed> coordinator;
  std::optional<WorkerFeed> worker;
  if (root)
    p.options.feed = &coordinator.emplace(comm, width, height, window,
                                          command.coordinatorOnly && comm.size() > 1 ? 0 : threads,
                                          settled.workerThreads);
  else
    p.options.feed = &worker.emplace(comm, width, height, window,
                                     [&p] { return p.intersector->stats().primitiveTests; });
  if (lostRanks) lostRanks->watch(settled.workerPids);
  const RenderResult result =
      during("rendering", [&] { return render(p.scene, *p.intersector, p.options); });
  lostRanks.reset();  // the image writer's signal handling from here
  if (!root) return 0;
  during("writing the images", [&] { write(command, p.targets, result, stats); });
  return during("writing the stats", [&] {
    return report(command, p.targets, p.scene, result, *p.intersector, p.reference, stats,
                  &coordinator->figures());
  });
}

}  // namespace rt
