// OpenImageIO behind the C interface of oiio_image_decoder.h: one in-memory image decoded into
// caller-owned float RGBA. Built as a module of its own so only processes that decode an image
// load OpenImageIO.
#include "oiio_image_decoder.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#ifndef RT_BUILD_ID
#error "RT_BUILD_ID must give the build's id"
#endif

static_assert(std::is_same_v<decltype(&rt_oiio_decode_image_v1), rt_decode_image_fn>,
              "the exported function and its pointer type must agree");
static_assert(std::is_same_v<decltype(&rt_oiio_prepare_v1), rt_prepare_fn>,
              "the exported function and its pointer type must agree");

extern "C" __attribute__((visibility("default"))) const char rt_oiio_build_id[] = RT_BUILD_ID;

namespace {

using OIIO::Filesystem::IOMemReader;

// The extension a format hint names, lower-case; "" when it names none or holds anything but
// letters and digits (a hint is never used as a path).
std::string extensionOf(const char* hint) {
  if (!hint) return "";
  std::string_view s(hint);
  if (const size_t dot = s.rfind('.'); dot != std::string_view::npos) s.remove_prefix(dot + 1);
  if (s.empty() || s.size() > 16) return "";
  std::string ext;
  for (const char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) return "";
    ext += char(std::tolower(static_cast<unsigned char>(c)));
  }
  return ext;
}

// The name of the format OpenImageIO reads for an extension or a format name ("jpg" → "jpeg"),
// from its own tables; "" for none. Only names known to read are passed to ImageInput::create,
// which for any other name would go looking for a file of that name.
std::string readableFormat(const std::string& extension) {
  const std::string readable = OIIO::get_string_attribute("input_format_list");
  const auto isReadable = [&](std::string_view name) {
    for (const std::string_view f : OIIO::Strutil::splitsv(readable, ","))
      if (f == name) return true;
    return false;
  };
  // "openexr:exr,sxr,mxr;tiff:tif,tiff,...;jpeg:jpg,jpe,jpeg,..."
  const std::string table = OIIO::get_string_attribute("extension_list");
  for (const std::string_view entry : OIIO::Strutil::splitsv(table, ";")) {
    const size_t colon = entry.find(':');
    const std::string_view name = entry.substr(0, colon);
    bool match = name == extension;
    if (colon != std::string_view::npos)
      for (const std::string_view e : OIIO::Strutil::splitsv(entry.substr(colon + 1), ","))
        match = match || e == extension;
    if (match && isReadable(name)) return std::string(name);
  }
  return "";
}

// The reader of a known format opened on the proxy's bytes, or null with the reason. Readers
// that cannot read from an IOProxy are never opened: they would read a file of the name given.
std::unique_ptr<OIIO::ImageInput> openWith(const std::string& format, IOMemReader& proxy,
                                           std::string& reason) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format);
  if (!in) {
    OIIO::geterror();  // clear the global message; ours says it better
    reason = "no " + format + " reader";
    return nullptr;
  }
  if (!in->supports("ioproxy") || in->supports("procedural")) {
    reason = format + ": this reader cannot read from memory";
    return nullptr;
  }
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // PNG's alpha is straight; keep it so
  proxy.seek(0);
  OIIO::ImageSpec spec;
  if (!in->set_ioproxy(&proxy) || !in->open("in-memory." + format, spec, config)) {
    const std::string why = in->geterror();
    reason = format + ": " + (why.empty() ? std::string("not readable") : why);
    return nullptr;
  }
  return in;
}

// The hinted reader first, then every other one in OpenImageIO's order.
std::unique_ptr<OIIO::ImageInput> openImage(const std::string& hintExtension, IOMemReader& proxy,
                                            std::string& error) {
  const std::string hinted = hintExtension.empty() ? "" : readableFormat(hintExtension);
  std::string hintedError;
  if (!hinted.empty())
    if (std::unique_ptr<OIIO::ImageInput> in = openWith(hinted, proxy, hintedError)) return in;
  const std::string formats = OIIO::get_string_attribute("input_format_list");
  for (const std::string_view name : OIIO::Strutil::splitsv(formats, ",")) {
    if (name == hinted) continue;
    std::string ignored;
    if (std::unique_ptr<OIIO::ImageInput> in = openWith(std::string(name), proxy, ignored))
      return in;
  }
  // The hinted reader's complaint is the most specific one there is.
  if (!hinted.empty())
    error = hintedError + "; no other reader recognises the data either";
  else if (!hintExtension.empty())
    error = "'" + hintExtension +
            "' names no format OpenImageIO reads, and no reader recognises the data";
  else
    error = "no reader recognises the data";
  return nullptr;
}

void expandToRgba(float* texels, size_t count, int channels) {
  for (float* p = texels; p != texels + 4 * count; p += 4) {
    switch (channels) {
      case 1:
        p[1] = p[2] = p[0];
        p[3] = 1.0f;
        break;
      case 2:
        p[3] = p[1];
        p[1] = p[2] = p[0];
        break;
      case 3: p[3] = 1.0f; break;
      default: break;
    }
  }
}

std::string decode(const unsigned char* bytes, size_t size, const char* formatHint,
                   rt_image_allocate_fn allocate, void* context) {
  if (!bytes || size == 0) return "no image data";
  IOMemReader proxy(bytes, size);
  std::string error;
  std::unique_ptr<OIIO::ImageInput> in = openImage(extensionOf(formatHint), proxy, error);
  if (!in) return error;

  // Everything about the size is checked on the header alone, before a pixel is read.
  const OIIO::ImageSpec& spec = in->spec();
  const std::string format = in->format_name();
  if (spec.deep) return format + ": deep images are not supported";
  if (spec.depth != 1) return format + ": volume images are not supported";
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    return format + ": the header describes an empty image";
  constexpr int kMax = RT_IMAGE_DECODER_MAX_DIMENSION;
  if (spec.width > kMax || spec.height > kMax)
    return format + ": the image is " + std::to_string(spec.width) + " x " +
           std::to_string(spec.height) + " pixels; the largest accepted is " +
           std::to_string(kMax) + " x " + std::to_string(kMax);
  size_t bytesAllChannels = 0;  // what OpenImageIO may buffer while reading every channel
  if (__builtin_mul_overflow(size_t(spec.width) * size_t(spec.height), size_t(spec.nchannels),
                             &bytesAllChannels) ||
      __builtin_mul_overflow(bytesAllChannels, sizeof(float), &bytesAllChannels))
    return format + ": " + std::to_string(spec.nchannels) + " channels overflow the image size";

  float* texels = allocate(context, spec.width, spec.height);
  if (!texels)
    return format + ": no memory for " + std::to_string(spec.width) + " x " +
           std::to_string(spec.height) + " texels";
  const int channels = std::min(spec.nchannels, 4);
  const OIIO::stride_t xstride = 4 * sizeof(float);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeFloat, texels, xstride, xstride * spec.width)) {
    std::string reason = in->geterror();
    return format + ": " + (reason.empty() ? std::string("cannot read the pixels") : reason);
  }
  expandToRgba(texels, size_t(spec.width) * size_t(spec.height), channels);
  return "";
}

void copyMessage(const char* message, char* error, size_t capacity) noexcept {
  if (!error || capacity == 0) return;
  const size_t n = std::min(std::strlen(message), capacity - 1);
  std::memcpy(error, message, n);
  error[n] = '\0';
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int rt_oiio_decode_image_v1(
    const unsigned char* bytes, size_t size, const char* format_hint, rt_image_allocate_fn allocate,
    void* context, char* error, size_t error_capacity) {
  // Nothing may unwind into the caller, which may not even be C++.
  try {
    const std::string message = decode(bytes, size, format_hint, allocate, context);
    OIIO::geterror();  // no message left pending in OpenImageIO for a later call to report
    if (message.empty()) return 0;
    copyMessage(message.c_str(), error, error_capacity);
  } catch (const std::exception& e) {
    copyMessage(e.what(), error, error_capacity);
  } catch (...) {
    copyMessage("unknown exception in OpenImageIO", error, error_capacity);
  }
  return 1;
}

extern "C" __attribute__((visibility("default"))) int rt_oiio_prepare_v1(void) {
  try {
    OIIO::attribute("plugin_searchpath", "");
    OIIO::attribute("debug", 0);
    // The catalogue is built on first use, with the search path as it is then: now, empty.
    const std::string readers = OIIO::get_string_attribute("input_format_list");
    OIIO::geterror();
    return readers.empty() ? 1 : 0;
  } catch (...) {
    return 1;
  }
}
