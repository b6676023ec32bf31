#include "image_output.h"

#include <png.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfOutputFile.h>
#include <half.h>

#include "input_error.h"

namespace rt {

namespace fs = std::filesystem;

// The EXR slices point straight into the pixel array, which needs tightly packed RGB floats.
static_assert(sizeof(Color) == 3 * sizeof(float));

ImageFormat imageFormatFor(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".exr") return ImageFormat::Exr;
  throw InputError("unsupported output format for '" + path.string() +
                   "': the extension must be .png or .exr");
}

uint8_t encodeSrgb8(float linear) {
  // NaN fails every comparison, so test for it first; infinities fall into the clamps.
  if (std::isnan(linear) || linear <= 0.0f) return 0;
  if (linear >= 1.0f) return 255;
  // Double precision so values near a rounding boundary encode the same as the exact curve.
  const double x = linear;
  const double v = x < 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return uint8_t(std::clamp(std::floor(v * 255.0 + 0.5), 0.0, 255.0));
}

namespace {

// thresholds[k] is the smallest positive float that encodes to k + 1 or more.
struct SrgbSteps {
  std::array<float, 255> thresholds;
  SrgbSteps() {
    for (int k = 0; k < 255; ++k) {
      // Positive floats order as their bit patterns: bisect on those, between 0 and 1.
      uint32_t lo = 0, hi = 0x3f800000u;  // encode(lo) <= k < encode(hi)
      while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        float f;
        std::memcpy(&f, &mid, sizeof f);
        (encodeSrgb8(f) > k ? hi : lo) = mid;
      }
      std::memcpy(&thresholds[size_t(k)], &hi, sizeof(float));
    }
  }
};

}  // namespace

uint8_t encodeSrgb8Fast(float linear) {
  static const SrgbSteps steps;
  if (std::isnan(linear) || linear <= 0.0f) return 0;
  if (linear >= 1.0f) return 255;
  return uint8_t(std::upper_bound(steps.thresholds.begin(), steps.thresholds.end(), linear) -
                 steps.thresholds.begin());
}

namespace {

// A file descriptor with a position and the first errno of a failed write, so a short write
// (full disk, file size limit) is detected even where the library swallows the exception.
struct FdSink {
  int fd = -1;
  int error = 0;
};

bool sinkWrite(FdSink* sink, const void* data, size_t size) noexcept {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(sink->fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (sink->error == 0) sink->error = errno;
      return false;
    }
    if (n == 0) {  // no progress and no errno: treat as a full device
      if (sink->error == 0) sink->error = ENOSPC;
      return false;
    }
    p += n;
    size -= size_t(n);
  }
  return true;
}

// ---- PNG ----
// Everything libpng touches lives in these C-style functions with only trivially destructible
// locals, because libpng reports errors by longjmp.

struct PngErrorState {
  char message[256];
};

void pngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // warnings do not make the file wrong

void pngWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<FdSink*>(png_get_io_ptr(png));
  if (!sinkWrite(sink, data, length)) png_error(png, "write failed");
}

void pngFlush(png_structp) {}  // the sink is unbuffered

struct PngHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
};

// Encodes 8-bit RGB rows; returns false with state->message set on any libpng error.
bool writePngRows(FdSink* sink, png_bytep* rows, png_uint_32 width, png_uint_32 height,
                  PngErrorState* state, PngHandles* h) {
  h->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, pngError, pngWarning);
  if (!h->png) {
    std::snprintf(state->message, sizeof state->message, "cannot create the PNG writer");
    return false;
  }
  h->info = png_create_info_struct(h->png);
  if (!h->info) {
    std::snprintf(state->message, sizeof state->message, "cannot create the PNG info");
    return false;
  }
  if (setjmp(png_jmpbuf(h->png))) return false;
  png_set_write_fn(h->png, sink, pngWrite, pngFlush);
  png_set_IHDR(h->png, h->info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(h->png, h->info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(h->png, h->info);
  png_write_image(h->png, rows);
  png_write_end(h->png, nullptr);
  return true;
}

void writePng(FdSink& sink, const Framebuffer& image) {
  const size_t w = size_t(image.width), h = size_t(image.height);
  std::vector<uint8_t> bytes(w * h * 3);
  for (size_t i = 0; i < w * h; ++i) {
    const Color& c = image.pixels[i];
    bytes[3 * i + 0] = encodeSrgb8Fast(c.r);
    bytes[3 * i + 1] = encodeSrgb8Fast(c.g);
    bytes[3 * i + 2] = encodeSrgb8Fast(c.b);
  }
  std::vector<png_bytep> rows(h);
  for (size_t y = 0; y < h; ++y) rows[y] = bytes.data() + y * w * 3;

  PngErrorState state{};
  PngHandles handles;
  const bool ok =
      writePngRows(&sink, rows.data(), png_uint_32(w), png_uint_32(h), &state, &handles);
  png_destroy_write_struct(&handles.png, &handles.info);
  if (!ok) throw std::runtime_error(state.message);
}

// ---- OpenEXR ----

class FdOStream : public Imf::OStream {
 public:
  FdOStream(FdSink& sink, const std::string& name) : Imf::OStream(name.c_str()), sink_(sink) {}

  void write(const char c[], int n) override {
    if (n < 0 || !sinkWrite(&sink_, c, size_t(n))) throw Iex::IoExc("write failed");
  }
  uint64_t tellp() override {
    const off_t pos = ::lseek(sink_.fd, 0, SEEK_CUR);
    if (pos < 0) fail();
    return uint64_t(pos);
  }
  void seekp(uint64_t pos) override {
    if (::lseek(sink_.fd, off_t(pos), SEEK_SET) < 0) fail();
  }

 private:
  [[noreturn]] void fail() {
    if (sink_.error == 0) sink_.error = errno;
    throw Iex::IoExc("seek failed");
  }
  FdSink& sink_;
};

// The selected first-hit channels, read in place from the AOV pixels (OpenEXR sorts channels by
// name).
void addAovChannels(const AovBuffers& aovs, Imf::Header& header, Imf::FrameBuffer& fb) {
  char* base = const_cast<char*>(reinterpret_cast<const char*>(aovs.pixels.data()));
  const size_t xs = sizeof(PixelAov), ys = xs * size_t(aovs.width);
  const auto add = [&](const char* name, Imf::PixelType type, size_t offset) {
    header.channels().insert(name, Imf::Channel(type));
    fb.insert(name, Imf::Slice(type, base + offset, xs, ys));
  };
  if (aovs.selection.z) add("Z", Imf::FLOAT, offsetof(PixelAov, z));
  if (aovs.selection.normal) {
    add("N.X", Imf::FLOAT, offsetof(PixelAov, normal) + 0 * sizeof(float));
    add("N.Y", Imf::FLOAT, offsetof(PixelAov, normal) + 1 * sizeof(float));
    add("N.Z", Imf::FLOAT, offsetof(PixelAov, normal) + 2 * sizeof(float));
  }
  if (aovs.selection.albedo) {
    add("albedo.R", Imf::FLOAT, offsetof(PixelAov, albedo) + 0 * sizeof(float));
    add("albedo.G", Imf::FLOAT, offsetof(PixelAov, albedo) + 1 * sizeof(float));
    add("albedo.B", Imf::FLOAT, offsetof(PixelAov, albedo) + 2 * sizeof(float));
  }
  if (aovs.selection.id) add("id", Imf::UINT, offsetof(PixelAov, id));
}

void writeExr(FdSink& sink, const std::string& name, const Framebuffer& image, bool half,
              const AovBuffers* aovs) {
  const int w = image.width, h = image.height;
  // The default header holds only the required attributes: no capture date or other timestamp.
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  header.channels().insert("R", Imf::Channel(type));
  header.channels().insert("G", Imf::Channel(type));
  header.channels().insert("B", Imf::Channel(type));

  Imf::FrameBuffer fb;
  std::vector<::half> halves;
  if (half) {
    halves.resize(image.pixels.size() * 3);
    for (size_t i = 0; i < image.pixels.size(); ++i)
      for (int c = 0; c < 3; ++c) halves[3 * i + size_t(c)] = ::half(image.pixels[i][c]);
    char* base = reinterpret_cast<char*>(halves.data());
    const size_t xs = 3 * sizeof(::half), ys = xs * size_t(w);
    fb.insert("R", Imf::Slice(Imf::HALF, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::HALF, base + sizeof(::half), xs, ys));
    fb.insert("B", Imf::Slice(Imf::HALF, base + 2 * sizeof(::half), xs, ys));
  } else {
    // OpenEXR's Slice takes a non-const pointer but only reads from it when writing.
    char* base = const_cast<char*>(reinterpret_cast<const char*>(image.pixels.data()));
    const size_t xs = sizeof(Color), ys = xs * size_t(w);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
  }

  if (aovs) addAovChannels(*aovs, header, fb);

  FdOStream stream(sink, name);
  // The destructor writes the line offset table and swallows errors; sink.error catches those.
  Imf::OutputFile file(stream, header);
  file.setFrameBuffer(fb);
  file.writePixels(h);
}

// ---- temporary file ----

mode_t currentUmask() {
  // /proc avoids umask()'s set-and-restore, which races with threads creating files.
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) return mode_t(std::stoul(line.substr(6), nullptr, 8));
  }
  const mode_t mask = ::umask(022);
  ::umask(mask);
  return mask;
}

std::string errnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

// Temporary files being written, so SIGINT, SIGTERM or SIGHUP can unlink them before the
// process dies: an interrupted render leaves nothing behind. Fixed slots: the handler may only
// make async-signal-safe calls.
class InterruptCleanup {
 public:
  static constexpr int kSlots = 8;
  static constexpr size_t kPathMax = 4096;

  // Creates the file from the mkstemp template and registers it with the signals blocked, so no
  // signal can land between the two and leave the file behind.
  static int createAndRegister(std::vector<char>& pathTemplate, int& slot) {
    installOnce();
    sigset_t block, previous;
    sigemptyset(&block);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
    pthread_sigmask(SIG_BLOCK, &block, &previous);
    const int fd = ::mkstemp(pathTemplate.data());
    const int saved = errno;
    slot = fd >= 0 ? add(pathTemplate.data()) : -1;
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    errno = saved;
    return fd;
  }

  static void remove(int slot) {
    if (slot < 0) return;
    active_[slot].store(false);
    claimed_[slot].store(false);
  }

 private:
  static int add(const std::string& path) {
    if (path.size() >= kPathMax) return -1;
    for (int i = 0; i < kSlots; ++i) {
      bool expected = false;
      if (!claimed_[i].compare_exchange_strong(expected, true)) continue;
      std::memcpy(paths_[i], path.c_str(), path.size() + 1);
      active_[i].store(true);
      return i;
    }
    return -1;  // all slots busy: the file is still removed on every non-signal exit
  }

  static void installOnce() {
    static const bool installed = [] {
      for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction previous {};
        // nohup
        if (::sigaction(sig, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN) continue;
        struct sigaction action {};
        action.sa_handler = onSignal;
        sigemptyset(&action.sa_mask);
        action.sa_flags = SA_RESETHAND;  // the re-raised signal takes its default action
        ::sigaction(sig, &action, nullptr);
      }
      return true;
    }();
    (void)installed;
  }

  static void onSignal(int sig) {
    for (int i = 0; i < kSlots; ++i)
      if (active_[i].load()) ::unlink(paths_[i]);
    ::raise(sig);
  }

  static inline std::atomic<bool> claimed_[kSlots] = {};
  static inline std::atomic<bool> active_[kSlots] = {};
  static inline char paths_[kSlots][kPathMax] = {};
};

// Owns the temporary file until commit(): closes and unlinks it on every early exit.
class TempFile {
 public:
  explicit TempFile(std::string path_template) : path_(std::move(path_template)) {
    std::vector<char> buf(path_.begin(), path_.end());
    buf.push_back('\0');
    fd_ = InterruptCleanup::createAndRegister(buf, cleanupSlot_);
    if (fd_ < 0) throw std::runtime_error("cannot create a temporary file: " + errnoText(errno));
    path_ = buf.data();
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(path_.c_str());
    InterruptCleanup::remove(cleanupSlot_);
  }

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

  // Flushes to disk and closes, reporting the errors a full or failing disk gives only here.
  void finish() {
    if (::fsync(fd_) != 0) throw std::runtime_error("cannot flush to disk: " + errnoText(errno));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw std::runtime_error("cannot close: " + errnoText(errno));
  }
  void commitTo(const fs::path& target) {
    if (std::rename(path_.c_str(), target.c_str()) != 0)
      throw std::runtime_error("cannot rename the temporary file into place: " + errnoText(errno));
    committed_ = true;
    InterruptCleanup::remove(cleanupSlot_);
    cleanupSlot_ = -1;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool committed_ = false;
  int cleanupSlot_ = -1;
};

}  // namespace

void writeImage(const fs::path& path, const Framebuffer& image, const ImageWriteOptions& options) {
  const ImageFormat format = imageFormatFor(path);
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height))
    throw std::invalid_argument("cannot write " + path.string() + ": framebuffer is " +
                                std::to_string(image.width) + "x" + std::to_string(image.height) +
                                " but holds " + std::to_string(image.pixels.size()) + " pixels");
  if (options.aovs && options.aovs->selection.any() &&
      (options.aovs->width != image.width || options.aovs->height != image.height ||
       options.aovs->pixels.size() != image.pixels.size()))
    throw std::invalid_argument("cannot write " + path.string() +
                                ": AOV buffers do not match the image size");
  if (path.filename().empty())
    throw std::runtime_error("cannot write " + path.string() + ": the path names no file");

  try {
    const fs::path dir = path.parent_path();
    if (!dir.empty()) {
      std::error_code ec;
      fs::create_directories(dir, ec);
      if (ec)
        throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
    }
    const std::string name = "." + path.filename().string() + ".tmp-XXXXXX";
    TempFile tmp(dir.empty() ? name : (dir / name).string());
    // mkstemp creates 0600; give the image the permissions an ordinary new file would get.
    if (::fchmod(tmp.fd(), 0644 & ~currentUmask()) != 0)
      throw std::runtime_error("cannot set permissions: " + errnoText(errno));

    FdSink sink{tmp.fd(), 0};
    try {
      if (format == ImageFormat::Png)
        writePng(sink, image);
      else
        writeExr(sink, tmp.path(), image, options.exrHalf, options.aovs);
    } catch (const std::exception&) {
      if (sink.error != 0) throw std::runtime_error(errnoText(sink.error));
      throw;
    }
    if (sink.error != 0) throw std::runtime_error(errnoText(sink.error));
    tmp.finish();
    tmp.commitTo(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + path.string() + ": " + e.what());
  }
}

}  // namespace rt
