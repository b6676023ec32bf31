// One entry of a JSON scene's "materials" and "lights" sections, read with its range rules; each
// error is the member's located message.
#pragma once

#include "json_reader.h"
#include "scene.h"

namespace rt {

// A material entry (docs/scene-format.md, Materials).
Material readMaterial(const JsonValue& entry);

// A light entry, appended to scene.lights; positions are taken relative to scene.origin.
void readLight(const JsonValue& entry, Scene& scene);

}  // namespace rt
