// Every key the JSON scene reader accepts (and every value of "type"), by where it may stand: the
// reader checks each object against these lists, and a test checks that docs/scene-format.md names
// every one.
#pragma once

#include <span>
#include <string_view>

namespace rt::scene_keys {

inline constexpr std::string_view kTop[] = {"image",     "camera", "render",
                                            "materials", "lights", "objects"};
inline constexpr std::string_view kImage[] = {"width", "height",       "aa",
                                              "spp",   "aa_threshold", "aa_depth"};
inline constexpr std::string_view kCamera[] = {"from", "to", "up", "fov_y", "projection", "height"};
inline constexpr std::string_view kRender[] = {"max_depth",     "min_weight", "ray_budget",
                                               "ambient",       "background", "specular_model",
                                               "texture_filter"};
inline constexpr std::string_view kMaterial[] = {
    "diffuse",  "ambient", "specular", "shininess", "emission",          "reflect",
    "transmit", "ior",     "fresnel",  "checker",   "attenuation_color", "attenuation_distance",
    "texture"};
inline constexpr std::string_view kChecker[] = {"color", "size"};
inline constexpr std::string_view kTexture[] = {"file", "scale", "filter"};
inline constexpr std::string_view kPointLight[] = {"type", "position", "color", "intensity",
                                                   "attenuation"};
inline constexpr std::string_view kSpotLight[] = {"type",        "position",   "direction",
                                                  "color",       "intensity",  "attenuation",
                                                  "inner_angle", "outer_angle"};
inline constexpr std::string_view kDirectionalLight[] = {"type", "direction", "color", "intensity"};
inline constexpr std::string_view kSphere[] = {"type", "center", "radius", "material", "transform"};
inline constexpr std::string_view kCylinder[] = {"type", "base",     "top",      "radius",
                                                 "caps", "material", "transform"};
inline constexpr std::string_view kBox[] = {"type", "min", "max", "material", "transform"};
inline constexpr std::string_view kPlane[] = {"type", "point", "normal", "material", "transform"};
inline constexpr std::string_view kTriangles[] = {"type",     "vertices",  "indices",
                                                  "material", "transform", "uvs"};
inline constexpr std::string_view kMesh[] = {"type", "file", "material", "transform"};
inline constexpr std::string_view kTransformStep[] = {"translate", "rotate", "scale", "matrix"};
// The values of "type".
inline constexpr std::string_view kLightTypes[] = {"point", "directional", "spot"};
inline constexpr std::string_view kObjectTypes[] = {"sphere", "cylinder",  "box",
                                                    "plane",  "triangles", "mesh"};

struct KeyList {
  std::string_view where;  // as docs/scene-format.md's sections name it
  std::span<const std::string_view> keys;
};

// Every list, for the docs test.
inline constexpr KeyList kAll[] = {{"top level", kTop},
                                   {"image", kImage},
                                   {"camera", kCamera},
                                   {"render", kRender},
                                   {"material", kMaterial},
                                   {"checker", kChecker},
                                   {"texture", kTexture},
                                   {"point light", kPointLight},
                                   {"spot light", kSpotLight},
                                   {"directional light", kDirectionalLight},
                                   {"sphere", kSphere},
                                   {"cylinder", kCylinder},
                                   {"box", kBox},
                                   {"plane", kPlane},
                                   {"triangles", kTriangles},
                                   {"mesh", kMesh},
                                   {"transform step", kTransformStep},
                                   {"light type", kLightTypes},
                                   {"object type", kObjectTypes}};

}  // namespace rt::scene_keys
