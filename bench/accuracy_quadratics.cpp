// Study (b) of rt_accuracy_bench: float sphere and cylinder roots against long double as distance
// grows. The near root of rt's tests in the stable form, and the textbook form when
// quadratic_form.h is there, as distance/radius grows from 10 to 1e6.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "accuracy.h"
#include "cylinder_intersect.h"
#include "sphere_intersect.h"

#if __has_include("quadratic_form.h")
#include "quadratic_form.h"
#define RT_BENCH_HAVE_QUADRATIC_FORM 1
#else
#define RT_BENCH_HAVE_QUADRATIC_FORM 0
#endif

namespace accuracy {

namespace {

enum class Form { Stable, Naive };

// The near root of the sphere in long double on the float inputs (stable form; a float product
// is exact in long double, and the 64-bit significand leaves ~1e-19 relative rounding).
long double sphereReference(const vec3& of, const vec3& df, const vec3& cf, float r) {
  long double o[3], d[3], c[3];
  widenL(of, o);
  widenL(df, d);
  widenL(cf, c);
  long double f[3], a = 0, bh = 0;
  for (int i = 0; i < 3; ++i) f[i] = o[i] - c[i];
  for (int i = 0; i < 3; ++i) a += d[i] * d[i], bh -= f[i] * d[i];
  long double ll = 0, ff = 0;
  for (int i = 0; i < 3; ++i) {
    const long double l = f[i] + (bh / a) * d[i];
    ll += l * l;
    ff += f[i] * f[i];
  }
  const long double rr = (long double)r * (long double)r;
  const long double disc = a * (rr - ll);
  if (disc < 0) return std::numeric_limits<long double>::quiet_NaN();
  const long double q = bh + std::copysign(std::sqrt(disc), bh);
  const long double t0 = (ff - rr) / q, t1 = q / a;
  return std::min(t0, t1);
}

// The side's near root of the infinite cylinder through base–top, in long double.
long double cylinderReference(const vec3& of, const vec3& df, const vec3& bf, const vec3& tf,
                              float r) {
  long double o[3], d[3], b[3], t[3];
  widenL(of, o);
  widenL(df, d);
  widenL(bf, b);
  widenL(tf, t);
  long double w[3], len = 0;
  for (int i = 0; i < 3; ++i) w[i] = t[i] - b[i], len += w[i] * w[i];
  len = std::sqrt(len);
  for (int i = 0; i < 3; ++i) w[i] /= len;
  long double g[3], s = 0, da = 0;
  for (int i = 0; i < 3; ++i) g[i] = o[i] - b[i], s += g[i] * w[i], da += d[i] * w[i];
  long double fp[3], dp[3], a = 0, bh = 0, ff = 0;
  for (int i = 0; i < 3; ++i) {
    fp[i] = g[i] - s * w[i];
    dp[i] = d[i] - da * w[i];
  }
  for (int i = 0; i < 3; ++i) a += dp[i] * dp[i], bh -= fp[i] * dp[i], ff += fp[i] * fp[i];
  long double ll = 0;
  for (int i = 0; i < 3; ++i) {
    const long double l = fp[i] + (bh / a) * dp[i];
    ll += l * l;
  }
  const long double rr = (long double)r * (long double)r;
  const long double disc = a * (rr - ll);
  if (disc < 0) return std::numeric_limits<long double>::quiet_NaN();
  const long double q = bh + std::copysign(std::sqrt(disc), bh);
  return std::min((ff - rr) / q, q / a);
}

struct QuadRay {
  vec3 o, d;
  double ref;
};

struct QuadCase {
  std::string shape;
  Form form;
  double ratio;  // distance / radius
  std::vector<QuadRay> rays;
  vec3 centre, base, top;
  float radius = 1.0f;
  std::vector<double> nsPerTest;
  double errMedian = 0, errP999 = 0, errMax = 0;
  uint64_t misses = 0;
};

const char* formName(Form f) { return f == Form::Stable ? "stable" : "naive"; }

// The near root reported (NaN when none) by the float routine.
double nearRoot(const QuadCase& c, const QuadRay& r) {
#if RT_BENCH_HAVE_QUADRATIC_FORM
  const rt::QuadraticForm form =
      c.form == Form::Stable ? rt::QuadraticForm::Stable : rt::QuadraticForm::Naive;
  if (c.shape == "sphere") {
    const auto h = rt::intersectSphere<float>(r.o, r.d, c.centre, c.radius, 0.0f, kInf, form);
    return h.count > 0 ? double(h.t[0]) : std::nan("");
  }
  const auto h =
      rt::intersectCylinder<float>(r.o, r.d, c.base, c.top, c.radius, true, 0.0f, kInf, form);
  return h.count > 0 ? double(h.t[0]) : std::nan("");
#else
  if (c.shape == "sphere") {
    const auto h = rt::intersectSphere<float>(r.o, r.d, c.centre, c.radius, 0.0f, kInf);
    return h.count > 0 ? double(h.t[0]) : std::nan("");
  }
  const auto h = rt::intersectCylinder<float>(r.o, r.d, c.base, c.top, c.radius, true, 0.0f, kInf);
  return h.count > 0 ? double(h.t[0]) : std::nan("");
#endif
}

// Rays from near the origin at shapes distance/radius 10^(e/2) away (e = 2 … 12), each ray's near
// root in long double; every case once per form.
std::vector<QuadCase> makeQuadCases(int raysPerCase) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> sym(-1.0, 1.0);
  const dvec3 u = glm::normalize(dvec3(1.0, 0.6, -0.4));
  const dvec3 v = glm::normalize(glm::cross(u, dvec3(0, 0, 1)));  // the cylinder's axis, ⊥ u
  std::vector<Form> forms = {Form::Stable};
  if (RT_BENCH_HAVE_QUADRATIC_FORM) forms.push_back(Form::Naive);
  std::vector<QuadCase> cases;
  for (int e = 2; e <= 12; ++e) {  // distance/radius 10^(e/2): 1e1 … 1e6
    const double ratio = std::pow(10.0, e / 2.0);
    for (const char* shape : {"sphere", "cylinder"}) {
      QuadCase base;
      base.shape = shape;
      base.ratio = ratio;
      base.radius = 1.0f;
      base.centre = vec3(ratio * u);
      base.base = vec3(dvec3(base.centre) - v);
      base.top = vec3(dvec3(base.centre) + v);
      for (int i = 0; i < raysPerCase; ++i) {
        const vec3 o = vec3(dvec3(sym(rng), sym(rng), sym(rng)));
        dvec3 target;
        if (base.shape == "sphere") {
          dvec3 p;
          do p = dvec3(sym(rng), sym(rng), sym(rng));
          while (glm::length(p) > 1.0);
          target = widen(base.centre) + 0.9 * p;  // inside: impact parameter ≤ 0.9 r
        } else {
          dvec3 p;
          do p = dvec3(sym(rng), 0.0, sym(rng));
          while (p.x * p.x + p.z * p.z > 1.0);
          const dvec3 w2 = glm::cross(u, v);
          target = widen(base.centre) + 0.8 * sym(rng) * v + 0.9 * (p.x * u + p.z * w2);
        }
        const vec3 d = vec3(target - widen(o));
        const long double ref = base.shape == "sphere"
                                    ? sphereReference(o, d, base.centre, base.radius)
                                    : cylinderReference(o, d, base.base, base.top, base.radius);
        if (std::isnan(double(ref))) continue;
        base.rays.push_back({o, d, double(ref)});
      }
      for (Form f : forms) {
        QuadCase c = base;
        c.form = f;
        cases.push_back(std::move(c));
      }
    }
  }
  return cases;
}

// Each case's relative error of the near root against the reference, and its misses.
void rootErrors(std::vector<QuadCase>& cases) {
  for (QuadCase& c : cases) {
    std::vector<double> errs;
    for (const QuadRay& r : c.rays) {
      const double t = nearRoot(c, r);
      if (std::isnan(t)) {
        ++c.misses;
        continue;
      }
      errs.push_back(std::abs(t - r.ref) / r.ref);
    }
    c.errMedian = median(errs);
    c.errP999 = quantile(errs, 0.999);
    c.errMax = maxOf(errs);
  }
}

// Timed passes, the cases interleaved; adds to the checksum.
void timeRoots(std::vector<QuadCase>& cases, int reps, double& checksum) {
  bench::interleave(cases, reps, [&](QuadCase& c) {
    const auto t0 = Clock::now();
    for (const QuadRay& r : c.rays) {
      const double t = nearRoot(c, r);
      checksum += std::isnan(t) ? 0.0 : t;
    }
    c.nsPerTest.push_back(1e9 * secondsSince(t0) / double(c.rays.size()));
  });
}

void writeQuadratics(const std::vector<QuadCase>& cases, std::FILE* csv) {
  std::fprintf(csv,
               "shape,form,distance_over_radius,rays,misses,ns_per_test_median,ns_per_test_min,ns_"
               "per_test_max,"
               "relerr_median,relerr_p999,relerr_max\n");
  std::printf("%-9s %-7s %10s %9s %8s %12s %12s %12s\n", "shape", "form", "dist/r", "ns/test",
              "misses", "err median", "err p99.9", "err max");
  for (const QuadCase& c : cases) {
    std::fprintf(csv, "%s,%s,%g,%zu,%llu,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g\n", c.shape.c_str(),
                 formName(c.form), c.ratio, c.rays.size(), (unsigned long long)c.misses,
                 median(c.nsPerTest), minOf(c.nsPerTest), maxOf(c.nsPerTest), c.errMedian,
                 c.errP999, c.errMax);
    std::printf("%-9s %-7s %10.3g %9.2f %8llu %12.3g %12.3g %12.3g\n", c.shape.c_str(),
                formName(c.form), c.ratio, median(c.nsPerTest), (unsigned long long)c.misses,
                c.errMedian, c.errP999, c.errMax);
  }
}

}  // namespace

void quadraticStudy(const Options& opt, std::FILE* csv, std::string& metaOut) {
  const auto start = Clock::now();
  const int raysPerCase = std::max(1000, int(std::lround(20000 * opt.raysScale)));
  std::vector<QuadCase> cases = makeQuadCases(raysPerCase);
  rootErrors(cases);
  double checksum = 0.0;
  timeRoots(cases, opt.reps, checksum);
  writeQuadratics(cases, csv);
  char meta[512];
  std::snprintf(meta, sizeof meta,
                "  \"quadratics\": {\"rays_per_case\": %d, \"naive_form_available\": %s, "
                "\"reference\": \"long double, "
                "stable form, on the float inputs\", \"checksum\": %.6g, \"seconds\": %.1f},\n",
                raysPerCase, RT_BENCH_HAVE_QUADRATIC_FORM ? "true" : "false", checksum,
                secondsSince(start));
  metaOut += meta;
}

}  // namespace accuracy
