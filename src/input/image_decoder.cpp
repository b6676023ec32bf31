#include "image_decoder.h"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "jpeg_decoder.h"
#include "mip_pyramid.h"
#include "modules/oiio_image_decoder.h"
#include "png_decoder.h"
#include "rt_module.h"
#include "texel_budget.h"
#include "texel_conversion.h"
#include "texture_sampling.h"

// The module's file name (its folder is found relative to the folder of the binary that holds
// this code: the executable, or a shared library that links the input stage) and the build's id,
// from CMake.
#ifndef RT_OIIO_MODULE_NAME
#error "RT_OIIO_MODULE_NAME must name the decoder module's file"
#endif
#ifndef RT_BUILD_ID
#error "RT_BUILD_ID must give the build's id, which its module carries too"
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

// OpenImageIO's variables that name folders to load plugins from, hidden from the process while
// the module loads and prepares, then restored: OPENIMAGEIO_OPTIONS is read when OpenImageIO's
// library loads, OIIO_LIBRARY_PATH and LD_LIBRARY_PATH when it first catalogues its formats
// (rt_oiio_prepare_v1). The dynamic linker read LD_LIBRARY_PATH at start-up: dlopen is unchanged.
class HiddenPluginVariables {
 public:
  HiddenPluginVariables() {
    for (const char* name : {"OPENIMAGEIO_OPTIONS", "OIIO_LIBRARY_PATH", "LD_LIBRARY_PATH"}) {
      if (const char* value = std::getenv(name)) {
        saved_.emplace_back(name, value);
        unsetenv(name);
      }
    }
  }
  ~HiddenPluginVariables() {
    for (const auto& [name, value] : saved_) setenv(name.c_str(), value.c_str(), 1);
  }
  HiddenPluginVariables(const HiddenPluginVariables&) = delete;
  HiddenPluginVariables& operator=(const HiddenPluginVariables&) = delete;

 private:
  std::vector<std::pair<std::string, std::string>> saved_;
};

// The module at path loaded (loadRtModule: checked for this build's id) with OpenImageIO's
// plugin variables hidden, and its interface prepared. Returns the reason it is not, or "".
std::string loadModule(const std::string& path, DecoderModule& module) {
  const HiddenPluginVariables hidden;
  std::string reason;
  void* handle = loadRtModule(path, RT_IMAGE_DECODER_BUILD_ID_SYMBOL, RT_BUILD_ID, reason);
  if (!handle) return reason;
  const auto prepare =
      reinterpret_cast<rt_prepare_fn>(dlsym(handle, RT_IMAGE_DECODER_PREPARE_SYMBOL));
  module.decode = reinterpret_cast<rt_decode_image_fn>(dlsym(handle, RT_IMAGE_DECODER_SYMBOL));
  if (!prepare || !module.decode) {
    module.decode = nullptr;
    return "it lacks " RT_IMAGE_DECODER_PREPARE_SYMBOL " or " RT_IMAGE_DECODER_SYMBOL;
  }
  if (prepare() != 0) {
    module.decode = nullptr;
    return "OpenImageIO offers no image reader";
  }
  return "";
}

const DecoderModule& decoderModule() {
  static DecoderModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string reason;
    const std::string path = rtModulePath(RT_OIIO_MODULE_NAME, reason);
    if (!path.empty()) reason = loadModule(path, module);
    if (reason.empty()) {
      moduleLoaded.store(true, std::memory_order_release);
      return;
    }
    module.error = "cannot load the image decoder module " +
                   (path.empty() ? std::string(RT_OIIO_MODULE_NAME) : path) + ": " + reason;
  });
  return module;
}

// What the module's allocate callback fills, and why it refused, if it did.
struct ModuleDecode {
  TextureImage image;
  std::string refusal;
};

// The module's allocate callback: the texels of the ModuleDecode that context points to, charged
// to the scene's texel budget first.
float* allocateTexels(void* context, int width, int height) noexcept {
  if (width <= 0 || height <= 0 || width > kMaxImageDimension || height > kMaxImageDimension)
    return nullptr;
  auto& decode = *static_cast<ModuleDecode*>(context);
  try {
    if (!chargeTexels("image", width, height, decode.refusal)) return nullptr;
    decode.image.texels.resize(size_t(width) * size_t(height));
  } catch (...) {
    return nullptr;
  }
  decode.image.width = width;
  decode.image.height = height;
  return reinterpret_cast<float*>(decode.image.texels.data());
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
  ModuleDecode decode;
  char message[1024] = "";
  if (module.decode(bytes.data(), bytes.size(), formatHint.c_str(), allocateTexels, &decode,
                    message, sizeof message) != 0) {
    error = !decode.refusal.empty() ? decode.refusal
            : message[0]            ? message
                                    : "the image decoder gave no reason";
    return std::nullopt;
  }
  TextureImage& image = decode.image;
  if (image.width <= 0 || image.texels.size() != size_t(image.width) * size_t(image.height)) {
    error = "the image decoder reported success without producing texels";
    return std::nullopt;
  }
  // Every value into [0, 1], NaN to 0: a float TIFF or EXR can hold anything, and a coverage
  // above 1 or below 0 would make k_t = 1 − α·(1 − t) leave [0, 1].
  const auto unit = [](float v) { return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; };
  for (glm::vec4& t : image.texels) {
    if (srgb) {
      t.r = image::srgbToLinearTabled(t.r);
      t.g = image::srgbToLinearTabled(t.g);
      t.b = image::srgbToLinearTabled(t.b);
    } else {
      t.r = unit(t.r);
      t.g = unit(t.g);
      t.b = unit(t.b);
    }
    t.a = unit(t.a);
  }
  return std::move(image);
}

}  // namespace

namespace {

std::optional<TextureImage> decodeLevel0(std::span<const unsigned char> bytes,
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

}  // namespace

std::optional<TextureImage> decodeImage(std::span<const unsigned char> bytes,
                                        const std::string& formatHint, bool srgb,
                                        std::string& error) {
  std::optional<TextureImage> image = decodeLevel0(bytes, formatHint, srgb, error);
  if (!image) return image;
  try {
    buildMipPyramid(*image);  // at most a third more than the budgeted level 0
  } catch (const std::bad_alloc&) {
    error = "no memory for the image's mip pyramid";
    return std::nullopt;
  }
  return image;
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
