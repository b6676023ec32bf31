#include "image_decoder.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <link.h>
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
#include "modules/oiio_image_decoder.h"
#include "png_decoder.h"
#include "texel_budget.h"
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
// PREFIX/bin/rt. The module is the first of <folder>/lib/rt/NAME and <folder>/../lib/rt/NAME
// that exists (as any kind of file; lib/rt first, so that a build tree inside an install prefix
// uses its own): no other is tried, so a broken module is reported, never passed over.
std::string modulePath(std::string& error) {
  const fs::path folder = binaryFolder();
  if (folder.empty()) {
    error = "the folder of rt's binary is unknown";
    return "";
  }
  std::string tried;
  for (const fs::path& dir : {folder / "lib" / "rt", folder.parent_path() / "lib" / "rt"}) {
    const std::string path = (dir / RT_OIIO_MODULE_NAME).lexically_normal().string();
    struct stat status {};
    if (lstat(path.c_str(), &status) == 0) return path;
    tried += (tried.empty() ? "" : " nor ") + path;
  }
  error = "it is not installed: there is neither " + tried;
  return "";
}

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

// Whether the file's bytes are a shared object holding this build's id, read before anything of
// it is loaded: another build's module (or any other file) runs no code in rt. The module is about
// 60 KB; a sanitizer build's a few MB. Returns the reason it is not, or "".
std::string checkModuleBytes(int fd, off_t size) {
  constexpr off_t kMaxModuleBytes = off_t(64) << 20;
  if (size > kMaxModuleBytes) return "it is larger than any module of rt (over 64 MiB)";
  std::string bytes(size_t(size), '\0');
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = pread(fd, bytes.data() + done, bytes.size() - done, off_t(done));
    if (n <= 0) return std::string("cannot read it: ") + (n < 0 ? std::strerror(errno) : "short");
    done += size_t(n);
  }
  if (!bytes.starts_with("\177ELF")) return "it is not a shared object";
  if (bytes.find(std::string_view(RT_BUILD_ID, sizeof RT_BUILD_ID)) == std::string::npos)
    return "it is not this build's module (it does not hold the build id " RT_BUILD_ID
           "); install rt and its module together";
  return "";
}

// The module at path opened once and loaded from that descriptor (/proc/self/fd/N), so what was
// checked is what is loaded: a regular file (opened without blocking, so a FIFO of that name
// cannot stall rt), holding this build's id, then a shared object exporting that id and the
// interface's functions. Returns the reason it is not, or "".
std::string loadModule(const std::string& path, DecoderModule& module) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return std::string("cannot open it: ") + std::strerror(errno);
  struct stat status {};
  if (fstat(fd, &status) != 0 || !S_ISREG(status.st_mode)) {
    close(fd);
    return "it is not a regular file";
  }
  if (std::string reason = checkModuleBytes(fd, status.st_size); !reason.empty()) {
    close(fd);
    return reason;
  }
  const std::string byDescriptor = "/proc/self/fd/" + std::to_string(fd);
  void* handle = nullptr;
  rt_prepare_fn prepare = nullptr;
  {
    const HiddenPluginVariables hidden;
    // Never closed: OpenImageIO stays mapped until the process exits, and a module of another
    // build is left mapped rather than unloaded (its libraries may not unload cleanly).
    handle = dlopen(byDescriptor.c_str(), RTLD_NOW | RTLD_LOCAL);
    close(fd);
    if (!handle) {
      const char* message = dlerror();
      std::string reason = message ? message : "unknown reason";
      if (reason.starts_with(byDescriptor + ": ")) reason.erase(0, byDescriptor.size() + 2);
      return "it is not a loadable module (" + reason + ")";
    }
    const auto* id = static_cast<const char*>(dlsym(handle, RT_IMAGE_DECODER_BUILD_ID_SYMBOL));
    if (!id || std::strncmp(id, RT_BUILD_ID, sizeof RT_BUILD_ID) != 0)
      return "it is not this build's module (it exports no build id " RT_BUILD_ID
             "); install rt and its module together";
    prepare = reinterpret_cast<rt_prepare_fn>(dlsym(handle, RT_IMAGE_DECODER_PREPARE_SYMBOL));
    module.decode = reinterpret_cast<rt_decode_image_fn>(dlsym(handle, RT_IMAGE_DECODER_SYMBOL));
    if (!prepare || !module.decode) {
      module.decode = nullptr;
      return "it lacks " RT_IMAGE_DECODER_PREPARE_SYMBOL " or " RT_IMAGE_DECODER_SYMBOL;
    }
    if (prepare() != 0) {
      module.decode = nullptr;
      return "OpenImageIO offers no image reader";
    }
  }
  return "";
}

const DecoderModule& decoderModule() {
  static DecoderModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string reason;
    const std::string path = modulePath(reason);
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
  return std::move(image);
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
