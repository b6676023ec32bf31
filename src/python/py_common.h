// What the Python module's files share: the scene object Python holds, the reading of keyword
// values (each checked as the command line checks its option, the message naming the keyword),
// and running C++ work with the GIL released.
#pragma once

#include <nanobind/nanobind.h>

#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "enum_names.h"
#include "make_intersector.h"
#include "scene.h"

namespace rt::py {

namespace nb = nanobind;

// A loaded scene. One scene does one thing at a time: a render changes its settings for its
// duration (the keywords, the exposure) and puts them back, so renders, intersector builds and
// setting changes on one scene take its mutex; two scenes render at once.
struct PyScene {
  std::unique_ptr<Scene> scene;
  std::vector<std::string> warnings;
  std::string source;  // the file, or "<dict>"
  std::mutex mutex;
};

// The scene's lock, taken with the GIL released while it waits (a render holds it for its
// duration, and other Python threads must run meanwhile). Held with the GIL on return.
inline std::unique_lock<std::mutex> lockScene(PyScene& s) {
  std::unique_lock lock(s.mutex, std::try_to_lock);
  if (lock.owns_lock()) return lock;
  nb::gil_scoped_release release;
  lock.lock();
  return lock;
}

// Keyword values, checked: ValueError "<what>: <reason>, got <value>" otherwise (TypeError for a
// value of the wrong type).
int intIn(nb::handle value, const char* what, int low, int high);
double finiteIn(nb::handle value, const char* what, double low, double high);
bool boolOf(nb::handle value, const char* what);
std::string stringOf(nb::handle value, const char* what);
// Three finite numbers, each of magnitude at most `limit`.
glm::dvec3 vec3Of(nb::handle value, const char* what,
                  double limit = std::numeric_limits<double>::max());
Color colorOf(nb::handle value, const char* what);

template <class Names>
EnumOf<Names> enumOf(nb::handle value, const char* what, const Names& names) {
  const std::string name = stringOf(value, what);
  if (const auto found = enumFromName(names, name)) return *found;
  throw nb::value_error((std::string(what) + ": expected " + joinNames(names, ", ", " or ", "'") +
                         ", got '" + name + "'")
                            .c_str());
}

// The backend keywords of rt.render and rt.Intersector: backend, sphere_test, cylinder_test,
// tri_test and precision (naive), embree_quality, embree_robust and packets (Embree). Removes
// them from `kwargs`; a keyword of the backend not chosen raises ValueError naming it.
BackendOptions backendOptions(nb::dict& kwargs);

// Raises TypeError naming the first key left in `kwargs` (a keyword `function` does not take).
void refuseLeftovers(const nb::dict& kwargs, const char* function);

// The thread count keyword (1-4096), or nullopt for every core.
std::optional<int> threadsOf(nb::dict& kwargs);

// Registers each part of the module.
void bindScene(nb::module_& m);
void bindRender(nb::module_& m);
void bindIntersector(nb::module_& m);
void bindArrays(nb::module_& m);

}  // namespace rt::py
