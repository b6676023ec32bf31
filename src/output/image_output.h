// Writing a framebuffer to disk: 8-bit sRGB PNG or linear float/half OpenEXR, atomically.
#pragma once

#include <cstdint>
#include <filesystem>

#include "aov.h"
#include "framebuffer.h"
#include "output_target.h"

namespace rt {

struct ImageWriteOptions {
  bool exrHalf = false;  // EXR colour channels as HALF instead of FLOAT
  // EXR only: extra channels Z, N.X N.Y N.Z, albedo.R/G/B (FLOAT), id (UINT)
  const AovBuffers* aovs = nullptr;
  // EXR only: the threads compressing its chunks (OpenEXR's global pool, which the writer
  // resizes: only one thread of a process may write EXRs with more than one). 1: the calling
  // thread, no pool. The file's bytes are the same for any count: chunks are written in order.
  unsigned threads = 1;
};

enum class ImageFormat { Png, Exr };

// The format for a path's extension (.png, .exr, case-insensitive); InputError for anything else,
// so the CLI can reject a bad -o before rendering.
ImageFormat imageFormatFor(const std::filesystem::path& path);

// Writes as OutputTarget::write does: atomically for a file (a temporary file in the target's
// folder, then rename), so a failure leaves no partial file and never touches an existing file;
// in place for a stream. Creates missing parent folders. Throws std::runtime_error naming the
// path and the reason on I/O failure, InputError for an unsupported extension or a target
// OutputTarget::prepare refuses, std::invalid_argument for an inconsistent framebuffer (all
// three before anything is created).
void writeImage(const std::filesystem::path& path, const Framebuffer& image,
                const ImageWriteOptions& options = {});
// The same to a target prepared (checked) before the render.
void writeImage(const OutputTarget& target, const Framebuffer& image,
                const ImageWriteOptions& options = {});

// sRGB encoding of one linear channel value, clamped to [0,1], rounded to 8 bits.
// NaN encodes as 0, +inf as 255.
uint8_t encodeSrgb8(float linear);

// The same value from a table of the 255 linear values where the code steps up (each found by
// bisection over float bit patterns with encodeSrgb8 itself): equal to encodeSrgb8 for every
// float, since the curve is monotonic. The code below a float's top 16 bits is looked up, then
// the at most two steps within that bucket compared: no pow, and no branch on the value.
uint8_t encodeSrgb8Fast(float linear);

}  // namespace rt
