// PNG decoding with libpng, in process: every colour type and bit depth, palettes with and
// without tRNS, interlaced images. The texels are the floats the OpenImageIO module gives for the
// same file (OpenImageIO 2.4's PNG reader: palette, low bit depths and tRNS expanded, gAMA, sRGB
// and iCCP read as metadata only, no gamma applied, alpha kept straight).
#pragma once

#include <optional>
#include <span>
#include <string>

#include "texture.h"

namespace rt::image {

// Whether bytes begin with PNG's 8-byte signature.
bool hasPngSignature(std::span<const unsigned char> bytes);

// Decodes a PNG to RGBA texels, the colour channels converted from sRGB when srgb is set. On
// failure (corrupt, truncated, a size over kMaxImageDimension, no memory) returns nullopt with
// the reason in error; the size is checked from the header, before the texels are allocated.
// Thread-safe.
std::optional<TextureImage> decodePng(std::span<const unsigned char> bytes, bool srgb,
                                      std::string& error);

}  // namespace rt::image
