// JPEG decoding with libjpeg-turbo, in process: gray, YCbCr (any subsampling), RGB, CMYK and
// YCCK (Adobe), baseline and progressive. The texels are the floats the OpenImageIO module gives
// for the same file: libjpeg's defaults as OpenImageIO 2.4's JPEG reader leaves them (islow DCT,
// fancy upsampling, block smoothing), and its conversion of CMYK to RGB.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "texture.h"

namespace rt::image {

// Whether bytes begin with a JPEG start-of-image marker and the next marker's FF (FF D8 FF).
bool hasJpegSignature(std::span<const unsigned char> bytes);

// Decodes a JPEG to RGBA texels (alpha 1), the colour channels converted from sRGB when srgb is
// set. On failure (corrupt or truncated data, a size over kMaxImageDimension, a colour space
// other than the ones above, no memory) returns nullopt with the reason in error; the size is
// checked from the header, before the texels are allocated. Thread-safe.
std::optional<TextureImage> decodeJpeg(std::span<const unsigned char> bytes, bool srgb,
                                       std::string& error);

}  // namespace rt::image
