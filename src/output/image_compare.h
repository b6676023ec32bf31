// Reading an OpenEXR image back and comparing two framebuffers: regression references and
// `rt render --compare`.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "framebuffer.h"

namespace rt {

// The largest data window side readExr accepts.
inline constexpr int kMaxExrSide = 32768;

// Reads a single-part scanline or tiled EXR's R, G and B channels (FLOAT, HALF or UINT, any
// compression) into a framebuffer the size of the data window, row 0 at its top. Throws
// InputError naming the file for a missing or unreadable file, a file that is not EXR, a damaged
// or truncated one, a multi-part or deep one, one without full-resolution R, G and B channels, or
// a data window outside 1..kMaxExrSide on either side. The header is checked against the file's
// size and these limits before anything is allocated for the pixels.
Framebuffer readExr(const std::filesystem::path& file);

struct ImageComparison {
  double rmse = 0;    // over all pixels and the three channels
  double maxAbs = 0;  // largest |a − b| over pixels and channels
  // fraction of pixels whose largest channel difference exceeds the tolerance
  double fractionOver = 0;
  size_t pixelsOver = 0;
  // where maxAbs first occurs (row-major); −1 when the images are equal
  int worstX = -1, worstY = -1;
};

// Compares two framebuffers of equal size; std::invalid_argument for a size mismatch (the caller
// turns it into a message) or a tolerance that is negative or not finite. NaN in either image
// counts as an infinite difference; equal values (including equal infinities) differ by 0.
ImageComparison compareImages(const Framebuffer& image, const Framebuffer& reference,
                              double tolerance);

// One line for the user:
// "compare REF: RMSE 1.2e-05, max |Δ| 3.4e-04 at (12, 40), 0.01% of pixels (1) over 1e-03".
std::string describe(const ImageComparison& c, const std::string& referenceName, double tolerance);

}  // namespace rt
