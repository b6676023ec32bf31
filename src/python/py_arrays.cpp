// Images between rt and numpy: a render's framebuffer and AOVs as views (no copy), and
// rt.save, rt.compare and rt.to_srgb8 on arrays.
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cmath>

#include "image_compare.h"
#include "image_output.h"
#include "input_error.h"
#include "py_common.h"
#include "py_render.h"

namespace rt::py {

namespace {

using Image = nb::ndarray<nb::numpy, float, nb::shape<-1, -1, 3>>;
using ConstImage = nb::ndarray<const float, nb::shape<-1, -1, 3>, nb::device::cpu>;

// The result's radiance, H×W×3 float32, a view of its framebuffer.
Image imageView(PyRenderResult& r) {
  Framebuffer& fb = r.result.image;
  return Image(fb.pixels.data(), {size_t(fb.height), size_t(fb.width), 3}, nb::find(&r));
}

// One AOV channel: a strided view into the interleaved per-pixel records.
nb::dict aovViews(PyRenderResult& r) {
  AovBuffers& a = r.result.aovs;
  nb::dict d;
  if (!a.selection.any()) return d;
  const nb::handle owner = nb::find(&r);
  const size_t h = size_t(a.height), w = size_t(a.width);
  static_assert(sizeof(PixelAov) % sizeof(float) == 0);
  const int64_t px = int64_t(sizeof(PixelAov) / sizeof(float));  // floats per pixel record
  const int64_t row = px * int64_t(w);
  PixelAov* base = a.pixels.data();
  if (a.selection.z) d["z"] = nb::ndarray<nb::numpy, float>(&base->z, {h, w}, owner, {row, px});
  if (a.selection.normal)
    d["n"] = nb::ndarray<nb::numpy, float>(&base->normal.x, {h, w, 3}, owner, {row, px, 1});
  if (a.selection.albedo)
    d["albedo"] = nb::ndarray<nb::numpy, float>(&base->albedo.x, {h, w, 3}, owner, {row, px, 1});
  if (a.selection.id)
    d["id"] = nb::ndarray<nb::numpy, uint32_t>(&base->id, {h, w}, owner, {row, px});
  return d;
}

Framebuffer framebufferOf(const ConstImage& image) {
  const size_t h = image.shape(0), w = image.shape(1);
  if (h == 0 || w == 0 || h > 32768 || w > 32768)
    throw nb::value_error("image: expected 1-32768 rows and columns");
  Framebuffer fb{int(w), int(h)};
  const auto v = image.view();
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x) fb.pixels[y * w + x] = Color(v(y, x, 0), v(y, x, 1), v(y, x, 2));
  return fb;
}

void saveResult(PyRenderResult& r, const std::string& path, bool exrHalf) {
  ImageWriteOptions options{.exrHalf = exrHalf};
  if (r.result.aovs.selection.any()) options.aovs = &r.result.aovs;
  nb::gil_scoped_release release;
  const OutputTarget target = OutputTarget::prepare(path);
  target.refuseIfAnyOf(r.inputFiles, "the image");
  writeImage(target, r.result.image, options);
}

void saveArray(const ConstImage& image, const std::string& path, bool exrHalf) {
  const Framebuffer fb = framebufferOf(image);
  nb::gil_scoped_release release;
  writeImage(OutputTarget::prepare(path), fb, {.exrHalf = exrHalf});
}

nb::dict compareArrays(const ConstImage& image, nb::handle reference, double tolerance,
                       const std::string& name) {
  if (!(tolerance >= 0.0 && std::isfinite(tolerance)))
    throw nb::value_error("tolerance: expected a finite number >= 0");
  const Framebuffer a = framebufferOf(image);
  Framebuffer b;
  std::string referenceName = name;
  if (PyUnicode_Check(reference.ptr()) || nb::hasattr(reference, "__fspath__")) {
    const std::string path = nb::cast<std::string>(nb::str(reference));
    if (referenceName.empty()) referenceName = path;
    nb::gil_scoped_release release;
    b = readExr(path);
  } else {
    b = framebufferOf(nb::cast<ConstImage>(reference));
    if (referenceName.empty()) referenceName = "the reference";
  }
  if (a.width != b.width || a.height != b.height)
    throw InputError(referenceName + ": the reference is " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + ", the image " + std::to_string(a.width) + "x" +
                     std::to_string(a.height));
  const ImageComparison c = compareImages(a, b, tolerance);
  nb::dict d;
  d["rmse"] = c.rmse;
  d["max_abs"] = c.maxAbs;
  d["fraction_over"] = c.fractionOver;
  d["pixels_over"] = c.pixelsOver;
  d["worst"] = c.worstX < 0 ? nb::none() : nb::object(nb::make_tuple(c.worstX, c.worstY));
  d["line"] = describe(c, referenceName, tolerance);
  return d;
}

// The CLI's PNG encoding: linear × 2^exposure, clamped, sRGB-encoded to 8 bits.
nb::ndarray<nb::numpy, uint8_t> toSrgb8(const ConstImage& image, double exposure) {
  if (!(exposure >= -64.0 && exposure <= 64.0))
    throw nb::value_error("exposure: expected a number in [-64, 64]");
  const size_t h = image.shape(0), w = image.shape(1);
  auto* out = new std::vector<uint8_t>(h * w * 3);
  nb::capsule owner(out, [](void* p) noexcept { delete static_cast<std::vector<uint8_t>*>(p); });
  const float scale = float(std::exp2(exposure));
  const auto v = image.view();
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x)
      for (size_t c = 0; c < 3; ++c)
        (*out)[(y * w + x) * 3 + c] =
            encodeSrgb8Fast(exposure == 0.0 ? v(y, x, c) : v(y, x, c) * scale);
  return nb::ndarray<nb::numpy, uint8_t>(out->data(), {h, w, 3}, owner);
}

// An EXR's RGB channels as the --compare reader takes them, H×W×3 float32.
nb::ndarray<nb::numpy, float> readExrArray(const std::string& path) {
  Framebuffer fb;
  {
    nb::gil_scoped_release release;
    fb = readExr(path);
  }
  auto* held = new std::vector<Color>(std::move(fb.pixels));
  nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<Color>*>(p); });
  return nb::ndarray<nb::numpy, float>(held->data(), {size_t(fb.height), size_t(fb.width), 3},
                                       owner);
}

}  // namespace

void addResultArrays(nb::class_<PyRenderResult>& result) {
  result.def_prop_ro("image", &imageView).def_prop_ro("aovs", &aovViews);
}

void bindArrays(nb::module_& m) {
  m.def("_save_result", &saveResult, nb::arg("result"), nb::arg("path"), nb::arg("exr_half"));
  m.def("_save_array", &saveArray, nb::arg("image"), nb::arg("path"), nb::arg("exr_half"));
  m.def("_compare", &compareArrays, nb::arg("image"), nb::arg("reference"), nb::arg("tolerance"),
        nb::arg("name"));
  m.def("read_exr", &readExrArray, nb::arg("path"),
        "An EXR's R, G and B channels as an H×W×3 float32 array (rt render --compare's reader).");
  m.def("to_srgb8", &toSrgb8, nb::arg("image"), nb::arg("exposure") = 0.0,
        "The image as the CLI writes a PNG: linear radiance × 2^exposure, clamped to [0, 1], "
        "sRGB-encoded to uint8 (H×W×3).");
}

}  // namespace rt::py
