// rt.Intersector: a scene's backend (Embree's BVH or the naive reference) tracing the ray batches
// Python hands it, N×3 numpy arrays in, Open3D's cast_rays names out.
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <glm/common.hpp>

#include <pmmintrin.h>
#include <xmmintrin.h>

#include "py_common.h"
#include "py_render.h"
#include "ray_batch.h"
#include "ray_range.h"

namespace rt::py {

namespace {

using ConstArray = nb::ndarray<nb::ro, nb::device::cpu>;

// An N×3 or N array of float32 or float64 of any strides, read as double.
struct Column {
  const char* data = nullptr;
  int64_t row = 0, col = 0;  // strides in bytes
  bool single = true;        // float32, else float64

  double at(size_t r, size_t c = 0) const {
    const char* p = data + int64_t(r) * row + int64_t(c) * col;
    return single ? double(*reinterpret_cast<const float*>(p))
                  : *reinterpret_cast<const double*>(p);
  }
  // The value rounded to float, as at() then a conversion would give it.
  float atFloat(size_t r, size_t c = 0) const {
    const char* p = data + int64_t(r) * row + int64_t(c) * col;
    return single ? *reinterpret_cast<const float*>(p) : float(*reinterpret_cast<const double*>(p));
  }
};

Column checkArray(const ConstArray& a, const char* what, size_t columns, size_t rows) {
  const bool single = a.dtype() == nb::dtype<float>();
  if (!single && a.dtype() != nb::dtype<double>())
    throw nb::type_error((std::string(what) + ": expected float32 or float64").c_str());
  const bool shaped = columns > 1 ? a.ndim() == 2 && a.shape(1) == columns : a.ndim() == 1;
  if (!shaped || (rows != size_t(-1) && a.shape(0) != rows))
    throw nb::value_error((std::string(what) + ": expected shape (" +
                           (rows == size_t(-1) ? std::string("N") : std::to_string(rows)) +
                           (columns > 1 ? ", " + std::to_string(columns) : std::string(",")) + ")")
                              .c_str());
  const int64_t item = single ? 4 : 8;
  return {static_cast<const char*>(a.data()), a.stride(0) * item,
          columns > 1 ? a.stride(1) * item : 0, single};
}

// A batch of rays as numpy gave them, converted block by block as they are traced (no N-ray
// copy) and checked in the same pass: a block with a bad row traces nothing and the trace ends
// with a ValueError naming the first bad row of the batch.
class RayInput {
 public:
  RayInput(const ConstArray& origins, const ConstArray& directions,
           const std::optional<ConstArray>& tnear, const std::optional<ConstArray>& tfar) {
    o_ = checkArray(origins, "origins", 3, size_t(-1));
    n_ = origins.shape(0);
    d_ = checkArray(directions, "directions", 3, n_);
    if (tnear) near_ = checkArray(*tnear, "tnear", 1, n_);
    if (tfar) far_ = checkArray(*tfar, "tfar", 1, n_);
  }

  size_t size() const { return n_; }
  bool shifted() const { return near_.has_value(); }

  // Rays [begin, end) into `rays` (and their tnear into `shifts`); false when a row is bad, which
  // is then reported (the first of the batch wins).
  bool convert(size_t begin, size_t end, std::vector<Ray>& rays, std::vector<float>& shifts) const {
    rays.resize(end - begin);
    shifts.resize(end - begin);
    for (size_t i = begin; i < end; ++i) {
      Ray& ray = rays[i - begin];
      // Without tnear a row is its values rounded to float; isTraceable then holds for every good
      // row, and make() finds the reason for a bad one.
      if (!near_) {
        ray.origin = glm::vec3(o_.atFloat(i, 0), o_.atFloat(i, 1), o_.atFloat(i, 2));
        ray.direction = glm::vec3(d_.atFloat(i, 0), d_.atFloat(i, 1), d_.atFloat(i, 2));
        ray.tMax = far_ ? far_->atFloat(i) : std::numeric_limits<float>::infinity();
        shifts[i - begin] = 0.0f;
        if (isTraceable(ray) && normalDirection(ray) && (!far_ || ray.tMax > 0.0f)) continue;
      }
      if (const char* problem = make(i, ray, shifts[i - begin])) {
        report(i, problem);
        return false;
      }
    }
    return true;
  }

  // Raises the ValueError of the first bad row, if any. With the GIL.
  void raiseIfBad() const {
    if (badRow_ != kNone) throw nb::value_error(badMessage_.c_str());
  }

 private:
  static constexpr size_t kNone = size_t(-1);

  static bool normalDirection(const Ray& ray) {
    const glm::vec3 d = glm::abs(ray.direction);
    return std::max({d.x, d.y, d.z}) >= std::numeric_limits<float>::min();
  }

  // Row i as rt's ray; the reason when the row is bad.
  const char* make(size_t i, Ray& ray, float& shift) const {
    const glm::dvec3 o(o_.at(i, 0), o_.at(i, 1), o_.at(i, 2));
    const glm::dvec3 d(d_.at(i, 0), d_.at(i, 1), d_.at(i, 2));
    const double near = near_ ? near_->at(i) : 0.0;
    const double far = far_ ? far_->at(i) : std::numeric_limits<double>::infinity();
    if (!(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z)))
      return "origins: row %zu is not finite";
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)))
      return "directions: row %zu is not finite";
    if (d == glm::dvec3(0.0)) return "directions: row %zu is zero";
    if (!(near >= 0.0) || std::isinf(near)) return "tnear: row %zu must be finite and >= 0";
    if (near > std::numeric_limits<float>::max()) return "tnear: row %zu is beyond float's range";
    if (!(far > near)) return "tfar: row %zu must be greater than tnear (and not NaN)";
    ray.origin =
        near_ ? glm::vec3(o + near * d) : glm::vec3(o);  // tnear moves the origin, in double
    ray.direction = glm::vec3(d);
    ray.tMax = std::isinf(far) ? float(far) : float(far - near);
    shift = float(near);
    // A direction that rounds to zero, or to a denormal float (which the traversal's
    // denormals-are-zero mode reads as zero), has no direction.
    if (!normalDirection(ray)) return "directions: row %zu is zero once rounded to float";
    if (!isTraceable(ray))
      return "origins: row %zu or its direction lies outside the range a backend takes "
             "(|x| <= 1.8e18)";
    return nullptr;
  }

  void report(size_t row, const char* format) const {
    std::lock_guard lock(badMutex_);
    if (row >= badRow_) return;
    badRow_ = row;
    char message[160];
    std::snprintf(message, sizeof message, format, row);
    badMessage_ = message;
  }

  Column o_, d_;
  std::optional<Column> near_, far_;
  size_t n_ = 0;
  mutable std::mutex badMutex_;
  mutable size_t badRow_ = kNone;
  mutable std::string badMessage_;
};

// Flush-to-zero and denormals-are-zero for the scope (Embree wants them on every thread that
// traces), the thread's own modes put back after: the Python thread that runs a block keeps its
// arithmetic.
class FlushDenormals {
 public:
  FlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

// An array of `n` values, uninitialised (every entry is written before Python sees it).
template <class T>
struct Output {
  explicit Output(size_t n) : data(new T[n]) {}
  std::unique_ptr<T[]> data;
};

template <class T>
nb::ndarray<nb::numpy, T> owned(Output<T>&& values, std::initializer_list<size_t> shape) {
  T* data = values.data.release();
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return nb::ndarray<nb::numpy, T>(data, shape, owner);
}

class PyIntersector {
 public:
  PyIntersector(nb::object sceneObject, nb::dict kwargs) : sceneObject_(sceneObject) {
    if (!nb::isinstance<PyScene>(sceneObject))
      throw nb::type_error(("Intersector: expected an rt.Scene, got " +
                            nb::cast<std::string>(nb::repr(sceneObject.type())))
                               .c_str());
    scene_ = nb::cast<PyScene*>(sceneObject);
    nb::dict rest = kwargs;
    options_ = backendOptions(rest);
    threads_ = threadsOf(rest).value_or(tbb::info::default_concurrency());
    refuseLeftovers(rest, "Intersector");
    // Embree's own thread setting would cap all of TBB (a process-wide global_control), every
    // render's and intersector's: the arena alone limits this one.
    options_.embree.threads = 0;
    arena_.initialize(threads_);
    nb::gil_scoped_release release;
    std::lock_guard lock(scene_->mutex);
    arena_.execute([&] { intersector_ = makeIntersector(*scene_->scene, options_); });
  }

  nb::dict intersect(const ConstArray& origins, const ConstArray& directions,
                     std::optional<ConstArray> tnear, std::optional<ConstArray> tfar,
                     bool coherent) const {
    const RayInput input(origins, directions, tnear, tfar);
    const size_t n = input.size();
    Output<float> t(n), uvs(2 * n), normals(3 * n);
    Output<uint32_t> geometry(n), primitive(n);
    {
      const Scene& scene = *scene_->scene;
      const BatchHits out{t.data.get(), geometry.data.get(), primitive.data.get(), uvs.data.get(),
                          normals.data.get()};
      forBlocks(input, [&](size_t begin, std::span<const Ray> rays, const float* shifts) {
        intersectBatch(scene, *intersector_, rays, begin, input.shifted() ? shifts : nullptr, out,
                       coherent);
      });
    }
    input.raiseIfBad();
    nb::dict d;
    d["t_hit"] = owned(std::move(t), {n});
    d["geometry_ids"] = owned(std::move(geometry), {n});
    d["primitive_ids"] = owned(std::move(primitive), {n});
    d["primitive_uvs"] = owned(std::move(uvs), {n, 2});
    d["primitive_normals"] = owned(std::move(normals), {n, 3});
    return d;
  }

  // Transmittance along each ray's segment: N×3, 0 behind an opaque surface.
  nb::ndarray<nb::numpy, float> transmittance(const ConstArray& origins,
                                              const ConstArray& directions,
                                              std::optional<ConstArray> tnear,
                                              std::optional<ConstArray> tfar) const {
    const RayInput input(origins, directions, tnear, tfar);
    const size_t n = input.size();
    Output<float> out(3 * n);
    {
      forBlocks(input, [&](size_t begin, std::span<const Ray> rays, const float*) {
        for (size_t i = 0; i < rays.size(); ++i) {
          const Color c = intersector_->transmittance(rays[i]);
          for (int k = 0; k < 3; ++k) out.data[3 * (begin + i) + size_t(k)] = c[k];
        }
      });
    }
    input.raiseIfBad();
    return owned(std::move(out), {n, 3});
  }

  nb::ndarray<nb::numpy, bool> occluded(const ConstArray& origins, const ConstArray& directions,
                                        std::optional<ConstArray> tnear,
                                        std::optional<ConstArray> tfar) const {
    const RayInput input(origins, directions, tnear, tfar);
    const size_t n = input.size();
    Output<bool> out(n);
    {
      forBlocks(input, [&](size_t begin, std::span<const Ray> rays, const float*) {
        for (size_t i = 0; i < rays.size(); ++i)
          out.data[begin + i] = intersector_->transmittance(rays[i]) == Color(0.0f);
      });
    }
    input.raiseIfBad();
    return owned(std::move(out), {n});
  }

  nb::dict stats() const {
    const IntersectorStats s = intersector_->stats();
    nb::dict d;
    d["backend"] = std::string(s.backend);
    d["acceleration_bytes"] = s.accelerationBytes;
    d["primitive_tests"] = s.primitiveTests;
    d["threads"] = threads_;
    return d;
  }

 private:
  // Runs `f(begin, rays, shifts)` over the input's rays in fixed blocks of 4096 (a multiple of
  // the 16 of a coherent batch, so which rays share a packet does not depend on the thread count)
  // on the intersector's threads, each block converted to rt's rays as it goes.
  // With the scene's lock held and the GIL released; a batch of more than one block runs where
  // Ctrl-C can stop it between blocks (runInterruptibly).
  template <class F>
  void forBlocks(const RayInput& input, F&& f) const {
    constexpr size_t kBlock = 4096;
    const size_t n = input.size(), blocks = (n + kBlock - 1) / kBlock;
    std::atomic<bool> cancel{false};
    const auto trace = [&] {
      const auto lock = std::lock_guard(scene_->mutex);
      arena_.execute([&] {
        tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
          if (cancel.load(std::memory_order_relaxed)) return;
          const FlushDenormals flush;  // as Embree wants, and put back for the thread's caller
          thread_local std::vector<Ray> rays;
          thread_local std::vector<float> shifts;
          const size_t begin = b * kBlock, end = std::min(n, begin + kBlock);
          if (input.convert(begin, end, rays, shifts))
            f(begin, std::span<const Ray>(rays), shifts.data());
        });
      });
    };
    if (blocks > 1) {
      runInterruptibly(trace, &cancel);
    } else {
      nb::gil_scoped_release release;
      trace();
    }
  }

  nb::object sceneObject_;  // keeps the scene alive while the intersector uses it
  PyScene* scene_ = nullptr;
  BackendOptions options_;
  int threads_ = 1;
  mutable tbb::task_arena arena_;  // made once: an arena per call would start one per call
  std::unique_ptr<Intersector> intersector_;
};

}  // namespace

BackendOptions backendOptions(nb::dict& kwargs) {
  BackendOptions b;
  nb::dict rest;
  std::vector<std::pair<std::string, Backend>> given;
  for (auto [key, value] : kwargs) {
    const std::string name = nb::cast<std::string>(key);
    const char* n = name.c_str();
    if (value.is_none()) continue;
    if (name == "backend")
      b.backend = enumOf(value, n, kBackendNames);
    else if (name == "sphere_test")
      b.forms.sphere = enumOf(value, n, kQuadraticFormNames);
    else if (name == "cylinder_test")
      b.forms.cylinder = enumOf(value, n, kQuadraticFormNames);
    else if (name == "tri_test") {
      b.naive.triangleTest = enumOf(value, n, kTriangleTestNames);
      given.emplace_back(name, Backend::Naive);
    } else if (name == "precision") {
      b.naive.precision = enumOf(value, n, kPrecisionNames);
      given.emplace_back(name, Backend::Naive);
    } else if (name == "embree_quality") {
      b.embree.quality = enumOf(value, n, kBuildQualityNames);
      given.emplace_back(name, Backend::Embree);
    } else if (name == "embree_robust") {
      b.embree.robust = boolOf(value, n);
      given.emplace_back(name, Backend::Embree);
    } else if (name == "packets") {
      b.embree.packets = boolOf(value, n);
      given.emplace_back(name, Backend::Embree);
    } else {
      rest[key] = value;
    }
  }
  for (const auto& [name, backend] : given)
    if (backend != b.backend)
      throw nb::value_error((name + " applies to backend='" +
                             std::string(nameOf(kBackendNames, backend)) + "', not to backend='" +
                             std::string(nameOf(kBackendNames, b.backend)) + "'")
                                .c_str());
  kwargs = rest;
  return b;
}

void bindIntersector(nb::module_& m) {
  nb::class_<PyIntersector>(m, "Intersector")
      .def(nb::init<nb::object, nb::dict>(), nb::arg("scene"), nb::arg("kwargs"))
      .def("intersect", &PyIntersector::intersect, nb::arg("origins"), nb::arg("directions"),
           nb::arg("tnear").none() = nb::none(), nb::arg("tfar").none() = nb::none(),
           nb::arg("coherent") = false)
      .def("occluded", &PyIntersector::occluded, nb::arg("origins"), nb::arg("directions"),
           nb::arg("tnear").none() = nb::none(), nb::arg("tfar").none() = nb::none())
      .def("transmittance", &PyIntersector::transmittance, nb::arg("origins"),
           nb::arg("directions"), nb::arg("tnear").none() = nb::none(),
           nb::arg("tfar").none() = nb::none())
      .def_prop_ro("stats", &PyIntersector::stats);
}

}  // namespace rt::py
