// Stability cases S4 and S12: whole renders under translation and scale. S4 moves a scene (every
// object, light and the camera) by 0 … 1e5 and instruments the rays each camera hit spawns: a
// shadow or reflection ray whose first hit is the primitive it left is a self-hit. The images are
// compared with the untranslated one, and a contact shadow's core must stay dark. S12 scales a
// scene about the origin (lights unattenuated over the new distances, checkers in object space)
// and compares with the unit-scale image. Both run every ray offset the integrator offers.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/vec3.hpp>

#include <unistd.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "camera.h"
#include "embree_intersector.h"
#include "float_error.h"
#include "image_output.h"
#include "integrator.h"
#include "renderer.h"
#include "scene.h"
#include "scene_loader.h"
#include "shape_kinds.h"
#include "spawn_ray.h"
#include "stability_case.h"
#include "surface_interaction.h"

namespace rt::stability {
namespace {

struct OffsetMethod {
  const char* name;
  RayOffset offset;
};
constexpr OffsetMethod kMethods[] = {{"error-bound", RayOffset::ErrorBound},
                                     {"epsilon=1e-4", RayOffset::Epsilon},
                                     {"ulp256", RayOffset::Ulp256}};
constexpr float kEpsilon = 1e-4f;

std::string decade(double value) {
  if (value == 0) return "0";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "1e%d", int(std::lround(std::log10(value))));
  return buffer;
}

// The integrator's settings for spawning rays by `method`.
WhittedSettings offsetBy(RayOffset method) {
  WhittedSettings settings;
  settings.rayOffset = method;
  settings.rayEpsilon = kEpsilon;
  return settings;
}

// A matte sphere of radius 1 resting on a checkered floor at y = 0, one unattenuated point light
// up and to the side: the sphere's contact shadow has a core many pixels wide. No ambient, so
// shadowed floor is exactly black.
Scene contactScene(int width, int height) {
  Scene s;
  s.name = "contact";
  s.image.width = width;
  s.image.height = height;
  s.render.background = Color(0.2f, 0.3f, 0.5f);
  s.camera.from = glm::vec3(0, 1.5f, 5);
  s.camera.to = glm::vec3(0, 0.5f, 0);
  s.camera.fovY = 45.0f;
  s.materials.assign(1, Material{});
  s.materialNames.assign(1, "default");
  Material floor;
  floor.diffuse = Color(0.8f);
  floor.checker = Checker{Color(0.3f, 0.5f, 0.3f), 1.0f};
  s.materials.push_back(floor);
  s.materialNames.push_back("floor");
  Material matte;
  matte.diffuse = Color(0.7f, 0.4f, 0.3f);
  matte.specular = Color(0.3f);
  matte.shininess = 32.0f;
  s.materials.push_back(matte);
  s.materialNames.push_back("matte");
  s.planes.push_back(Plane{glm::vec3(0), glm::vec3(0, 1, 0), 1, 0});
  s.spheres.push_back(Sphere{glm::vec3(0, 1, 0), 1.0f, 2, 1, kNoTransform});
  s.lights.push_back(PointLight{glm::vec3(1, 6, 2), Color(1.0f), glm::vec3(1, 0, 0)});
  return s;
}

// The cases' image: width × height, one ray through each pixel's centre.
ImageSettings oneSamplePerPixel(int width, int height) {
  ImageSettings image;
  image.width = width;
  image.height = height;
  return image;
}

// scenes/whitted.json from the working directory (ctest and `make bench` run from the project
// root) or from the directories above the executable; false when neither has it.
bool loadWhitted(int width, int height, Scene& scene, std::filesystem::path* loaded = nullptr) {
  std::vector<std::filesystem::path> candidates = {std::filesystem::path("scenes") /
                                                   "whitted.json"};
  std::error_code error;
  std::filesystem::path dir = std::filesystem::read_symlink("/proc/self/exe", error).parent_path();
  for (int up = 0; !error && up < 5 && !dir.empty(); ++up, dir = dir.parent_path())
    candidates.push_back(dir / "scenes" / "whitted.json");
  for (const auto& file : candidates) {
    if (!std::filesystem::is_regular_file(file, error)) continue;
    try {
      std::vector<std::string> warnings;
      scene = loadScene(file, warnings);
      if (loaded) *loaded = std::filesystem::absolute(file);
      scene.name = "whitted";
      scene.image = oneSamplePerPixel(width, height);
      return true;
    } catch (const std::exception&) {
      continue;
    }
  }
  return false;
}

// The scene file moved by (o, o, o) as a user would write it: every position in the file shifted
// in double (an object with a transform gets a final translate step), then loaded by the loader
// (which re-centres a far scene on its camera). Mesh files are referenced by absolute path, as the
// moved file is written to the temporary directory.
bool loadTranslatedScene(const std::filesystem::path& file, double o, int width, int height,
                         Scene& scene) {
  try {
    std::ifstream in(file, std::ios::binary);
    nlohmann::json doc = nlohmann::json::parse(in);
    const auto move = [o](nlohmann::json& v) {
      for (auto& x : v) x = x.get<double>() + o;
    };
    if (doc.contains("camera")) {
      for (const char* key : {"from", "to"})
        if (doc["camera"].contains(key)) move(doc["camera"][key]);
    }
    if (doc.contains("lights"))
      for (auto& light : doc["lights"])
        if (light.contains("position")) move(light["position"]);
    if (doc.contains("objects"))
      for (auto& object : doc["objects"]) {
        if (object.contains("file"))
          object["file"] = (file.parent_path() / object["file"].get<std::string>()).string();
        if (object.contains("transform") || object.contains("file")) {
          object["transform"].push_back({{"translate", {o, o, o}}});
          continue;
        }
        for (const char* key : {"center", "base", "top", "min", "max", "point"})
          if (object.contains(key)) move(object[key]);
        if (object.contains("vertices"))
          for (auto& v : object["vertices"]) move(v);
      }
    const std::filesystem::path moved =
        std::filesystem::temp_directory_path() /
        ("rt_s4_" + std::to_string(::getpid()) + "_" + file.stem().string() + ".json");
    std::ofstream(moved) << doc.dump();
    std::vector<std::string> warnings;
    FileAccess access;
    access.allowOutsidePaths = true;  // the mesh files stay where the original scene has them
    try {
      scene = loadScene(moved, warnings, access);
    } catch (...) {
      std::filesystem::remove(moved);
      throw;
    }
    std::filesystem::remove(moved);
    scene.name = file.stem().string();
    scene.image = oneSamplePerPixel(width, height);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// An untransformed analytic shape moved by p ↦ scale·p + shift through its defining points (a
// shape with no overload here gets the map as a transform instead).
template <class Shape, class Point>
bool movePoints(Shape&, const Point&, float) {
  return false;
}
template <class Point>
bool movePoints(Sphere& s, const Point& point, float scale) {
  s.center = point(s.center);
  s.radius *= scale;
  return true;
}
template <class Point>
bool movePoints(Cylinder& c, const Point& point, float scale) {
  c.base = point(c.base);
  c.top = point(c.top);
  c.radius *= scale;
  return true;
}
template <class Point>
bool movePoints(Box& b, const Point& point, float) {
  b.min = point(b.min);
  b.max = point(b.max);
  return true;
}

// Applies the affine map p ↦ scale·p + shift to every object, light and the camera. Analytic
// shapes with a transform get it composed in; untransformed spheres, cylinders and boxes move
// their defining points (and spheres and cylinders their radii), unless their material is
// checkered: then they get a transform so that the checker stays in object space.
Scene mapScene(const Scene& base, float scale, const glm::vec3& shift) {
  Scene s = base;
  const auto point = [&](const glm::vec3& p) { return scale * p + shift; };
  const glm::dmat4 map =
      glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(shift)), glm::dvec3(double(scale)));
  const auto compose = [&](uint32_t& transform) {
    const glm::dmat4 m =
        transform == kNoTransform ? map : map * base.transforms[transform].worldFromObject();
    transform = uint32_t(s.transforms.size());
    s.transforms.emplace_back(m);
  };
  // Planes and meshes pattern in world units (the plane's own frame, the world point): their
  // checkers scale with the scene.
  std::vector<bool> worldPatterned(s.materials.size(), false);
  for (const auto& pl : s.planes) worldPatterned[pl.material] = true;
  for (const auto& m : s.meshes) worldPatterned[m.material] = true;
  for (size_t i = 0; i < s.materials.size(); ++i)
    if (worldPatterned[i] && s.materials[i].checker) s.materials[i].checker->size *= scale;
  const auto checkered = [&](uint32_t material) {
    return base.materials[material].checker.has_value();
  };

  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    for (Shape& shape : shapesOf<Shape>(s))
      if (shape.transform != kNoTransform || checkered(shape.material) ||
          !movePoints(shape, point, scale))
        compose(shape.transform);
  });
  for (auto& pl : s.planes) pl.point = point(pl.point);
  for (auto& mesh : s.meshes)
    for (size_t i = 0; i < mesh.positions.size(); ++i) mesh.positions[i] = point(mesh.positions[i]);
  for (auto& light : s.lights) {
    if (auto* p = std::get_if<PointLight>(&light)) {
      p->position = point(p->position);
      p->attenuation.y /= scale;
      p->attenuation.z /= scale * scale;
    }
  }
  s.camera.from = point(s.camera.from);
  s.camera.to = point(s.camera.to);
  return s;
}

// Renders with spawned rays offset by `method`, which becomes the scene's setting (the backend
// reads no settings, so it stays valid).
Framebuffer renderWith(Scene& scene, const Intersector& backend, RayOffset method) {
  const WhittedSettings offset = offsetBy(method);
  scene.render.rayOffset = offset.rayOffset;
  scene.render.rayEpsilon = offset.rayEpsilon;
  // Point-sampled checkers: a box-filtered checker would blur away the very edge shifts that
  // measure how far rounding moves the surfaces.
  scene.render.textureFilter = TextureFiltering::Off;
  return render(scene, backend).image;
}

uint64_t nonFinite(const Framebuffer& image) {
  uint64_t n = 0;
  for (const Color& c : image.pixels)
    for (int k = 0; k < 3; ++k) n += std::isfinite(c[k]) ? 0 : 1;
  return n;
}

// Pixels whose 8-bit sRGB value differs by more than 2 in any channel, and the largest difference.
uint64_t differingPixels(const Framebuffer& a, const Framebuffer& b, double& worst) {
  uint64_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    int largest = 0;
    for (int c = 0; c < 3; ++c)
      largest = std::max(
          largest, std::abs(int(encodeSrgb8(a.pixels[i][c])) - int(encodeSrgb8(b.pixels[i][c]))));
    worst = std::max(worst, double(largest) / 255.0);
    n += largest > 2 ? 1 : 0;
  }
  return n;
}

bool isBlack(const Color& c) { return c.x == 0.0f && c.y == 0.0f && c.z == 0.0f; }

// Contact-shadow core: floor pixels black in the reference along with their 8 neighbours.
std::vector<bool> contactCore(const Scene& scene, const Intersector& backend,
                              const Framebuffer& reference) {
  const int w = reference.width, h = reference.height;
  const PinholeCamera camera(scene.camera, w, h);
  std::vector<bool> core(size_t(w) * size_t(h), false);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      Hit hit;
      if (!backend.intersect(camera.ray(x + 0.5, y + 0.5), hit) || hit.kind != ShapeKind::Plane)
        continue;
      bool dark = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) dark = dark && isBlack(reference.at(x + dx, y + dy));
      core[size_t(y) * size_t(w) + size_t(x)] = dark;
    }
  return core;
}

struct SelfHits {
  uint64_t hits = 0, rays = 0, shadowHits = 0, reflectionHits = 0;
  double worst = 0;  // the largest self-hit distance over the point's error bound
};

// Traces each camera ray, then the shadow ray toward every light the integrator would shade with
// and the mirror ray, each spawned with `method`'s offset. A first hit on the primitive left is a
// self-hit when that primitive is flat (plane, triangle) or is left outward (a convex analytic
// part cannot be met again on the way out), or else when it lies within the point's error bound.
SelfHits countSelfHits(const Scene& scene, const Intersector& backend, RayOffset method) {
  SelfHits tally;
  const int w = scene.image.width, h = scene.image.height;
  const PinholeCamera camera(scene.camera, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Ray cameraRay = camera.ray(x + 0.5, y + 0.5);
      Hit hit;
      if (!backend.intersect(cameraRay, hit)) continue;
      const SurfaceInteraction si = surfaceInteraction(scene, cameraRay, hit);
      const glm::vec3 d = glm::normalize(cameraRay.direction);
      const glm::vec3 ns = glm::dot(si.ns, -d) < 0.0f ? -si.ns : si.ns;
      const float bound = glm::length(si.pError);
      const auto probe = [&](const Ray& ray, uint64_t& kindCount) {
        ++tally.rays;
        Hit next;
        if (!backend.intersect(ray, next)) return;
        if (next.kind != hit.kind || next.shape != hit.shape) return;
        const bool flat = hit.kind == ShapeKind::Plane || hit.kind == ShapeKind::Triangle;
        if (hit.kind == ShapeKind::Triangle && next.prim != hit.prim) return;
        const float distance = glm::length(ray.origin + next.t * ray.direction - si.p);
        const bool outward = glm::dot(ray.direction, si.ng) > 0.0f;
        const bool samePart = next.prim == hit.prim;
        if (flat || (outward && samePart) || distance <= bound) {
          ++tally.hits;
          ++kindCount;
          if (bound > 0) tally.worst = std::max(tally.worst, double(distance / bound));
        }
      };
      for (const Light& light : scene.lights) {
        Ray shadow;
        if (const auto* point = std::get_if<PointLight>(&light)) {
          const glm::vec3 offset = point->position - si.p;
          const float distance = glm::length(offset);
          if (distance == 0.0f) continue;
          const glm::vec3 toLight = offset / distance;
          if (glm::dot(ns, toLight) <= 0.0f) continue;
          shadow = spawnRayTo(si, toLight, point->position, offsetBy(method));
        } else {
          const glm::vec3 toLight = -std::get<DirectionalLight>(light).direction;
          if (glm::dot(ns, toLight) <= 0.0f) continue;
          shadow = spawnRay(si, toLight, offsetBy(method));
        }
        probe(shadow, tally.shadowHits);
      }
      const glm::vec3 mirror = d - 2.0f * glm::dot(d, ns) * ns;
      probe(spawnRay(si, mirror, offsetBy(method)), tally.reflectionHits);
    }
  return tally;
}

Result row(const char* caseId, const char* method, std::string parameter, uint64_t failures,
           uint64_t trials, double worst, std::string note) {
  return Result{caseId, method, std::move(parameter), failures, trials, worst, std::move(note)};
}

std::vector<Scene> baseScenes(const Options& options, std::string& note,
                              std::filesystem::path* whittedFile = nullptr) {
  const int w = options.quick ? 64 : 160, h = options.quick ? 48 : 120;
  std::vector<Scene> scenes;
  Scene whitted;
  if (loadWhitted(w, h, whitted, whittedFile))
    scenes.push_back(std::move(whitted));
  else
    note = "scenes/whitted.json not found: contact scene only";
  scenes.push_back(contactScene(w, h));
  return scenes;
}

}  // namespace

// S4. Each scene and method: the untranslated render is the reference; at each offset the scene
// is moved by (o, o, o), rendered, and its camera hits' shadow and mirror rays are instrumented.
std::vector<Result> runTranslationInvariance(const Options& options) {
  std::vector<Result> results;
  std::string missing;
  std::filesystem::path whittedFile;
  std::vector<Scene> scenes = baseScenes(options, missing, &whittedFile);
  constexpr double kOffsets[] = {0, 1e2, 1e3, 1e4, 1e5};
  for (Scene& base : scenes) {
    const bool contact = base.name == "contact";
    // A scene from a file is moved in the file, as its user would move it, and loaded by the
    // default pipeline; the contact scene, built here, is moved in memory (its float
    // coordinates rounded to the coarser grid, as float input would be).
    const bool fromFile = !contact && !whittedFile.empty();
    const std::string prefix = base.name + " ";
    for (const OffsetMethod& method : kMethods) {
      Framebuffer reference;
      std::vector<bool> core;
      uint64_t coreSize = 0, bad = 0, values = 0;
      for (double offset : kOffsets) {
        Scene scene;
        if (!fromFile ||
            !loadTranslatedScene(whittedFile, offset, base.image.width, base.image.height, scene))
          scene = mapScene(base, 1.0f, glm::vec3(float(offset)));
        const EmbreeIntersector backend(scene);
        const Framebuffer image = renderWith(scene, backend, method.offset);
        bad += nonFinite(image);
        values += 3 * image.pixels.size();
        const SelfHits self = countSelfHits(scene, backend, method.offset);
        const std::string at = prefix + "offset=" + decade(offset);
        results.push_back(row(
            "S4", method.name, at + " self-hits", self.hits, self.rays, self.worst,
            "first hit on the primitive left; shadow=" + std::to_string(self.shadowHits) +
                " reflection=" + std::to_string(self.reflectionHits) +
                "; worstError = distance / |pError|" + (missing.empty() ? "" : "; " + missing)));
        if (offset == 0) {
          reference = image;
          if (contact) {
            core = contactCore(scene, backend, reference);
            for (bool c : core) coreSize += c ? 1 : 0;
          }
          continue;
        }
        if (contact) {
          uint64_t lit = 0;
          for (size_t i = 0; i < core.size(); ++i)
            lit += core[i] && !isBlack(image.pixels[i]) ? 1 : 0;
          results.push_back(
              row("S4", method.name, at + " contact-core", lit, coreSize, 0,
                  "contact-shadow core pixel (black with its 8 neighbours at offset 0) lit"));
        }
        double worst = 0;
        const uint64_t differing = differingPixels(reference, image, worst);
        results.push_back(
            row("S4", method.name, at + " pixels", differing, image.pixels.size(), worst,
                "pixel differs from the untranslated image by more than 2/255; bar 2% up to 1e4; "
                "worstError = largest difference"));
        if (fromFile) {
          // For comparison: the same scene moved in memory, its coordinates arriving as floats on
          // the coarser grid at the offset and not re-centred.
          Scene floats = mapScene(base, 1.0f, glm::vec3(float(offset)));
          const EmbreeIntersector floatBackend(floats);
          double worstFloat = 0;
          const uint64_t differingFloat = differingPixels(
              reference, renderWith(floats, floatBackend, method.offset), worstFloat);
          results.push_back(
              row("S4", method.name, at + " pixels-float-input", differingFloat,
                  image.pixels.size(), worstFloat,
                  "the scene moved in memory as floats, not re-centred: pixels differing from the "
                  "untranslated image by more than 2/255; worstError = largest difference"));
          continue;
        }
        // The same comparison against the untranslated scene with every coordinate rounded as the
        // move rounds it (float(c + o) − o, exact): what differs here is the arithmetic at large
        // coordinates, not the input's rounding to the coarser float grid.
        Scene snapped = mapScene(scene, 1.0f, glm::vec3(-float(offset)));
        const EmbreeIntersector snappedBackend(snapped);
        double worstSnapped = 0;
        const uint64_t differingSnapped = differingPixels(
            renderWith(snapped, snappedBackend, method.offset), image, worstSnapped);
        results.push_back(
            row("S4", method.name, at + " pixels-same-grid", differingSnapped, image.pixels.size(),
                worstSnapped,
                "pixel differs by more than 2/255 from the untranslated scene with its coordinates "
                "rounded as the move rounds them; worstError = largest difference"));
      }
      results.push_back(row("S4", method.name, prefix + "nan/inf", bad, values, 0,
                            "non-finite channel value in any image"));
    }
  }
  return results;
}

// S12. Each scene and method: the unit-scale render is the reference; the scene scaled by 1e-4 and
// 1e6 about the origin must give the same image (at most 1% of pixels off by more than 2/255).
std::vector<Result> runScaleInvariance(const Options& options) {
  std::vector<Result> results;
  std::string missing;
  std::vector<Scene> scenes = baseScenes(options, missing);
  constexpr float kScales[] = {1e-4f, 1e6f};
  for (Scene& base : scenes) {
    const std::string prefix = base.name + " ";
    for (const OffsetMethod& method : kMethods) {
      const EmbreeIntersector unitBackend(base);
      const Framebuffer reference = renderWith(base, unitBackend, method.offset);
      uint64_t bad = nonFinite(reference), values = 3 * reference.pixels.size();
      for (float scale : kScales) {
        Scene scene = mapScene(base, scale, glm::vec3(0.0f));
        const EmbreeIntersector backend(scene);
        const Framebuffer image = renderWith(scene, backend, method.offset);
        bad += nonFinite(image);
        values += 3 * image.pixels.size();
        double worst = 0;
        const uint64_t differing = differingPixels(reference, image, worst);
        results.push_back(row("S12", method.name, prefix + "scale=" + decade(scale) + " pixels",
                              differing, image.pixels.size(), worst,
                              "pixel differs from the unit-scale image by more than 2/255; bar 1%; "
                              "worstError = largest difference" +
                                  (missing.empty() ? std::string() : "; " + missing)));
      }
      results.push_back(row("S12", method.name, prefix + "nan/inf", bad, values, 0,
                            "non-finite channel value in any image"));
    }
  }
  return results;
}

}  // namespace rt::stability
