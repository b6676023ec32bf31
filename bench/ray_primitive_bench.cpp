// rt_ray_primitive_bench: nanoseconds per ray–primitive test (Google Benchmark).
//
// Each of the six triangle tests, and the sphere and cylinder tests in their stable and naive
// (textbook quadratic) forms, in float and double, on rays that hit and rays that miss.
//
//   rt_ray_primitive_bench [--csv FILE.csv] [Google Benchmark flags, e.g.
//   --benchmark_out=FILE.json]
//
// Each benchmark cycles through 4096 precomputed (ray, primitive) pairs, one test per iteration,
// so the compiler cannot hoist the work and the timing is of the test with its operands loaded
// from a small (L1/L2-resident) array. The cases are classified by the double-precision stable or
// watertight test:
//  - triangle hit: the ray aims at a random interior point; miss: at a point of the triangle's
//    plane outside it (the plane is crossed, the inside test fails: the common miss in a mesh);
//  - sphere / cylinder hit: the ray passes within 0.9 radii of the centre / axis; miss: it passes
//    1.2–3 radii away (rejected at the discriminant).
// Every hit takes the same branches. Misses do not: a test with early exits (Möller–Trumbore's u,
// then v) leaves at a different one from pair to pair, as in a mesh, so its miss figure includes
// some mispredictions and varies more between runs.
//
// With --benchmark_repetitions=N the CSV gives the median, minimum and maximum CPU time of the N
// repetitions of each benchmark (random interleaving, --benchmark_enable_random_interleaving, is
// recommended on a noisy machine).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "bench_cli.h"
#include "bench_report.h"
#include "bench_stats.h"
#include "cylinder_intersect.h"
#include "quadratic_form.h"
#include "sphere_intersect.h"
#include "triangle_tests.h"

namespace {

constexpr size_t kPairs = 4096;  // a power of two: the index wraps with a mask

struct Dataset {
  // Triangles: o, d, a, b, c. Spheres: o, d, centre (a), radius (r). Cylinders: o, d, base (a),
  // top (b), radius (r).
  std::vector<glm::dvec3> o, d, a, b, c;
  std::vector<double> r;
};

template <class T>
struct Pairs {
  std::vector<glm::vec<3, T>> o, d, a, b, c;
  std::vector<T> r;

  explicit Pairs(const Dataset& s) {
    const auto conv = [](const std::vector<glm::dvec3>& v) {
      std::vector<glm::vec<3, T>> out;
      for (const auto& x : v) out.push_back(glm::vec<3, T>(x));
      return out;
    };
    o = conv(s.o);
    d = conv(s.d);
    a = conv(s.a);
    b = conv(s.b);
    c = conv(s.c);
    for (double x : s.r) r.push_back(T(x));
  }
};

glm::dvec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (;;) {
    const glm::dvec3 v(n(rng), n(rng), n(rng));
    const double len = glm::length(v);
    if (len > 1e-3) return v / len;
  }
}

// A unit vector perpendicular to the unit vector w, in a random direction.
glm::dvec3 randomPerpendicular(const glm::dvec3& w, std::mt19937_64& rng) {
  for (;;) {
    const glm::dvec3 v = randomUnit(rng);
    const glm::dvec3 p = v - glm::dot(v, w) * w;
    const double len = glm::length(p);
    if (len > 0.1) return p / len;
  }
}

// An origin at distance 4–8 from `target`, and the (non-unit) direction from it to `target`.
void aimAt(const glm::dvec3& target, std::mt19937_64& rng, glm::dvec3& o, glm::dvec3& d) {
  std::uniform_real_distribution<double> dist(4.0, 8.0);
  o = target + dist(rng) * randomUnit(rng);
  d = target - o;
}

// Triangles with every angle of at least 20° (not slivers: the classic tests' well-behaved case),
// of size about 1, near the origin.
Dataset triangles(bool hit, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), around(-1.0, 1.0);
  Dataset s;
  while (s.o.size() < kPairs) {
    const glm::dvec3 a(around(rng), around(rng), around(rng));
    const glm::dvec3 b = a + randomUnit(rng), c = a + randomUnit(rng);
    const glm::dvec3 e[3] = {b - a, c - b, a - c};
    bool wellShaped = true;
    for (int i = 0; i < 3; ++i) {
      const double cosAngle =
          -glm::dot(e[i], e[(i + 2) % 3]) / (glm::length(e[i]) * glm::length(e[(i + 2) % 3]));
      if (!(cosAngle < 0.9397)) wellShaped = false;  // cos 20°
    }
    if (!wellShaped) continue;
    double bu = u01(rng), bv = u01(rng);
    if (hit) {
      if (bu + bv > 1.0) bu = 1.0 - bu, bv = 1.0 - bv;  // uniform over the triangle
      bu = 0.02 + 0.96 * bu, bv = 0.02 + 0.96 * bv;     // not within rounding of an edge
      if (bu + bv > 0.98) continue;
    } else {
      bu = -1.0 + 3.0 * bu, bv = -1.0 + 3.0 * bv;  // the plane around the triangle
      if (bu > -0.05 && bv > -0.05 && bu + bv < 1.05) continue;
    }
    const glm::dvec3 target = (1.0 - bu - bv) * a + bu * b + bv * c;
    glm::dvec3 o, d;
    aimAt(target, rng, o, d);
    if (rt::intersectWatertight(o, d, a, b, c, 0.0, 1e30).hit != hit) continue;
    s.o.push_back(o), s.d.push_back(d), s.a.push_back(a), s.b.push_back(b), s.c.push_back(c);
  }
  return s;
}

Dataset spheres(bool hit, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), around(-1.0, 1.0);
  Dataset s;
  while (s.o.size() < kPairs) {
    const glm::dvec3 centre(around(rng), around(rng), around(rng));
    const double radius = 0.5 + u01(rng);
    glm::dvec3 o, d;
    aimAt(centre, rng, o, d);
    const double offset = radius * (hit ? 0.9 * u01(rng) : 1.2 + 1.8 * u01(rng));
    d = centre + offset * randomPerpendicular(glm::normalize(d), rng) - o;
    if ((rt::intersectSphere(o, d, centre, radius, 0.0, 1e30).count > 0) != hit) continue;
    s.o.push_back(o), s.d.push_back(d), s.a.push_back(centre), s.r.push_back(radius);
  }
  return s;
}

// Capped cylinders of length 1–2 and radius 0.3–0.8, in random orientations.
Dataset cylinders(bool hit, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), around(-1.0, 1.0);
  Dataset s;
  while (s.o.size() < kPairs) {
    const glm::dvec3 base(around(rng), around(rng), around(rng));
    const glm::dvec3 w = randomUnit(rng);
    const double length = 1.0 + u01(rng), radius = 0.3 + 0.5 * u01(rng);
    const glm::dvec3 top = base + length * w;
    // Aim at a point beside the axis, offset perpendicular to it; then keep the ray only if it
    // passes the axis line at the intended distance's side (checked by the reference test).
    const glm::dvec3 onAxis = base + (0.1 + 0.8 * u01(rng)) * length * w;
    const double offset = radius * (hit ? 0.9 * u01(rng) : 1.2 + 1.8 * u01(rng));
    const glm::dvec3 target = onAxis + offset * randomPerpendicular(w, rng);
    glm::dvec3 o, d;
    aimAt(target, rng, o, d);
    const bool found = rt::intersectCylinder(o, d, base, top, radius, true, 0.0, 1e30).count > 0;
    if (found != hit) continue;
    if (!hit) {
      // A miss that the infinite cylinder already rejects: the ray line stays beyond the radius.
      const glm::dvec3 n = glm::cross(d, w);
      if (glm::length(n) < 1e-6 || std::abs(glm::dot(o - base, n)) / glm::length(n) < 1.1 * radius)
        continue;
    }
    s.o.push_back(o), s.d.push_back(d), s.a.push_back(base), s.b.push_back(top),
        s.r.push_back(radius);
  }
  return s;
}

struct Label {
  std::string primitive, method, precision, kase;
};
std::map<std::string, Label>& labels() {
  static std::map<std::string, Label> m;
  return m;
}

// One test per iteration, cycling through the pairs: test(i) runs it on pair i.
template <class Test>
void cycle(benchmark::State& state, Test test) {
  size_t i = 0;
  for (auto _ : state) {
    auto h = test(i);
    benchmark::DoNotOptimize(h);
    i = (i + 1) & (kPairs - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T, rt::TriangleTest M>
void triangleBench(benchmark::State& state, const Pairs<T>* p) {
  const T tMax = std::numeric_limits<T>::infinity();
  cycle(state, [p, tMax](size_t i) {
    return rt::intersectTriangle<T>(M, p->o[i], p->d[i], p->a[i], p->b[i], p->c[i], T(0), tMax);
  });
}

template <class T, rt::QuadraticForm F>
void sphereBench(benchmark::State& state, const Pairs<T>* p) {
  const T tMax = std::numeric_limits<T>::infinity();
  cycle(state, [p, tMax](size_t i) {
    return rt::intersectSphere<T>(p->o[i], p->d[i], p->a[i], p->r[i], T(0), tMax, F);
  });
}

template <class T, rt::QuadraticForm F>
void cylinderBench(benchmark::State& state, const Pairs<T>* p) {
  const T tMax = std::numeric_limits<T>::infinity();
  cycle(state, [p, tMax](size_t i) {
    return rt::intersectCylinder<T>(p->o[i], p->d[i], p->a[i], p->b[i], p->r[i], true, T(0), tMax,
                                    F);
  });
}

template <class Fn, class P>
void add(const Label& l, Fn fn, const P* pairs) {
  const std::string name = l.primitive + "/" + l.method + "/" + l.precision + "/" + l.kase;
  labels()[name] = l;
  benchmark::RegisterBenchmark(name.c_str(), fn, pairs);
}

template <class T>
void registerPrecision(const char* precision, const Pairs<T>* triHit, const Pairs<T>* triMiss,
                       const Pairs<T>* sphHit, const Pairs<T>* sphMiss, const Pairs<T>* cylHit,
                       const Pairs<T>* cylMiss) {
  using rt::TriangleTest;
  const auto tri = [&](auto fn, TriangleTest m) {
    add({"triangle", rt::triangleTestName(m), precision, "hit"}, fn, triHit);
    add({"triangle", rt::triangleTestName(m), precision, "miss"}, fn, triMiss);
  };
  tri(triangleBench<T, TriangleTest::InsideOutside>, TriangleTest::InsideOutside);
  tri(triangleBench<T, TriangleTest::Barycentric>, TriangleTest::Barycentric);
  tri(triangleBench<T, TriangleTest::Projection>, TriangleTest::Projection);
  tri(triangleBench<T, TriangleTest::MollerTrumbore>, TriangleTest::MollerTrumbore);
  tri(triangleBench<T, TriangleTest::MollerTrumboreEps>, TriangleTest::MollerTrumboreEps);
  tri(triangleBench<T, TriangleTest::Watertight>, TriangleTest::Watertight);
  using rt::QuadraticForm;
  add({"sphere", "stable", precision, "hit"}, sphereBench<T, QuadraticForm::Stable>, sphHit);
  add({"sphere", "stable", precision, "miss"}, sphereBench<T, QuadraticForm::Stable>, sphMiss);
  add({"sphere", "naive", precision, "hit"}, sphereBench<T, QuadraticForm::Naive>, sphHit);
  add({"sphere", "naive", precision, "miss"}, sphereBench<T, QuadraticForm::Naive>, sphMiss);
  add({"cylinder", "stable", precision, "hit"}, cylinderBench<T, QuadraticForm::Stable>, cylHit);
  add({"cylinder", "stable", precision, "miss"}, cylinderBench<T, QuadraticForm::Stable>, cylMiss);
  add({"cylinder", "naive", precision, "hit"}, cylinderBench<T, QuadraticForm::Naive>, cylHit);
  add({"cylinder", "naive", precision, "miss"}, cylinderBench<T, QuadraticForm::Naive>, cylMiss);
}

// The console reporter, also keeping every run's time per test for the CSV.
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, std::vector<double>> nsPerTest;  // by benchmark name, one per repetition

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      // CPU time of the benchmark thread: on a shared machine it leaves out the time other
      // processes held the core (wall time is in the JSON too).
      const double seconds =
          run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      nsPerTest[run.benchmark_name()].push_back(seconds * 1e9);
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

// Takes our own --csv FILE (or --csv=FILE) out of the command line; the rest, in order after the
// program's name, is for Google Benchmark. --help prints ours, then Google Benchmark's.
std::vector<std::string> parseOptions(int argc, char** argv, std::string& csvPath) {
  bench::CommandLine cli(
      "rt_ray_primitive_bench",
      "Nanoseconds per ray-primitive test: the six triangle tests, and the sphere and cylinder "
      "tests in both quadratic forms, in float and double, on hits and misses.");
  cli.app().allow_extras();
  cli.app().set_help_flag();  // --help goes on to Google Benchmark, after ours
  bool help = false;
  cli.app().add_flag("-h,--help", help,
                     "Print this help message, then Google Benchmark's flags, and exit");
  cli.text("--csv", csvPath, "The CSV to write (median, min and max over the repetitions)",
           "FILE.csv");
  cli.app().footer(
      "Every other flag goes to Google Benchmark, e.g. --benchmark_repetitions=5, "
      "--benchmark_out=FILE.json.");
  cli.parse(argc, argv);
  std::vector<std::string> rest = {argv[0]};
  for (std::string& a : cli.app().remaining()) rest.push_back(std::move(a));
  if (help) {
    std::fputs(cli.app().help().c_str(), stdout);
    std::fflush(stdout);
    rest.push_back("--help");
  }
  return rest;
}

}  // namespace

int main(int argc, char** argv) {
  std::string csvPath = RT_SOURCE_DIR "/bench/results/ray_primitive.csv";
  std::vector<std::string> rest = parseOptions(argc, argv, csvPath);
  std::vector<char*> args;
  for (std::string& a : rest) args.push_back(a.data());
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;

  const Dataset dTriHit = triangles(true, 1), dTriMiss = triangles(false, 2);
  const Dataset dSphHit = spheres(true, 3), dSphMiss = spheres(false, 4);
  const Dataset dCylHit = cylinders(true, 5), dCylMiss = cylinders(false, 6);
  const Pairs<float> fTriHit(dTriHit), fTriMiss(dTriMiss), fSphHit(dSphHit), fSphMiss(dSphMiss),
      fCylHit(dCylHit), fCylMiss(dCylMiss);
  const Pairs<double> gTriHit(dTriHit), gTriMiss(dTriMiss), gSphHit(dSphHit), gSphMiss(dSphMiss),
      gCylHit(dCylHit), gCylMiss(dCylMiss);
  registerPrecision<float>("float", &fTriHit, &fTriMiss, &fSphHit, &fSphMiss, &fCylHit, &fCylMiss);
  registerPrecision<double>("double", &gTriHit, &gTriMiss, &gSphHit, &gSphMiss, &gCylHit,
                            &gCylMiss);

  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  try {
    std::ofstream csv = bench::openOutput(csvPath);
    csv << "primitive,method,precision,case,repetitions,ns_per_test,ns_min,ns_max\n";
    for (const auto& [name, times] : reporter.nsPerTest) {
      const auto it = labels().find(name);
      if (it == labels().end() || times.empty()) continue;
      const Label& l = it->second;
      const bench::Summary t = bench::summarize(times);
      char line[256];
      std::snprintf(line, sizeof line, "%s,%s,%s,%s,%zu,%.3f,%.3f,%.3f\n", l.primitive.c_str(),
                    l.method.c_str(), l.precision.c_str(), l.kase.c_str(), times.size(), t.median,
                    t.min, t.max);
      csv << line;
    }
    csv.close();
    if (!csv) throw std::runtime_error("cannot write " + csvPath);
    std::printf("wrote %s\n", csvPath.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_ray_primitive_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
