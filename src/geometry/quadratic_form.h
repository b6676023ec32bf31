// Which formula a ray/quadric routine solves its quadratic with.
#pragma once

#include "enum_names.h"

namespace rt {

// Stable: the cancellation-free form of Ray Tracing Gems ch. 7 (discriminant from the
// closest-approach vector, one root from q and the other from c/q). Naive: the textbook
// t = (−b ∓ √(b² − 4ac)) / 2a, kept for comparison; b² and 4ac nearly cancel when the quadric is
// small against its distance from the ray's origin, and so does −b with √disc for the near root.
enum class QuadraticForm { Stable, Naive };
inline constexpr EnumName<QuadraticForm> kQuadraticFormNames[] = {{"stable", QuadraticForm::Stable},
                                                                  {"naive", QuadraticForm::Naive}};

// Which form of the quadratic the sphere and the cylinder side are solved with (`--sphere-test`,
// `--cylinder-test`), in every backend.
struct QuadraticForms {
  QuadraticForm sphere = QuadraticForm::Stable;
  QuadraticForm cylinder = QuadraticForm::Stable;
};

}  // namespace rt
