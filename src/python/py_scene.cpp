// rt.Scene: loading (a file, or a JSON scene's text for Scene.from_dict), what the scene holds
// as Python values, and its camera, image and render settings changed before rendering.
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <limits>

#include "camera_frame.h"
#include "gltf_loader.h"
#include "input_error.h"
#include "mesh_validation.h"
#include "py_common.h"
#include "scene_loader.h"
#include "unlit_scene.h"

namespace rt::py {

namespace {

nb::list list3(const glm::dvec3& v) {
  nb::list l;
  for (int i = 0; i < 3; ++i) l.append(v[i]);
  return l;
}

nb::list list3(const glm::vec3& v) { return list3(glm::dvec3(v)); }

struct LoadOptions {
  FileAccess files;
  std::optional<int> scene;
  std::optional<std::string> camera;
};

LoadOptions loadOptions(nb::dict kwargs, bool gltf) {
  LoadOptions o;
  for (auto [key, value] : kwargs) {
    const std::string k = nb::cast<std::string>(key);
    if (value.is_none()) continue;
    if (k == "allow_outside_paths") {
      o.files.allowOutsidePaths = boolOf(value, "allow_outside_paths");
    } else if (k == "max_texels") {
      if (PyBool_Check(value.ptr()) || !PyLong_Check(value.ptr()) || nb::cast<long long>(value) < 1)
        throw nb::value_error("max_texels: expected a positive integer");
      o.files.maxTexels = nb::cast<uint64_t>(value);
    } else if (k == "scene" || k == "camera") {
      if (!gltf) throw nb::value_error((k + ": applies to .gltf and .glb files only").c_str());
      if (k == "scene")
        o.scene = intIn(value, "scene", 0, INT32_MAX);
      else
        o.camera = PyLong_Check(value.ptr()) && !PyBool_Check(value.ptr())
                       ? std::to_string(intIn(value, "camera", 0, INT32_MAX))
                       : stringOf(value, "camera");
    } else {
      throw nb::type_error(("load() got an unexpected keyword argument '" + k + "'").c_str());
    }
  }
  return o;
}

std::unique_ptr<PyScene> loadFile(const std::string& path, nb::dict kwargs) {
  const bool gltf = isGltfPath(path);
  const LoadOptions o = loadOptions(kwargs, gltf);
  auto s = std::make_unique<PyScene>();
  s->source = path;
  {
    nb::gil_scoped_release release;
    s->scene = std::make_unique<Scene>(
        gltf ? loadGltf(path, s->warnings, {.scene = o.scene, .camera = o.camera, .files = o.files})
             : loadScene(path, s->warnings, o.files));
    // as rt render warns (a model file has its headlight)
    if (sceneFileKind(path) == SceneFileKind::Json)
      if (auto warning = unlitSceneWarning(*s->scene, path)) s->warnings.push_back(*warning);
  }
  return s;
}

std::unique_ptr<PyScene> loadText(const std::string& text, const std::string& source,
                                  const std::string& baseDir, nb::dict kwargs) {
  const LoadOptions o = loadOptions(kwargs, false);
  auto s = std::make_unique<PyScene>();
  s->source = source;
  {
    nb::gil_scoped_release release;
    s->scene = std::make_unique<Scene>(loadSceneText(text, source, baseDir, s->warnings, o.files));
    if (auto warning = unlitSceneWarning(*s->scene, source)) s->warnings.push_back(*warning);
  }
  return s;
}

nb::dict cameraDict(const Camera& c, const glm::dvec3& origin) {
  nb::dict d;
  d["projection"] = std::string(nameOf(kProjectionNames, c.projection));
  d["from"] = list3(origin + glm::dvec3(c.from));
  d["to"] = list3(origin + glm::dvec3(c.to));
  d["up"] = list3(c.up);
  if (c.projection == Projection::Perspective)
    d["fov_y"] = double(c.fovY);
  else
    d["height"] = double(c.orthoHeight);
  return d;
}

// What pure C++ `f` makes of the scene under its lock: Python objects are built from the copy
// after the lock is let go, so no Python code (a __float__, a collector's __del__) runs under it.
template <class F>
auto copyOut(PyScene& s, F f) {
  const auto lock = lockScene(s);
  return f(*s.scene);
}

// A position in the file's world, within the range scene files allow, relative to `origin`.
glm::vec3 positionOf(nb::handle value, const std::string& what, const glm::dvec3& origin) {
  const glm::dvec3 world = vec3Of(value, what.c_str());
  if (glm::any(glm::greaterThan(glm::abs(world), glm::dvec3(kMaxCoordinate))))
    throw nb::value_error((what + ": coordinates must lie within ±1.8e18").c_str());
  return glm::vec3(world - origin);
}

// The changes applied to `c`, read as the JSON scene's camera keys are (docs/scene-format.md).
void changeCamera(Camera& c, const nb::dict& changes, const glm::dvec3& origin) {
  bool height = false, fov = false;
  for (auto [key, value] : changes) {
    const std::string k = nb::cast<std::string>(key);
    const std::string what = "camera." + k;
    if (k == "projection") {
      c.projection = enumOf(value, what.c_str(), kProjectionNames);
    } else if (k == "from" || k == "to") {
      (k == "from" ? c.from : c.to) = positionOf(value, what, origin);
    } else if (k == "up") {
      c.up = glm::vec3(vec3Of(value, what.c_str(), double(std::numeric_limits<float>::max())));
    } else if (k == "fov_y") {
      c.fovY = float(finiteIn(value, what.c_str(), 0.0, 180.0));
      fov = true;
    } else if (k == "height") {
      c.orthoHeight =
          float(finiteIn(value, what.c_str(), 0.0, double(std::numeric_limits<float>::max())));
      height = true;
    } else {
      throw nb::value_error(
          ("camera: unknown key '" + k + "' (expected from, to, up, fov_y, projection or height)")
              .c_str());
    }
  }
  if (height && c.projection != Projection::Orthographic)
    throw nb::value_error("camera.height: applies to orthographic cameras only");
  if (fov && c.projection == Projection::Orthographic)
    throw nb::value_error("camera.fov_y: applies to perspective cameras only");
}

// The JSON scene's camera rules, on the merged camera.
void checkCamera(const Camera& c, int width, int height) {
  if (!(c.fovY > 0.0f && c.fovY < 180.0f))
    throw nb::value_error("camera.fov_y: must be in (0, 180) degrees");
  if (!(c.orthoHeight > 0.0f)) throw nb::value_error("camera.height: must be a positive number");
  const glm::dvec3 forward = glm::dvec3(c.to) - glm::dvec3(c.from);
  if (forward == glm::dvec3(0.0))
    throw nb::value_error("camera: \"from\" and \"to\" are the same point: no view direction");
  if (glm::dvec3(c.up) == glm::dvec3(0.0)) throw nb::value_error("camera.up: must be non-zero");
  if (glm::length(glm::cross(glm::normalize(glm::dvec3(c.up)), glm::normalize(forward))) < 1e-9)
    throw nb::value_error("camera.up: is parallel to the view direction (to - from)");
  if (const auto problem = cameraRayProblem(c, width, height))
    throw nb::value_error(("camera: " + *problem).c_str());
}

void setCamera(PyScene& s, const nb::dict& changes) {
  auto [camera, origin] = copyOut(s, [](const Scene& sc) {
    return std::pair{sc.camera, sc.origin};
  });
  changeCamera(camera, changes, origin);
  const auto lock = lockScene(s);
  checkCamera(camera, s.scene->image.width, s.scene->image.height);
  s.scene->camera = camera;
}

nb::dict imageDict(const ImageSettings& image) {
  nb::dict d;
  d["width"] = image.width;
  d["height"] = image.height;
  d["aa"] = std::string(nameOf(kAntialiasingNames, image.aa));
  d["spp"] = image.spp;
  d["aa_threshold"] = double(image.aaThreshold);
  d["aa_depth"] = image.aaDepth;
  return d;
}

nb::dict renderDict(const WhittedSettings& render) {
  nb::dict d;
  d["max_depth"] = render.maxDepth;
  d["min_weight"] = double(render.minWeight);
  d["ray_budget"] = render.rayBudget;
  d["ambient"] = list3(render.ambient);
  d["background"] = list3(render.background);
  d["specular_model"] = std::string(nameOf(kSpecularModelNames, render.specularModel));
  return d;
}

nb::dict lightDict(const glm::dvec3& origin, const Light& light) {
  nb::dict d;
  const auto point = [&](const PointLight& p) {
    d["position"] = list3(origin + glm::dvec3(p.position));
    d["intensity"] = list3(p.intensity);
    d["attenuation"] = list3(p.attenuation);
    d["range"] = double(p.range);
  };
  if (const auto* p = std::get_if<PointLight>(&light)) {
    d["type"] = "point";
    point(*p);
  } else if (const auto* s = std::get_if<SpotLight>(&light)) {
    d["type"] = "spot";
    point(s->point);
    d["direction"] = list3(s->direction);
    d["cos_inner"] = double(s->cosInner);
    d["cos_outer"] = double(s->cosOuter);
  } else {
    const auto& l = std::get<DirectionalLight>(light);
    d["type"] = "directional";
    d["direction"] = list3(l.direction);
    d["intensity"] = list3(l.intensity);
  }
  return d;
}

nb::dict materialDict(const Material& m, const std::string& name) {
  nb::dict d;
  d["name"] = name;
  d["diffuse"] = list3(m.diffuse);
  if (m.ambient) d["ambient"] = list3(*m.ambient);
  d["specular"] = list3(m.specular);
  d["shininess"] = double(m.shininess);
  d["emission"] = list3(m.emission);
  d["reflect"] = list3(m.reflect);
  d["transmit"] = list3(m.transmit);
  d["ior"] = double(m.ior);
  d["checker"] = m.checker.has_value();
  d["textured"] = m.textured();
  return d;
}

nb::dict countsDict(const Scene& scene) {
  nb::dict d;
  size_t triangles = 0;
  for (const auto& mesh : scene.meshes)
    if (!mesh.instanced) triangles += mesh.triangles.size();
  for (const auto& instance : scene.instances)
    triangles += scene.meshes[instance.mesh].triangles.size();
  d["spheres"] = scene.spheres.size();
  d["cylinders"] = scene.cylinders.size();
  d["boxes"] = scene.boxes.size();
  d["planes"] = scene.planes.size();
  d["meshes"] = scene.meshes.size();
  d["instances"] = scene.instances.size();
  d["triangles"] = triangles;
  d["lights"] = scene.lights.size();
  d["textures"] = scene.images.size();
  return d;
}

// Runs `change` on a copy of the settings and keeps it only when it succeeds.
// Runs `change` on a copy of the settings (unlocked: it reads Python values) and keeps the copy
// when it and `check` (under the lock) succeed.
template <class Settings, class Change, class Check>
void changeSettings(PyScene& s, Settings Scene::*member, const nb::dict& changes, Change change,
                    Check check) {
  Settings copy = copyOut(s, [&](const Scene& sc) { return sc.*member; });
  for (auto [key, value] : changes) change(copy, nb::cast<std::string>(key), value);
  const auto lock = lockScene(s);
  check(copy);
  (*s.scene).*member = copy;
}

void setImage(PyScene& s, const nb::dict& changes) {
  changeSettings(
      s, &Scene::image, changes,
      [](ImageSettings& i, const std::string& k, nb::handle v) {
        const std::string what = "image." + k;
        if (k == "width")
          i.width = intIn(v, what.c_str(), 1, 32768);
        else if (k == "height")
          i.height = intIn(v, what.c_str(), 1, 32768);
        else if (k == "spp")
          i.spp = intIn(v, what.c_str(), 1, kMaxSpp);
        else if (k == "aa")
          i.aa = enumOf(v, what.c_str(), kAntialiasingNames);
        else if (k == "aa_threshold")
          i.aaThreshold = float(finiteIn(v, what.c_str(), 0.0, 3e38));
        else if (k == "aa_depth")
          i.aaDepth = intIn(v, what.c_str(), 0, kMaxAaDepth);
        else
          throw nb::value_error(("image: unknown key '" + k +
                                 "' (expected width, height, aa, spp, aa_threshold or aa_depth)")
                                    .c_str());
      },
      [&](const ImageSettings& i) {
        if (const auto problem = cameraRayProblem(s.scene->camera, i.width, i.height))
          throw nb::value_error(("camera: " + *problem).c_str());
      });
}

void setRender(PyScene& s, const nb::dict& changes) {
  changeSettings(
      s, &Scene::render, changes,
      [](WhittedSettings& r, const std::string& k, nb::handle v) {
        const std::string what = "render." + k;
        if (k == "max_depth")
          r.maxDepth = intIn(v, what.c_str(), 0, kMaxDepth);
        else if (k == "min_weight")
          r.minWeight = float(finiteIn(v, what.c_str(), 0.0, 3e38));
        else if (k == "ray_budget")
          r.rayBudget = intIn(v, what.c_str(), 1, kMaxRayBudget);
        else if (k == "ambient")
          r.ambient = colorOf(v, what.c_str());
        else if (k == "background")
          r.background = colorOf(v, what.c_str());
        else if (k == "specular_model")
          r.specularModel = enumOf(v, what.c_str(), kSpecularModelNames);
        else
          throw nb::value_error(
              ("render: unknown key '" + k +
               "' (expected max_depth, min_weight, ray_budget, ambient, background "
               "or specular_model)")
                  .c_str());
      },
      [](const WhittedSettings&) {});
}

}  // namespace

void bindScene(nb::module_& m) {
  nb::class_<PyScene>(m, "Scene", "A loaded scene: rt.load(path) or rt.Scene.from_dict(d).")
      .def_static("_load", &loadFile, nb::arg("path"), nb::arg("kwargs"))
      .def_static("_from_text", &loadText, nb::arg("text"), nb::arg("source"), nb::arg("base_dir"),
                  nb::arg("kwargs"))
      .def_prop_ro("name", [](PyScene& s) { return s.scene->name; })
      .def_prop_ro("source", [](PyScene& s) { return s.source; })
      .def_prop_ro(
          "warnings", [](PyScene& s) { return s.warnings; },
          "The loader's warnings, in the order found.")
      .def_prop_ro(
          "origin", [](PyScene& s) { return list3(s.scene->origin); },
          "Where the scene's stored coordinates start in the file's world (re-centring).")
      .def_prop_rw(
          "camera",
          [](PyScene& s) {
            const auto [camera, origin] = copyOut(s, [](const Scene& sc) {
              return std::pair{sc.camera, sc.origin};
            });
            return cameraDict(camera, origin);
          },
          &setCamera,
          "The camera as a dict (world positions); assigning a dict changes the keys it names.")
      .def_prop_rw(
          "image",
          [](PyScene& s) {
            return imageDict(copyOut(s, [](const Scene& sc) { return sc.image; }));
          },
          &setImage, "The image settings; assigning a dict changes the keys it names.")
      .def_prop_rw(
          "render_settings",
          [](PyScene& s) {
            return renderDict(copyOut(s, [](const Scene& sc) { return sc.render; }));
          },
          &setRender, "The render section's settings; assigning a dict changes the keys it names.")
      .def_prop_ro("lights",
                   [](PyScene& s) {
                     const auto lights = copyOut(s, [](const Scene& sc) { return sc.lights; });
                     nb::list l;
                     for (const Light& light : lights) l.append(lightDict(s.scene->origin, light));
                     return l;
                   })
      .def_prop_ro("materials",
                   [](PyScene& s) {
                     const auto [materials, names] = copyOut(s, [](const Scene& sc) {
                       return std::pair{sc.materials, sc.materialNames};
                     });
                     nb::list l;
                     for (size_t i = 0; i < materials.size(); ++i)
                       l.append(materialDict(materials[i], names[i]));
                     return l;
                   })
      .def_prop_ro(
          "counts", [](PyScene& s) { return countsDict(*s.scene); },
          "How many shapes, meshes, triangles (instances counted), lights and textures.");
}

}  // namespace rt::py
