// rt.Intersector: a scene's backend (Embree's BVH or the naive reference) tracing the ray batches
// Python hands it, N×3 numpy arrays in, Open3D's cast_rays names out.
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <pmmintrin.h>
#include <xmmintrin.h>

#include "py_common.h"
#include "py_render.h"
#include "ray_batch.h"
#include "ray_range.h"

namespace rt::py {

namespace {

using ConstArray = nb::ndarray<nb::ro, nb::device::cpu>;

// A batch's rays, as the backend takes them; `shift` is the tnear each origin was moved by.
struct RayBatch {
  std::vector<Ray> rays;
  std::vector<float> shift;
};

// Element (row, col) of an N×3 (or N, for col 0) float32 or float64 array, in double.
double element(const ConstArray& a, size_t row, size_t col) {
  const int64_t offset = int64_t(row) * a.stride(0) + (a.ndim() > 1 ? int64_t(col) * a.stride(1) : 0);
  if (a.dtype() == nb::dtype<float>()) return double(static_cast<const float*>(a.data())[offset]);
  return static_cast<const double*>(a.data())[offset];
}

void checkArray(const ConstArray& a, const char* what, size_t columns, size_t rows) {
  if (a.dtype() != nb::dtype<float>() && a.dtype() != nb::dtype<double>())
    throw nb::type_error((std::string(what) + ": expected float32 or float64").c_str());
  const bool shaped = columns > 1 ? a.ndim() == 2 && a.shape(1) == columns : a.ndim() == 1;
  if (!shaped || (rows != size_t(-1) && a.shape(0) != rows))
    throw nb::value_error((std::string(what) + ": expected shape (" +
                           (rows == size_t(-1) ? std::string("N") : std::to_string(rows)) +
                           (columns > 1 ? ", " + std::to_string(columns) : std::string(",")) + ")")
                              .c_str());
}

[[noreturn]] void badRow(const char* what, size_t row, const std::string& reason) {
  throw nb::value_error(
      (std::string(what) + ": row " + std::to_string(row) + " " + reason).c_str());
}

RayBatch rayBatch(const ConstArray& origins, const ConstArray& directions,
                  const std::optional<ConstArray>& tnear, const std::optional<ConstArray>& tfar) {
  checkArray(origins, "origins", 3, size_t(-1));
  const size_t n = origins.shape(0);
  checkArray(directions, "directions", 3, n);
  if (tnear) checkArray(*tnear, "tnear", 1, n);
  if (tfar) checkArray(*tfar, "tfar", 1, n);
  RayBatch batch;
  batch.rays.resize(n);
  batch.shift.assign(n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    glm::dvec3 o, d;
    for (int c = 0; c < 3; ++c) {
      o[c] = element(origins, i, size_t(c));
      d[c] = element(directions, i, size_t(c));
    }
    const double near = tnear ? element(*tnear, i, 0) : 0.0;
    const double far = tfar ? element(*tfar, i, 0) : std::numeric_limits<double>::infinity();
    if (!(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z)))
      badRow("origins", i, "is not finite");
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)))
      badRow("directions", i, "is not finite");
    if (d == glm::dvec3(0.0)) badRow("directions", i, "is zero");
    if (!(near >= 0.0) || std::isinf(near)) badRow("tnear", i, "must be finite and >= 0");
    if (!(far > near)) badRow("tfar", i, "must be greater than tnear (and not NaN)");
    Ray& ray = batch.rays[i];
    ray.origin = glm::vec3(o + near * d);  // tnear moves the origin, in double
    ray.direction = glm::vec3(d);
    ray.tMax = std::isinf(far) ? far : float(far - near);
    batch.shift[i] = float(near);
    if (!isTraceable(ray))
      badRow("origins", i,
             "or its direction lies outside the range a backend takes (|x| <= 1.8e18)");
  }
  return batch;
}

template <class T>
nb::ndarray<nb::numpy, T> owned(std::vector<T>&& values, std::initializer_list<size_t> shape) {
  auto* held = new std::vector<T>(std::move(values));
  nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(held->data(), shape, owner);
}

class PyIntersector {
 public:
  PyIntersector(nb::object sceneObject, nb::dict kwargs) : sceneObject_(sceneObject) {
    scene_ = nb::cast<PyScene*>(sceneObject);
    nb::dict rest = kwargs;
    options_ = backendOptions(rest);
    threads_ = threadsOf(rest).value_or(tbb::info::default_concurrency());
    refuseLeftovers(rest, "Intersector");
    options_.embree.threads = threads_;
    nb::gil_scoped_release release;
    std::lock_guard lock(scene_->mutex);
    tbb::task_arena(threads_).execute(
        [&] { intersector_ = makeIntersector(*scene_->scene, options_); });
  }

  nb::dict intersect(const ConstArray& origins, const ConstArray& directions,
                     std::optional<ConstArray> tnear, std::optional<ConstArray> tfar,
                     bool coherent) const {
    const RayBatch batch = rayBatch(origins, directions, tnear, tfar);
    const size_t n = batch.rays.size();
    std::vector<float> t(n), uvs(2 * n), normals(3 * n);
    std::vector<uint32_t> geometry(n), primitive(n);
    {
      nb::gil_scoped_release release;
      std::lock_guard lock(scene_->mutex);
      const Scene& scene = *scene_->scene;
      const BatchHits out{t.data(), geometry.data(), primitive.data(), uvs.data(), normals.data()};
      forChunks(n, [&](size_t begin, size_t end) {
        intersectBatch(scene, *intersector_, std::span(batch.rays).subspan(begin, end - begin),
                       begin, batch.shift.data(), out, coherent);
      });
    }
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
    const RayBatch batch = rayBatch(origins, directions, tnear, tfar);
    const size_t n = batch.rays.size();
    std::vector<float> out(3 * n);
    {
      nb::gil_scoped_release release;
      std::lock_guard lock(scene_->mutex);
      forChunks(n, [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
          const Color c = intersector_->transmittance(batch.rays[i]);
          for (int k = 0; k < 3; ++k) out[3 * i + size_t(k)] = c[k];
        }
      });
    }
    return owned(std::move(out), {n, 3});
  }

  nb::ndarray<nb::numpy, bool> occluded(const ConstArray& origins, const ConstArray& directions,
                                        std::optional<ConstArray> tnear,
                                        std::optional<ConstArray> tfar) const {
    const RayBatch batch = rayBatch(origins, directions, tnear, tfar);
    const size_t n = batch.rays.size();
    std::vector<uint8_t> out(n);
    {
      nb::gil_scoped_release release;
      std::lock_guard lock(scene_->mutex);
      forChunks(n, [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i)
          out[i] = intersector_->transmittance(batch.rays[i]) == Color(0.0f);
      });
    }
    auto* held = new std::vector<uint8_t>(std::move(out));
    nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<uint8_t>*>(p); });
    return nb::ndarray<nb::numpy, bool>(held->data(), {n}, owner);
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
  // Runs `f(begin, end)` over [0, n) in fixed blocks of 4096 rays (a multiple of the 16 of a
  // coherent batch, so which rays share a packet does not depend on the thread count) on the
  // intersector's threads.
  template <class F>
  void forChunks(size_t n, F&& f) const {
    constexpr size_t kBlock = 4096;
    const size_t blocks = (n + kBlock - 1) / kBlock;
    tbb::task_arena(threads_).execute([&] {
      tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        f(b * kBlock, std::min(n, (b + 1) * kBlock));
      });
    });
  }

  nb::object sceneObject_;  // keeps the scene alive while the intersector uses it
  PyScene* scene_ = nullptr;
  BackendOptions options_;
  int threads_ = 1;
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
    if (name == "backend") b.backend = enumOf(value, n, kBackendNames);
    else if (name == "sphere_test") b.forms.sphere = enumOf(value, n, kQuadraticFormNames);
    else if (name == "cylinder_test") b.forms.cylinder = enumOf(value, n, kQuadraticFormNames);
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
