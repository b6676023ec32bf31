// What the files of rt_accuracy_bench share: options, exact widening of floats, the three studies.
#pragma once

#include <cstdio>
#include <limits>
#include <string>

#include <glm/vec3.hpp>

#include "bench_report.h"
#include "bench_stats.h"

namespace accuracy {

using bench::Clock;
using bench::maxOf;
using bench::median;
using bench::minOf;
using bench::quantile;
using bench::secondsSince;
using glm::dvec3;
using glm::vec3;

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Options {
  std::string outDir = RT_SOURCE_DIR "/bench/results";
  int reps = 7;
  int width = 160, height = 120;
  double raysScale = 1.0;
};

// The exact double value of a float vector. GCC 12 at -O2 and above can drop the rounding of a
// double → float → double round trip it vectorises: widening in a function never inlined keeps it.
[[gnu::noinline]] dvec3 widen(const vec3& v);
[[gnu::noinline]] void widenL(const vec3& v, long double out[3]);

// (a) Triangle tests and Embree: ns per ray, leaks at shared edges and vertices, hit-distance
// errors. Writes accuracy_triangles.csv (one row per method) and accuracy_triangle_leaks.csv (per
// method, set and offset), and its part of accuracy.meta.json.
void triangleStudy(const Options& opt, std::FILE* summaryCsv, std::FILE* leakCsv,
                   std::string& metaOut);

// (b) Sphere and cylinder roots in float against a long double reference as distance/radius grows.
void quadraticStudy(const Options& opt, std::FILE* csv, std::string& metaOut);

// (c) Whole renders on Embree against a naive double watertight reference, max_depth and min_weight
// swept.
void renderStudy(const Options& opt, std::FILE* csv, std::string& metaOut);

}  // namespace accuracy
