// rt._rt: the module's entry point, its exception and the keyword readers the parts share.
#include <nanobind/stl/string.h>

#include <cmath>
#include <limits>

#include "input_error.h"
#include "py_common.h"

namespace rt::py {

namespace {

std::string reprOf(nb::handle value) { return nb::cast<std::string>(nb::repr(value)); }

[[noreturn]] void bad(const char* what, const std::string& reason, nb::handle value) {
  throw nb::value_error((std::string(what) + ": " + reason + ", got " + reprOf(value)).c_str());
}

// An int that is not a bool (True is an int to Python, never a width).
long long integer(nb::handle value, const char* what) {
  if (PyBool_Check(value.ptr()) || !PyLong_Check(value.ptr()))
    throw nb::type_error(
        (std::string(what) + ": expected an integer, got " + reprOf(value)).c_str());
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (overflow != 0) return overflow > 0 ? LLONG_MAX : LLONG_MIN;
  return v;
}

}  // namespace

int intIn(nb::handle value, const char* what, int low, int high) {
  const long long v = integer(value, what);
  if (v < low || v > high)
    bad(what, "expected an integer in " + std::to_string(low) + "-" + std::to_string(high), value);
  return int(v);
}

double finiteIn(nb::handle value, const char* what, double low, double high) {
  if (PyBool_Check(value.ptr()) || !(PyFloat_Check(value.ptr()) || PyLong_Check(value.ptr())))
    throw nb::type_error((std::string(what) + ": expected a number, got " + reprOf(value)).c_str());
  const double v = nb::cast<double>(value);
  if (!std::isfinite(v) || v < low || v > high) {
    char range[96];
    std::snprintf(range, sizeof range, "expected a finite number in [%g, %g]", low, high);
    bad(what, range, value);
  }
  return v;
}

bool boolOf(nb::handle value, const char* what) {
  if (!PyBool_Check(value.ptr()))
    throw nb::type_error(
        (std::string(what) + ": expected True or False, got " + reprOf(value)).c_str());
  return value.ptr() == Py_True;
}

std::string stringOf(nb::handle value, const char* what) {
  if (!PyUnicode_Check(value.ptr()))
    throw nb::type_error((std::string(what) + ": expected a string, got " + reprOf(value)).c_str());
  return nb::cast<std::string>(value);
}

glm::dvec3 vec3Of(nb::handle value, const char* what, double limit) {
  glm::dvec3 v(0.0);
  nb::sequence seq;
  if (!nb::try_cast(value, seq) || PyUnicode_Check(value.ptr()) || nb::len(value) != 3)
    throw nb::type_error(
        (std::string(what) + ": expected 3 numbers, got " + reprOf(value)).c_str());
  for (int i = 0; i < 3; ++i) {
    const nb::object item = value[i];
    if (PyBool_Check(item.ptr()) ||
        !(PyFloat_Check(item.ptr()) || PyLong_Check(item.ptr()) || nb::hasattr(item, "__float__")))
      throw nb::type_error(
          (std::string(what) + ": expected 3 numbers, got " + reprOf(value)).c_str());
    v[i] = nb::cast<double>(nb::float_(item));
    if (!std::isfinite(v[i])) bad(what, "expected finite numbers", value);
    if (std::abs(v[i]) > limit) bad(what, "outside the float range", value);
  }
  return v;
}

Color colorOf(nb::handle value, const char* what) {
  const glm::dvec3 v = vec3Of(value, what, double(std::numeric_limits<float>::max()));
  if (v.x < 0 || v.y < 0 || v.z < 0) bad(what, "expected non-negative numbers", value);
  return Color(float(v.x), float(v.y), float(v.z));
}

std::optional<int> threadsOf(nb::dict& kwargs) {
  if (!kwargs.contains("threads")) return std::nullopt;
  const nb::object value = kwargs["threads"];
  nb::del(kwargs["threads"]);
  if (value.is_none()) return std::nullopt;
  return intIn(value, "threads", 1, 4096);
}

void refuseLeftovers(const nb::dict& kwargs, const char* function) {
  for (auto [key, value] : kwargs)
    throw nb::type_error(
        (std::string(function) + "() got an unexpected keyword argument " + reprOf(key)).c_str());
}

}  // namespace rt::py

NB_MODULE(_rt, m) {
  namespace nb = nanobind;
  m.doc() = "rt, a Whitted ray tracer on Embree: the C++ core (use the package rt).";
  m.attr("__version__") = RT_VERSION;
  // Bad input: the message the command line prints, one located error per line.
  static nb::exception<rt::InputError> sceneError(m, "SceneError", PyExc_ValueError);
  rt::py::bindScene(m);
  rt::py::bindRender(m);
  rt::py::bindIntersector(m);
  rt::py::bindArrays(m);
}
