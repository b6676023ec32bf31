// Reads an object's `transform`: a list of translate / rotate / scale / matrix steps, applied in
// order.
#pragma once

#include <glm/mat4x4.hpp>

#include "json_reader.h"

namespace rt {

// worldFromObject for the list (the identity when absent). Throws InputError naming the step
// for a malformed step, a zero rotation axis or scale, a non-affine or singular matrix.
glm::dmat4 readTransform(const JsonValue& object);

}  // namespace rt
