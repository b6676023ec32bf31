#include "image_decoder.h"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string_view>
#include <system_error>
#include <vector>

#include "jpeg_decoder.h"
#include "modules/oiio_image_decoder.h"
#include "png_decoder.h"
#include "texture_sampling.h"

// The module's file name, and its folder relative to the folder of the binary that holds this
// code (the executable, or a shared library that links the input stage), from CMake.
#ifndef RT_OIIO_MODULE_NAME
#error "RT_OIIO_MODULE_NAME must name the decoder module's file"
#endif

namespace rt {

namespace fs = std::filesystem;

static_assert(kMaxImageDimension == RT_IMAGE_DECODER_MAX_DIMENSION);
// The module decodes straight into the texel vector, taken as packed floats.
static_assert(sizeof(glm::vec4) == 4 * sizeof(float));

namespace {

struct DecoderModule {
  rt_decode_image_fn decode = nullptr;
  std::string error;  // why it is not loaded
};

std::atomic<bool> moduleLoaded{false};

// The folder of the binary this code is linked into: the shared object dladdr names, or for the
// executable (whose link-map name is empty, and whose dladdr name is only argv[0]) the target of
// /proc/self/exe. Symbolic links are resolved, so a link to rt on PATH finds the real install.
fs::path binaryFolder() {
  Dl_info info{};
  link_map* map = nullptr;
  std::error_code ec;
  if (dladdr1(reinterpret_cast<void*>(&binaryFolder), &info, reinterpret_cast<void**>(&map),
              RTLD_DL_LINKMAP) != 0 &&
      map && map->l_name && map->l_name[0] != '\0') {
    const fs::path library = fs::canonical(map->l_name, ec);
    if (!ec) return library.parent_path();
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// The module lives in lib/rt/: BUILD/lib/rt/ in the build tree, whose rt is BUILD/rt and whose
// tests and benchmarks are BUILD/<folder>/<name>, and PREFIX/lib/rt/ for an installed
// PREFIX/bin/rt. Both are tried from the binary's folder: lib/rt first (so that a build tree inside
// an install prefix uses its own module), then ../lib/rt.
std::vector<std::string> moduleCandidates() {
  std::vector<std::string> paths;
  const fs::path folder = binaryFolder();
  if (folder.empty()) return paths;
  for (const fs::path& dir : {folder / "lib" / "rt", folder.parent_path() / "lib" / "rt"}) {
    const std::string path = (dir / RT_OIIO_MODULE_NAME).lexically_normal().string();
    if (std::find(paths.begin(), paths.end(), path) == paths.end()) paths.push_back(path);
  }
  return paths;
}

const DecoderModule& decoderModule() {
  static DecoderModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string tried;
    for (const std::string& path : moduleCandidates()) {
      // Never closed: OpenImageIO stays mapped until the process exits.
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      void* symbol = handle ? dlsym(handle, RT_IMAGE_DECODER_SYMBOL) : nullptr;
      if (symbol) {
        module.decode = reinterpret_cast<rt_decode_image_fn>(symbol);
        moduleLoaded.store(true, std::memory_order_release);
        return;
      }
      const char* message = dlerror();
      std::string reason = message ? message : "no " RT_IMAGE_DECODER_SYMBOL;
      if (handle) dlclose(handle);  // a library without the symbol: not the module
      if (reason.starts_with(path + ": ")) reason.erase(0, path.size() + 2);  // said already
      tried += (tried.empty() ? "" : "; ") + path + " (" + reason + ")";
    }
    module.error =
        "cannot load the image decoder module " RT_OIIO_MODULE_NAME ", tried " +
        (tried.empty() ? std::string("nothing (the binary's folder is unknown)") : tried);
  });
  return module;
}

// The module's allocate callback: the texels of the TextureImage that context points to.
float* allocateTexels(void* context, int width, int height) noexcept {
  if (width <= 0 || height <= 0 || width > kMaxImageDimension || height > kMaxImageDimension)
    return nullptr;
  auto& image = *static_cast<TextureImage*>(context);
  try {
    image.texels.resize(size_t(width) * size_t(height));
  } catch (...) {
    return nullptr;
  }
  image.width = width;
  image.height = height;
  return reinterpret_cast<float*>(image.texels.data());
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}

std::string hintForMimeType(std::string_view mimeType) {
  const std::string mime = lower(mimeType);
  if (mime == "image/png") return ".png";
  if (mime == "image/jpeg") return ".jpg";
  if (mime.starts_with("image/") && mime.size() > 6) return std::string(".").append(mime, 6);
  return "";
}

}  // namespace

namespace {

// Any other format through the OpenImageIO module, loaded by the first call.
std::optional<TextureImage> decodeWithModule(std::span<const unsigned char> bytes,
                                             const std::string& formatHint, bool srgb,
                                             std::string& error) {
  const DecoderModule& module = decoderModule();
  if (!module.decode) {
    error = module.error;
    return std::nullopt;
  }
  TextureImage image;
  char message[1024] = "";
  if (module.decode(bytes.data(), bytes.size(), formatHint.c_str(), allocateTexels, &image, message,
                    sizeof message) != 0) {
    error = message[0] ? message : "the image decoder gave no reason";
    return std::nullopt;
  }
  if (image.width <= 0 || image.texels.size() != size_t(image.width) * size_t(image.height)) {
    error = "the image decoder reported success without producing texels";
    return std::nullopt;
  }
  // Every value into [0, 1], NaN to 0: a float TIFF or EXR can hold anything, and a coverage
  // above 1 or below 0 would make k_t = 1 − α·(1 − t) leave [0, 1].
  const auto unit = [](float v) { return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; };
  for (glm::vec4& t : image.texels) {
    if (srgb) {
      t.r = srgbToLinear(t.r);
      t.g = srgbToLinear(t.g);
      t.b = srgbToLinear(t.b);
    } else {
      t.r = unit(t.r);
      t.g = unit(t.g);
      t.b = unit(t.b);
    }
    t.a = unit(t.a);
  }
  return image;
}

}  // namespace

std::optional<TextureImage> decodeImage(std::span<const unsigned char> bytes,
                                        const std::string& formatHint, bool srgb,
                                        std::string& error) {
  if (bytes.empty()) {  // nothing to decode: no reason to load the module
    error = "no image data";
    return std::nullopt;
  }
  // PNG and JPEG by their signatures, whatever the hint says: decoded here, to the same texels.
  if (image::hasPngSignature(bytes)) return image::decodePng(bytes, srgb, error);
  if (image::hasJpegSignature(bytes)) return image::decodeJpeg(bytes, srgb, error);
  return decodeWithModule(bytes, formatHint, srgb, error);
}

std::string imageFormatHint(const std::string& mimeType, const std::string& uri) {
  if (std::string hint = hintForMimeType(mimeType); !hint.empty()) return hint;
  std::string_view u(uri);
  if (u.size() >= 5 && lower(u.substr(0, 5)) == "data:") {
    u.remove_prefix(5);
    return hintForMimeType(u.substr(0, u.find_first_of(";,")));
  }
  u = u.substr(0, u.find_first_of("?#"));
  if (const size_t slash = u.rfind('/'); slash != std::string_view::npos)
    u.remove_prefix(slash + 1);
  const size_t dot = u.rfind('.');
  return dot == std::string_view::npos || dot + 1 == u.size() ? "" : lower(u.substr(dot));
}

bool imageDecoderLoaded() { return moduleLoaded.load(std::memory_order_acquire); }

}  // namespace rt
