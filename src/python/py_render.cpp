// rt.render and rt.trace_pixel: the keywords read as `rt render`'s options are, the scene's
// settings changed for the render and put back, the BVH built and the image rendered in a TBB
// task_arena of the render's own, off the GIL, with Ctrl-C checked between tiles.
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <thread>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include "input_error.h"
#include "pixel_trace.h"
#include "py_common.h"
#include "py_render.h"
#include "renderer.h"
#include "scene_overrides.h"

namespace rt::py {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct RenderKeywords {
  SceneOverrides scene;
  BackendOptions backend;
  std::optional<int> threads;
  RenderOptions render;
};

AovSelection aovsOf(nb::handle value) {
  AovSelection s;
  std::vector<std::string> names;
  if (PyUnicode_Check(value.ptr())) {
    const std::string text = nb::cast<std::string>(value);
    for (size_t at = 0; at <= text.size();) {
      const size_t end = std::min(text.find(',', at), text.size());
      names.push_back(text.substr(at, end - at));
      at = end + 1;
    }
  } else {
    for (nb::handle item : nb::iter(value)) names.push_back(stringOf(item, "aov"));
  }
  if (names.empty()) throw nb::value_error("aov: no channel named");
  for (const std::string& name : names)
    if (!addAovChannel(s, name))
      throw nb::value_error(
          ("aov: unknown channel '" + name + "' (expected any of " + kAovChannelList + ")")
              .c_str());
  return s;
}

PixelWindow cropOf(nb::handle value) {
  if (PyUnicode_Check(value.ptr()) || !PySequence_Check(value.ptr()) || nb::len(value) != 4)
    throw nb::type_error("crop: expected (x0, y0, x1, y1)");
  int v[4];
  for (int i = 0; i < 4; ++i) v[i] = intIn(value[i], "crop", INT32_MIN, INT32_MAX);
  return PixelWindow{v[0], v[1], v[2], v[3]};
}

// The scene keywords and rendering options; what is left in `kwargs` is refused.
void readSceneKeywords(nb::dict& kwargs, RenderKeywords& k) {
  SceneOverrides& s = k.scene;
  nb::dict rest;
  for (auto [key, value] : kwargs) {
    const std::string name = nb::cast<std::string>(key);
    const char* n = name.c_str();
    if (value.is_none()) continue;
    if (name == "width")
      s.width = intIn(value, n, 1, 32768);
    else if (name == "height")
      s.height = intIn(value, n, 1, 32768);
    else if (name == "spp")
      s.spp = intIn(value, n, 1, kMaxSpp);
    else if (name == "aa")
      s.aa = enumOf(value, n, kAntialiasingNames);
    else if (name == "aa_threshold")
      s.aaThreshold = float(finiteIn(value, n, 0.0, 3e38));
    else if (name == "aa_depth")
      s.aaDepth = intIn(value, n, 0, kMaxAaDepth);
    else if (name == "max_depth")
      s.maxDepth = intIn(value, n, 0, kMaxDepth);
    else if (name == "min_weight")
      s.minWeight = float(finiteIn(value, n, 0.0, 3e38));
    else if (name == "ray_budget")
      s.rayBudget = intIn(value, n, 1, kMaxRayBudget);
    else if (name == "texture_filter")
      s.textureFilter = enumOf(value, n, kTextureFilteringNames);
    else if (name == "exposure")
      s.exposure = float(finiteIn(value, n, -64.0, 64.0));
    else if (name == "ray_offset")
      s.rayOffset = enumOf(value, n, kRayOffsetNames);
    else if (name == "ray_epsilon")
      s.rayEpsilon = float(finiteIn(value, n, 0.0, 3e38));
    else if (name == "eye_light")
      k.render.shading = boolOf(value, n) ? CameraShading::EyeLight : CameraShading::Whitted;
    else if (name == "aov")
      k.render.aovs = aovsOf(value);
    else if (name == "crop")
      k.render.crop = cropOf(value);
    else
      rest[key] = value;
  }
  kwargs = rest;
}

RenderKeywords renderKeywords(nb::dict kwargs, const char* function) {
  RenderKeywords k;
  k.backend = backendOptions(kwargs);
  k.threads = threadsOf(kwargs);
  readSceneKeywords(kwargs, k);
  refuseLeftovers(kwargs, function);
  return k;
}

// The scene's settings a render may change, put back when it ends however it ends.
class SettingsRestorer {
 public:
  explicit SettingsRestorer(Scene& scene)
      : scene_(scene),
        image_(scene.image),
        render_(scene.render),
        camera_(scene.camera),
        materials_(scene.materials),
        lights_(scene.lights) {}
  ~SettingsRestorer() {
    scene_.image = image_;
    scene_.render = render_;
    scene_.camera = camera_;
    scene_.materials = std::move(materials_);
    scene_.lights = std::move(lights_);
  }
  SettingsRestorer(const SettingsRestorer&) = delete;
  SettingsRestorer& operator=(const SettingsRestorer&) = delete;

 private:
  Scene& scene_;
  ImageSettings image_;
  WhittedSettings render_;
  Camera camera_;
  std::vector<Material> materials_;
  std::vector<Light> lights_;
};

nb::dict statsDict(const PyRenderResult& r) {
  const RenderResult& result = r.result;
  nb::dict rays, cut, d;
  rays["camera"] = result.rays.camera;
  rays["shadow"] = result.rays.shadow;
  rays["reflection"] = result.rays.reflection;
  rays["refraction"] = result.rays.refraction;
  rays["total"] = result.rays.traced();
  cut["depth"] = result.rays.cutByDepth;
  cut["weight"] = result.rays.cutByWeight;
  cut["ray_budget"] = result.rays.cutByBudget;
  d["width"] = result.image.width;
  d["height"] = result.image.height;
  d["rays"] = rays;
  d["cut"] = cut;
  d["build_seconds"] = r.buildSeconds;
  d["render_seconds"] = result.seconds;
  d["mrays_per_second"] =
      result.seconds > 0 ? double(result.rays.traced()) / result.seconds * 1e-6 : 0.0;
  d["backend"] = std::string(r.backend.backend);
  d["acceleration_bytes"] = r.backend.accelerationBytes;
  d["primitive_tests"] = r.backend.primitiveTests;
  d["threads"] = r.threads;
  return d;
}

// The calling Python thread's arena of `threads` threads, made once: an arena of its own keeps
// two Python threads' renders apart (one arena would make them take turns for its slots), and
// keeping it saves starting one per render.
tbb::task_arena& arenaFor(int threads) {
  thread_local std::unique_ptr<tbb::task_arena> arena;
  thread_local int arenaThreads = 0;
  if (!arena || arenaThreads != threads) {
    arena = std::make_unique<tbb::task_arena>(threads);
    arenaThreads = threads;
  }
  return *arena;
}

// The scene's lock for a render's worker, or none when Ctrl-C came while another render of the
// scene held it.
std::unique_lock<std::mutex> lockUnlessCancelled(PyScene& s, const std::atomic<bool>& cancel) {
  std::unique_lock lock(s.mutex, std::defer_lock);
  while (!lock.try_lock()) {
    if (cancel.load()) return lock;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return lock;
}

// Runs `f(scene)` on the scene with the keywords' settings, on a thread that Ctrl-C can cancel
// (runInterruptibly), under the scene's lock; the settings are put back however `f` ends.
template <class F>
void withKeywords(PyScene& s, const RenderKeywords& k, std::atomic<bool>& cancel, F f) {
  runInterruptibly(
      [&] {
        const auto lock = lockUnlessCancelled(s, cancel);
        if (!lock) return;
        Scene& scene = *s.scene;
        const SettingsRestorer restore(scene);
        k.scene.applyTo(scene);
        f(scene);
      },
      &cancel);
}

// The backend as the keywords chose it, limited by the arena it is built in: Embree's own thread
// setting would cap all of TBB, every render's (a process-wide global_control).
BackendOptions arenaBackend(const RenderKeywords& k) {
  BackendOptions backend = k.backend;
  backend.embree.threads = 0;
  return backend;
}

}  // namespace

bool onMainThread() {
  const nb::object threading = nb::module_::import_("threading");
  return threading.attr("main_thread")().attr("ident").equal(threading.attr("get_ident")());
}

void runInterruptibly(const std::function<void()>& work, std::atomic<bool>* cancel) {
  // Python runs its signal handlers (SIGINT's raises KeyboardInterrupt) on the main thread only;
  // elsewhere the work runs where it is called, with the GIL released.
  if (!onMainThread()) {
    nb::gil_scoped_release release;
    work();
    return;
  }
  std::mutex m;
  std::condition_variable cv;
  bool done = false, interrupted = false;
  std::exception_ptr error;
  {
    nb::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard lock(m);
      done = true;
      cv.notify_one();
    });
    std::unique_lock lock(m);
    while (!cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) {
      if (interrupted) continue;
      lock.unlock();
      {
        nb::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) interrupted = true;
      }
      if (interrupted && cancel) cancel->store(true);
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupted) throw nb::python_error();
  if (error) std::rethrow_exception(error);
}

std::unique_ptr<PyRenderResult> renderScene(PyScene& s, nb::dict kwargs) {
  const RenderKeywords k = renderKeywords(kwargs, "render");
  auto out = std::make_unique<PyRenderResult>();
  std::atomic<bool> cancel{false};
  const int threads = k.threads.value_or(tbb::info::default_concurrency());
  tbb::task_arena& arena = arenaFor(threads);
  withKeywords(s, k, cancel, [&](Scene& scene) {
    RenderOptions options = k.render;
    options.cancel = &cancel;
    if (options.crop)
      if (const auto problem = cropProblem(*options.crop, scene.image.width, scene.image.height))
        throw InputError("crop: " + *problem);
    arena.execute([&] {
      const auto start = Clock::now();
      const auto intersector = makeIntersector(scene, arenaBackend(k));
      out->buildSeconds = secondsSince(start);
      if (cancel.load()) return;
      out->result = render(scene, *intersector, options);
      out->backend = intersector->stats();
    });
    out->threads = threads;
    out->inputFiles = scene.inputFiles;
  });
  out->stats = statsDict(*out);
  return out;
}

nb::dict tracePixelOf(PyScene& s, int x, int y, nb::dict kwargs) {
  RenderKeywords k = renderKeywords(kwargs, "trace_pixel");
  if (k.render.aovs.any() || k.render.crop)
    throw nb::value_error("trace_pixel: takes no aov or crop (it renders no image)");
  Color value;
  std::vector<RayRecord> rays;
  tbb::task_arena& arena = arenaFor(k.threads.value_or(tbb::info::default_concurrency()));
  std::atomic<bool> cancel{false};
  withKeywords(s, k, cancel, [&](Scene& scene) {
    if (!(0 <= x && x < scene.image.width && 0 <= y && y < scene.image.height))
      throw InputError("pixel: (" + std::to_string(x) + "," + std::to_string(y) +
                       ") is outside the " + std::to_string(scene.image.width) + "x" +
                       std::to_string(scene.image.height) + " image");
    arena.execute([&] {
      const auto intersector = makeIntersector(scene, arenaBackend(k));
      rays = tracePixel(scene, *intersector, x, y, value, k.render.shading);
    });
  });
  const char* kinds[] = {"camera", "shadow", "reflection", "refraction"};
  const auto v3 = [](const glm::vec3& v) { return nb::make_tuple(v.x, v.y, v.z); };
  nb::list records;
  for (const RayRecord& r : rays) {
    nb::dict d;
    d["kind"] = kinds[int(r.kind)];
    d["depth"] = r.depth;
    d["cut_by_budget"] = r.cutByBudget;
    d["weight"] = v3(r.weight);
    if (r.cutByBudget) {
      d["budget_left"] = r.budgetLeft;
    } else {
      d["origin"] = v3(r.origin);
      d["direction"] = v3(r.direction);
      d["contribution"] = v3(r.contribution);
      if (r.kind == RayRecord::Kind::Shadow) {
        d["light"] = r.light;
        d["blocked"] = r.hit;
        d["transmittance"] = v3(r.transmittance);
      } else {
        d["hit"] = r.hit;
        d["object"] = r.hit ? nb::object(nb::int_(r.objectId)) : nb::none();
        d["t"] = r.hit ? nb::object(nb::float_(r.t)) : nb::none();
      }
    }
    records.append(d);
  }
  nb::dict d;
  d["value"] = v3(value);
  d["rays"] = records;
  return d;
}

void bindRender(nb::module_& m) {
  nb::class_<PyRenderResult> result(m, "_RenderResult");
  result.def_ro("stats", &PyRenderResult::stats)
      .def_prop_ro("width", [](const PyRenderResult& r) { return r.result.image.width; })
      .def_prop_ro("height", [](const PyRenderResult& r) { return r.result.image.height; });
  addResultArrays(result);
  m.def("_render", &renderScene, nb::arg("scene"), nb::arg("kwargs"));
  m.def("_trace_pixel", &tracePixelOf, nb::arg("scene"), nb::arg("x"), nb::arg("y"),
        nb::arg("kwargs"));
}

}  // namespace rt::py
