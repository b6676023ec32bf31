// Study (a) of rt_accuracy_bench: leaks, double hits, errors and speed of every triangle test and
// Embree. Every triangle test in float and double, and Embree default and robust, on the
// configurations of accuracy_geometry.h.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "accuracy.h"
#include "accuracy_geometry.h"
#include "embree_intersector.h"
#include "triangle_tests.h"

namespace accuracy {

namespace {

// A method under test: a triangle test in a precision, or Embree.
struct TriMethod {
  std::string name, precision, label;
  bool embree = false;
  bool robust = false;
  rt::TriangleTest test = rt::TriangleTest::Watertight;
  bool isDouble = false;
};

struct Counts {
  uint64_t rays = 0, leaks = 0, multi = 0;
  double checksum = 0.0;  // keeps the timed loops from being optimised away
  Counts& operator+=(const Counts& o) {
    rays += o.rays;
    leaks += o.leaks;
    multi += o.multi;
    checksum += o.checksum;
    return *this;
  }
};

template <class T, class Fn>
Counts runBatch(const Batch& b, Fn fn) {
  Counts c;
  const int n = b.trisPerConfig;
  for (size_t i = 0; i < b.rays.size(); ++i) {
    const size_t first = size_t(b.rayConfig[i]) * size_t(n) * 3;
    int hits = 0;
    T tSum = 0;
    if constexpr (std::is_same_v<T, float>) {
      const vec3 o = b.rays[i].o, d = b.rays[i].d;
      for (int k = 0; k < n; ++k) {
        const vec3* v = &b.verts[first + size_t(k) * 3];
        const auto h = fn(o, d, v[0], v[1], v[2], 0.0f, kInf);
        hits += h.hit;
        tSum += h.t;
      }
    } else {
      const dvec3 o = b.raysO[i], d = b.raysD[i];
      for (int k = 0; k < n; ++k) {
        const dvec3* v = &b.vertsD[first + size_t(k) * 3];
        const auto h = fn(o, d, v[0], v[1], v[2], 0.0, std::numeric_limits<double>::infinity());
        hits += h.hit;
        tSum += h.t;
      }
    }
    c.leaks += hits == 0;
    c.multi += hits >= 2;
    c.checksum += double(tSum);
  }
  c.rays = b.rays.size();
  return c;
}

template <class T>
Counts runTest(rt::TriangleTest test, const Batch& b) {
  using V = glm::vec<3, T>;
  switch (test) {
    case rt::TriangleTest::InsideOutside:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectInsideOutside<T>(o, d, a, bb, c, t0, t1);
          });
    case rt::TriangleTest::Barycentric:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectBarycentric<T>(o, d, a, bb, c, t0, t1);
          });
    case rt::TriangleTest::Projection:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectProjection<T>(o, d, a, bb, c, t0, t1);
          });
    case rt::TriangleTest::MollerTrumbore:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectMollerTrumbore<T>(o, d, a, bb, c, t0, t1);
          });
    case rt::TriangleTest::MollerTrumboreEps:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectMollerTrumboreEps<T>(o, d, a, bb, c, t0, t1);
          });
    case rt::TriangleTest::Watertight:
      return runBatch<T>(
          b, [](const V& o, const V& d, const V& a, const V& bb, const V& c, T t0, T t1) {
            return rt::intersectWatertight<T>(o, d, a, bb, c, t0, t1);
          });
  }
  return {};
}

// Embree: a leak when the closest hit is not one of the ray's own configuration's triangles.
Counts runEmbree(const rt::EmbreeIntersector& isect, const Batch& b) {
  Counts c;
  const uint32_t n = uint32_t(b.trisPerConfig);
  for (size_t i = 0; i < b.rays.size(); ++i) {
    rt::Ray ray;
    ray.origin = b.rays[i].o;
    ray.direction = b.rays[i].d;
    rt::Hit hit;
    const bool found = isect.intersect(ray, hit);
    const bool own = found && hit.kind == rt::ShapeKind::Triangle && hit.prim / n == b.rayConfig[i];
    c.leaks += !own;
    c.checksum += found ? double(hit.t) : 0.0;
  }
  c.rays = b.rays.size();
  return c;
}

struct EmbreeSet {
  std::vector<rt::Scene> scenes;  // the intersectors keep pointers into these
  std::vector<std::unique_ptr<rt::EmbreeIntersector>> isects;
};

std::unique_ptr<EmbreeSet> buildEmbree(const std::vector<Batch>& batches, bool robust) {
  auto set = std::make_unique<EmbreeSet>();
  set->scenes.reserve(batches.size());
  for (const Batch& b : batches) set->scenes.push_back(sceneOf(b));
  rt::EmbreeOptions opt;
  opt.robust = robust;
  for (const rt::Scene& s : set->scenes)
    set->isects.push_back(std::make_unique<rt::EmbreeIntersector>(s, opt));
  return set;
}

Counts runMethod(const TriMethod& m, const Batch& b, const rt::EmbreeIntersector* isect) {
  if (m.embree) return runEmbree(*isect, b);
  return m.isDouble ? runTest<double>(m.test, b) : runTest<float>(m.test, b);
}

// Hit distances on interior rays: float t per ray (NaN on a miss).
std::vector<double> interiorDistances(const TriMethod& m, const Batch& b,
                                      const rt::EmbreeIntersector* isect) {
  std::vector<double> t(b.rays.size(), std::nan(""));
  for (size_t i = 0; i < b.rays.size(); ++i) {
    const size_t first = size_t(b.rayConfig[i]) * 3;
    if (m.embree) {
      rt::Ray ray;
      ray.origin = b.rays[i].o;
      ray.direction = b.rays[i].d;
      rt::Hit hit;
      if (isect->intersect(ray, hit) && hit.kind == rt::ShapeKind::Triangle &&
          hit.prim == b.rayConfig[i])
        t[i] = double(hit.t);
    } else if (m.isDouble) {
      const auto h = rt::intersectTriangle<double>(m.test, b.raysO[i], b.raysD[i], b.vertsD[first],
                                                   b.vertsD[first + 1], b.vertsD[first + 2], 0.0,
                                                   std::numeric_limits<double>::infinity());
      if (h.hit) t[i] = h.t;
    } else {
      const auto h =
          rt::intersectTriangle<float>(m.test, b.rays[i].o, b.rays[i].d, b.verts[first],
                                       b.verts[first + 1], b.verts[first + 2], 0.0f, kInf);
      if (h.hit) t[i] = double(h.t);
    }
  }
  return t;
}

struct TriResult {
  TriMethod method;
  std::vector<double> nsPerRay;
  // [set][offset]: set 0 edges, 1 fan of 8, 2 fan of 64
  Counts counts[3][4];
  uint64_t interiorRays = 0, interiorMisses = 0;
  double errMedian = 0, errP999 = 0, errMax = 0;
};

const char* kSetNames[3] = {"edge", "vertex8", "vertex64"};

// The batches of the study, generated in this order from one seed: per offset, the edge batches,
// then the fans of 8, then the fans of 64; then the interior batches.
struct TriangleSets {
  std::vector<Batch> sets[3];  // edges, fans of 8, fans of 64 (kSetNames)
  std::vector<Batch> interior;
  int edgeBatchesPerOffset = 0, fanBatchesPerOffset = 0;
  uint64_t notExact = 0;
};

TriangleSets makeTriangleSets(const Options& opt) {
  const auto start = Clock::now();
  std::mt19937_64 rng(20240611);
  TriangleSets t;
  // Per offset: edge batches of 512 quads × 64 rays; fan batches of 512 fans × 16 rays.
  t.edgeBatchesPerOffset = std::max(1, int(std::lround(8 * opt.raysScale)));
  t.fanBatchesPerOffset = std::max(1, int(std::lround(4 * opt.raysScale)));
  for (double off : kOffsets) {
    for (int i = 0; i < t.edgeBatchesPerOffset; ++i)
      t.sets[0].push_back(makeEdgeBatch(rng, off, 64));
    for (int i = 0; i < t.fanBatchesPerOffset; ++i)
      t.sets[1].push_back(makeFanBatch(rng, off, 8, 16));
    for (int i = 0; i < t.fanBatchesPerOffset; ++i)
      t.sets[2].push_back(makeFanBatch(rng, off, 64, 16));
  }
  for (int i = 0; i < std::max(1, int(std::lround(4 * opt.raysScale))); ++i)
    t.interior.push_back(makeInteriorBatch(rng, 16));
  uint64_t edgeRays = 0;
  for (int s = 0; s < 3; ++s)
    for (const Batch& b : t.sets[s])
      t.notExact += b.notExact, edgeRays += s == 0 ? b.rays.size() : 0;
  std::printf(
      "triangles: %llu edge rays generated in %.1f s; %llu rays not exactly through their target\n",
      (unsigned long long)edgeRays, secondsSince(start), (unsigned long long)t.notExact);
  std::fflush(stdout);
  return t;
}

// Every triangle test in float, then in double, then Embree default and robust.
std::vector<TriMethod> triangleMethods() {
  std::vector<TriMethod> methods;
  for (bool dbl : {false, true})
    for (rt::TriangleTest t : rt::kTriangleTests) {
      const std::string prec = dbl ? "double" : "float";
      methods.push_back({rt::triangleTestName(t), prec,
                         std::string(rt::triangleTestName(t)) + " (" + prec + ")", false, false, t,
                         dbl});
    }
  methods.push_back(
      {"embree", "float", "Embree default", true, false, rt::TriangleTest::Watertight, false});
  methods.push_back(
      {"embree-robust", "float", "Embree robust", true, true, rt::TriangleTest::Watertight, false});
  return methods;
}

// One Embree scene per batch, default and robust.
class EmbreeScenes {
 public:
  explicit EmbreeScenes(const TriangleSets& t) {
    const auto start = Clock::now();
    for (int r = 0; r < 2; ++r) {
      for (int s = 0; s < 3; ++s) sets_[r][s] = buildEmbree(t.sets[s], r == 1);
    }
    interior_[0] = buildEmbree(t.interior, false);
    interior_[1] = buildEmbree(t.interior, true);
    std::printf("triangles: %zu Embree scenes built in %.1f s\n",
                2 * (t.sets[0].size() + t.sets[1].size() + t.sets[2].size() + t.interior.size()),
                secondsSince(start));
    std::fflush(stdout);
  }

  // The intersector for batch i of a set (nullptr for a method that is not Embree's).
  const rt::EmbreeIntersector* of(const TriMethod& m, int set, size_t i) const {
    return m.embree ? sets_[m.robust ? 1 : 0][set]->isects[i].get() : nullptr;
  }
  const rt::EmbreeIntersector* interiorOf(const TriMethod& m, size_t i) const {
    return m.embree ? interior_[m.robust ? 1 : 0]->isects[i].get() : nullptr;
  }

 private:
  std::unique_ptr<EmbreeSet> sets_[2][3];
  std::unique_ptr<EmbreeSet> interior_[2];
};

int offsetIndex(double off) {
  return int(std::find(std::begin(kOffsets), std::end(kOffsets), off) - std::begin(kOffsets));
}

// The counting pass (untimed): every method on every set at every offset. Returns the checksum.
double countAll(std::vector<TriResult>& results, const TriangleSets& t,
                const EmbreeScenes& embree) {
  double checksum = 0.0;
  for (TriResult& r : results)
    for (int s = 0; s < 3; ++s)
      for (size_t i = 0; i < t.sets[s].size(); ++i) {
        const Counts c = runMethod(r.method, t.sets[s][i], embree.of(r.method, s, i));
        r.counts[s][offsetIndex(t.sets[s][i].offset)] += c;
        checksum += c.checksum;
      }
  return checksum;
}

// Timed passes over the edge rays, the methods interleaved; adds to the checksum.
void timeEdgeRays(std::vector<TriResult>& results, const TriangleSets& t,
                  const EmbreeScenes& embree, int reps, double& checksum) {
  bench::interleave(
      results, reps,
      [&](TriResult& r) {
        uint64_t rays = 0;
        const auto t0 = Clock::now();
        for (size_t i = 0; i < t.sets[0].size(); ++i) {
          const Counts c = runMethod(r.method, t.sets[0][i], embree.of(r.method, 0, i));
          rays += c.rays;
          checksum += c.checksum;
        }
        r.nsPerRay.push_back(1e9 * secondsSince(t0) / double(rays));
      },
      [&](int rep) {
        std::fprintf(stderr, "\rtriangles: timing repetition %d/%d", rep + 1, reps);
      });
  std::fprintf(stderr, "\n");
}

// Interior hits: each method's hit distance against double watertight on the same float inputs.
void interiorErrors(std::vector<TriResult>& results, const TriangleSets& t,
                    const EmbreeScenes& embree) {
  std::vector<std::vector<double>> ref;
  const TriMethod refMethod{"watertight", "double", "", false, false, rt::TriangleTest::Watertight,
                            true};
  for (const Batch& b : t.interior) ref.push_back(interiorDistances(refMethod, b, nullptr));
  for (TriResult& r : results) {
    std::vector<double> errs;
    for (size_t i = 0; i < t.interior.size(); ++i) {
      const std::vector<double> d =
          interiorDistances(r.method, t.interior[i], embree.interiorOf(r.method, i));
      for (size_t j = 0; j < d.size(); ++j) {
        if (std::isnan(ref[i][j])) continue;  // the reference itself missed: not an ordinary hit
        ++r.interiorRays;
        if (std::isnan(d[j])) {
          ++r.interiorMisses;
          continue;
        }
        errs.push_back(std::abs(d[j] - ref[i][j]) / ref[i][j]);
      }
    }
    r.errMedian = median(errs);
    r.errP999 = quantile(errs, 0.999);
    r.errMax = maxOf(errs);
  }
}

// One method's rows: its leaks per set and offset, and its summary (also printed).
void writeTriangleRows(const TriResult& r, std::FILE* summaryCsv, std::FILE* leakCsv) {
  Counts tot[3];
  for (int s = 0; s < 3; ++s)
    for (int o = 0; o < 4; ++o) {
      tot[s] += r.counts[s][o];
      const Counts& c = r.counts[s][o];
      if (c.rays == 0) continue;
      std::fprintf(leakCsv, "%s,%s,%s,%g,%llu,%llu,%s\n", r.method.name.c_str(),
                   r.method.precision.c_str(), kSetNames[s], kOffsets[o],
                   (unsigned long long)c.rays, (unsigned long long)c.leaks,
                   r.method.embree ? "" : std::to_string(c.multi).c_str());
    }
  const auto multi = [&](int s) {
    return r.method.embree ? std::string() : std::to_string(tot[s].multi);
  };
  std::fprintf(
      summaryCsv,
      "%s,%s,%s,%.4f,%.4f,%.4f,%llu,%llu,%s,%llu,%llu,%s,%llu,%llu,%s,%llu,%llu,%.6g,%.6g,%.6g\n",
      r.method.name.c_str(), r.method.precision.c_str(), r.method.label.c_str(), median(r.nsPerRay),
      minOf(r.nsPerRay), maxOf(r.nsPerRay), (unsigned long long)tot[0].rays,
      (unsigned long long)tot[0].leaks, multi(0).c_str(), (unsigned long long)tot[1].rays,
      (unsigned long long)tot[1].leaks, multi(1).c_str(), (unsigned long long)tot[2].rays,
      (unsigned long long)tot[2].leaks, multi(2).c_str(), (unsigned long long)r.interiorRays,
      (unsigned long long)r.interiorMisses, r.errMedian, r.errP999, r.errMax);
  const auto perM = [&](int s) {
    return 1e6 * double(tot[s].leaks) / double(std::max<uint64_t>(1, tot[s].rays));
  };
  std::printf("%-22s %-6s %9.2f %12.1f %12.1f %12.1f %12.3g %12.3g\n", r.method.name.c_str(),
              r.method.precision.c_str(), median(r.nsPerRay), perM(0), perM(1), perM(2),
              r.errMedian, r.errP999);
}

void writeTriangleCsvs(const std::vector<TriResult>& results, std::FILE* summaryCsv,
                       std::FILE* leakCsv) {
  std::fprintf(
      summaryCsv,
      "method,precision,label,ns_per_ray_median,ns_per_ray_min,ns_per_ray_max,edge_rays,edge_leaks,"
      "edge_double_hits,vertex8_rays,vertex8_leaks,vertex8_multi_hits,vertex64_rays,vertex64_leaks,"
      "vertex64_multi_hits,interior_rays,interior_misses,relerr_t_median,relerr_t_p999,relerr_t_"
      "max\n");
  std::fprintf(leakCsv, "method,precision,set,offset,rays,leaks,double_hits\n");
  std::printf("%-22s %-6s %9s %12s %12s %12s %12s %12s\n", "method", "prec", "ns/ray",
              "edge leak/M", "v8 leak/M", "v64 leak/M", "err median", "err p99.9");
  for (const TriResult& r : results) writeTriangleRows(r, summaryCsv, leakCsv);
}

}  // namespace

void triangleStudy(const Options& opt, std::FILE* summaryCsv, std::FILE* leakCsv,
                   std::string& metaOut) {
  const auto start = Clock::now();
  const TriangleSets t = makeTriangleSets(opt);
  const EmbreeScenes embree(t);
  std::vector<TriResult> results;
  for (const TriMethod& m : triangleMethods()) results.push_back({m, {}, {}, 0, 0, 0, 0, 0});
  double checksum = countAll(results, t, embree);
  timeEdgeRays(results, t, embree, opt.reps, checksum);
  interiorErrors(results, t, embree);
  writeTriangleCsvs(results, summaryCsv, leakCsv);
  char meta[512];
  std::snprintf(meta, sizeof meta,
                "  \"triangles\": {\"edge_rays_per_offset\": %d, \"fan_rays_per_offset\": %d, "
                "\"interior_rays\": %zu,"
                " \"offsets\": [0, 100, 10000, 100000], \"rays_not_exact\": %llu, \"timing\": "
                "\"edge rays, single "
                "thread\", \"checksum\": %.6g, \"seconds\": %.1f},\n",
                t.edgeBatchesPerOffset * kCells * 64, t.fanBatchesPerOffset * kCells * 16,
                t.interior.size() * kCells * 16, (unsigned long long)t.notExact, checksum,
                secondsSince(start));
  metaOut += meta;
}

}  // namespace accuracy
