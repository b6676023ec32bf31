// Decoding texture images held in memory. PNG (libpng) and JPEG (libjpeg-turbo), glTF's two
// formats, are decoded in process; every other format by OpenImageIO in a module of its own
// (librt_oiio.so, beside the rt executable), opened with dlopen on the first such image: a
// process that decodes only PNGs and JPEGs never loads OpenImageIO and its libraries. Both paths
// give the same texels for a PNG or a JPEG (tests/image_decoder_paths_test.cpp compares them).
#pragma once

#include <optional>
#include <span>
#include <string>

#include "texture.h"

namespace rt {

// The largest width and the largest height decodeImage accepts; larger images are refused from
// their header, before anything is allocated for them.
inline constexpr int kMaxImageDimension = 16384;

// Decodes an encoded image to float RGBA, row 0 at the top. An 8-bit sample c reads as c / 255,
// a 16-bit one as c / 65535 (as OpenImageIO computes them: within one ulp, exact for 0, powers
// of two and the maximum); gray expands to R = G = B, a missing alpha reads as 1. With srgb,
// the colour channels are decoded from sRGB to linear (glTF's baseColor and emissive textures);
// alpha is linear either way. PNG and JPEG are recognised by their signatures, whatever the hint;
// for other data, formatHint is a file name or extension choosing the module's reader tried first
// (imageFormatHint makes one for glTF); other readers are tried if it fails or is empty.
// On failure returns nullopt and sets error to the reason: unreadable, truncated or oversized
// data, a scene's texel budget exceeded (texel_budget.h), or a decoder module that cannot be
// loaded (naming the path). Thread-safe, but the call that loads the module hides OpenImageIO's
// plugin variables (OPENIMAGEIO_OPTIONS, OIIO_LIBRARY_PATH, LD_LIBRARY_PATH) from the process's
// environment while it does: no other thread may read the environment meanwhile. The image comes
// with its mip pyramid (scene/mip_pyramid.h), a third more texels at most.
std::optional<TextureImage> decodeImage(std::span<const unsigned char> bytes,
                                        const std::string& formatHint, bool srgb,
                                        std::string& error);

// The format hint for a glTF image: from its mimeType ("image/png" → ".png", "image/jpeg" →
// ".jpg", "image/webp" → ".webp"), else from a data URI's media type, else from the extension
// of the URI's last path segment; "" when there is none.
std::string imageFormatHint(const std::string& mimeType, const std::string& uri);

// Whether this process has loaded the decoder module (done by the first decodeImage of data that
// is neither PNG nor JPEG).
bool imageDecoderLoaded();

}  // namespace rt
