// Writes rt_overhead_bench's CSV and markdown: rt's rates against bare Embree's.
// Per kind, on the render's mix of rays, and by CPU time.
#include "overhead_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "bench_stats.h"

namespace overhead {

namespace {

namespace fs = std::filesystem;
using bench::fmt;
using bench::median;

// The rates of the configurations, per wall second or (cpu) per CPU second.
class Rates {
 public:
  Rates(const std::vector<Config>& configs, const RecordedRays& rays)
      : configs_(configs), rays_(rays) {}

  bool cpu = false;

  const Config* find(const std::string& kind, const std::string& side, const std::string& query,
                     int threads) const {
    for (const Config& c : configs_)
      if (c.kind == kind && c.side == side && c.query == query && c.threads == threads) return &c;
    return nullptr;
  }
  const std::vector<double>& samples(const Config* c) const { return cpu ? c->cpuMrays : c->mrays; }

  double rate(const std::string& kind, const std::string& side, const std::string& query,
              int threads) const {
    const Config* c = find(kind, side, query, threads);
    return c ? median(samples(c)) : std::nan("");
  }

  // rt/bare per repetition: the ratio of the two runs of one repetition (run one after the other,
  // so that both meet the same load on the machine).
  std::vector<double> ratios(const std::string& kind, const std::string& rtQuery,
                             const std::string& bareKind, const std::string& bareQuery,
                             int threads) const {
    const Config* r = find(kind, "rt", rtQuery, threads);
    const Config* b = find(bareKind, "bare", bareQuery, threads);
    std::vector<double> q;
    if (!r || !b) return q;
    for (size_t i = 0; i < samples(r).size(); ++i) q.push_back(samples(r)[i] / samples(b)[i]);
    return q;
  }
  // Their median.
  double ratio(const std::string& kind, const std::string& rtQuery, const std::string& bareKind,
               const std::string& bareQuery, int threads) const {
    return median(ratios(kind, rtQuery, bareKind, bareQuery, threads));
  }

  // Bare Embree on the render's mix: total rays over the sum of per-kind bare times, from the
  // repetition's runs (rep ≥ 0) or from the medians (rep < 0).
  double bareMix(int t, bool packets, int rep) const {
    const auto r = [&](const std::string& kind, const std::string& query) {
      const Config* c = find(kind, "bare", query, t);
      return rep < 0 ? median(samples(c)) : samples(c)[size_t(rep)];
    };
    double seconds = 0.0;  // per 1e6 rays of rate
    // A kind the scene does not trace adds nothing (its rate, 0 rays over 0 s, is NaN).
    const auto add = [&](size_t rays, const std::string& kind, const std::string& query) {
      if (rays > 0) seconds += double(rays) / r(kind, query);
    };
    add(rays_.camera.size(), "camera", packets ? "rtcIntersect16" : "rtcIntersect1 coherent");
    if (packets) {
      add(rays_.shadowCamera.size(), "shadow-camera", "rtcOccluded16");
      add(rays_.shadowSecondary.size(), "shadow-secondary", "rtcOccluded1");
    } else {
      add(rays_.shadow.size(), "shadow", "rtcOccluded1");
    }
    add(rays_.reflection.size(), "reflection", "rtcIntersect1");
    add(rays_.refraction.size(), "refraction", "rtcIntersect1");
    return double(rays_.total()) / seconds;
  }

  // The whole render against the bare mix, repetition by repetition.
  std::vector<double> mixRatios(int t, bool packets) const {
    const Config* render =
        find("all", "rt", packets ? "render packets on" : "render packets off", t);
    std::vector<double> q;
    for (size_t i = 0; i < samples(render).size(); ++i)
      q.push_back(samples(render)[i] / bareMix(t, packets, int(i)));
    return q;
  }

 private:
  const std::vector<Config>& configs_;
  const RecordedRays& rays_;
};

// A row of the per-kind tables: a bare query and the rt query it is set against ("" for none).
struct Row {
  const char* kind;
  size_t rays;
  const char* bareQuery;
  const char* rtQuery;
  const char* rtKind;
};

std::vector<Row> kindRows(const RecordedRays& rays) {
  const size_t nc = rays.camera.size(), ns = rays.shadow.size(), nsc = rays.shadowCamera.size(),
               nss = rays.shadowSecondary.size(), nrl = rays.reflection.size(),
               nrr = rays.refraction.size();
  return {
      {"camera", nc, "rtcIntersect1 coherent", "intersectCoherent packets off", "camera"},
      {"camera", nc, "rtcIntersect1 coherent", "intersect", "camera"},
      {"camera", nc, "rtcIntersect16", "intersectCoherent packets on", "camera"},
      {"camera", nc, "rtcIntersect1 coherent (copy)", "", "camera"},
      {"shadow", ns, "rtcOccluded1", "transmittance", "shadow"},
      {"shadow", ns, "rtcOccluded1 (glass blocks)", "transmittance", "shadow"},
      {"shadow-camera", nsc, "rtcOccluded1", "transmittanceCoherent packets off", "shadow-camera"},
      {"shadow-camera", nsc, "rtcOccluded16", "transmittanceCoherent packets on", "shadow-camera"},
      {"shadow-camera", nsc, "rtcOccluded16 dense", "transmittanceCoherent packets on",
       "shadow-camera"},
      {"shadow-camera", nsc, "rtcOccluded16 (glass blocks)", "transmittanceCoherent packets on",
       "shadow-camera"},
      {"shadow-secondary", nss, "rtcOccluded1", "", "shadow-secondary"},
      {"reflection", nrl, "rtcIntersect1", "intersect", "reflection"},
      {"refraction", nrr, "rtcIntersect1", "intersect", "refraction"},
  };
}

// A table's head: the fixed columns, then `perThread(t)` for each thread count; the rule likewise.
void tableHead(std::ostream& md, const std::vector<int>& threads, const std::string& head,
               const std::function<std::string(int)>& perThread, const std::string& rule,
               const std::string& perThreadRule) {
  md << head;
  for (int t : threads) md << perThread(t);
  md << "\n" << rule;
  for (size_t i = 0; i < threads.size(); ++i) md << perThreadRule;
  md << "\n";
}

std::string rtBareColumns(int t) {
  return " bare " + std::to_string(t) + "t | rt " + std::to_string(t) + "t | rt/bare " +
         std::to_string(t) + "t |";
}

// The median of paired ratios as a percentage, with its bootstrap 95% interval: "83% (81–85)".
std::string percentCI(const std::vector<double>& q) {
  if (q.empty()) return "–";
  const bench::Interval ci = bench::bootstrapMedian(q);
  return fmt("%.0f%%", 100.0 * median(q)) + fmt(" (%.0f", 100.0 * ci.lo) +
         fmt("–%.0f)", 100.0 * ci.hi);
}

void introduction(std::ostream& md, const Options& opt, const ReportContext& context) {
  const rt::Scene& scene = context.scene;
  const RecordedRays& rays = context.rays;
  const RecordingReport& rec = context.rec;
  const rt::RayCounters& rc = rec.renderCounts;
  const size_t nc = rays.camera.size(), ns = rays.shadow.size(), nsc = rays.shadowCamera.size(),
               nss = rays.shadowSecondary.size(), nrl = rays.reflection.size(),
               nrr = rays.refraction.size();
  const size_t packets = context.packets;
  const double fill = context.fill;
  const std::string& loadBefore = context.loadBefore;
  md << "# Overhead against bare Embree: " << fs::path(opt.scene).filename().string() << "\n\n"
     << "Written by `rt_overhead_bench` (bench/overhead_bench.cpp; its header says how every "
        "figure is taken).\n\n"
     << "- Scene: " << fs::path(opt.scene).filename().string() << " at " << scene.image.width << "×"
     << scene.image.height << "; the rays of one render: " << nc << " camera, " << ns << " shadow ("
     << nsc << " from camera hits, in " << rays.shadowBatches.size()
     << " batches of one tile and one light"
     << (rec.batchesFromRender
             ? ", taken from rt::render's transmittanceCoherent calls"
             : ", built from the log (rt::render made no transmittanceCoherent call)")
     << ", cut into " << packets << " packets of 16 lanes holding " << fmt("%.2f", fill)
     << " rays each; " << nss << " from deeper hits), " << nrl << " reflection, " << nrr
     << " refraction; " << rays.total() << " in all.\n"
     << "- Recorded on one thread through WhittedIntegrator::setRayLog, pixel centres tile by tile "
        "(16×16) in 4×4 "
     << "blocks. The log equals the rays the intersector was asked to trace, bit for bit (origin, "
        "direction, tMax: "
     << "1 for shadow rays to point lights, ∞ otherwise) for all " << rec.calls
     << " rays; rt::render on one thread "
     << (rec.renderMatches
             ? "traces the same multiset of rays (per query) and the same counts per kind"
             : "DIFFERS: " + rec.renderMismatch)
     << " (render counters: " << rc.camera << " camera, " << rc.shadow << " shadow, "
     << rc.reflection << " reflection, " << rc.refraction << " refraction).\n"
     << "- Bare closest hit: rtcIntersect1/16 on rt's own RTCScene (nativeScene()), whose "
        "closest-hit callbacks do "
        "not read the context. Bare occlusion: on a copy of the geometry without filters (rt's "
        "occluded callback on translucent analytic shapes, in whitted.json the glass sphere, and "
        "its occlusion filter on translucent meshes cast "
        "the context to rt's private shadow context: a plain context there would crash). The copy "
        "shares the mesh arrays and intersects the spheres with "
        "rt's own routine; its occluded callback computes the roots of every sphere it is offered, "
        "blocks on an opaque "
        "one's and passes over the glass, so it answers blocked/unblocked as rt does, with the "
        "same sphere tests and "
        "without rt's crossing records and transmittance product. Rows marked (glass blocks) use a "
        "second copy where every "
        "surface is opaque: plain any-hit, as a bare Embree user would trace shadows without "
        "translucency. Row "
        "`camera, rtcIntersect1 coherent (copy)` traces the camera rays through the copy, to set "
        "beside rt's scene. Neither bare path sees the scene's planes (whitted.json's floor), "
        "which rt tests beside Embree in double precision: that test is part of rt's overhead.\n"
     << "- Rays are converted from rt::Ray in the bare timed loops too. Rates: medians of "
     << opt.reps << " interleaved repetitions, each run ≥ " << opt.minSeconds
     << " s, a kind's bare and rt runs next to each "
        "other; rt/bare: the median over repetitions of the ratio within a repetition (the "
        "whole-render ratio against "
        "the repetition's bare mix). Machine: "
     << std::thread::hardware_concurrency()
     << " hardware threads; load average before / after: " << loadBefore << " / "
     << bench::loadAverage() << " (shared: compare ratios within this run).\n\n";
}

// The headline: the whole render against the fixed ceiling, both on every ray of one render.
void ceilingTable(std::ostream& md, const Options& opt, Rates& rates,
                  const ReportContext& context) {
  const RenderReplay& replay = context.rays.replay;
  md << "## Whole render against the ceiling\n\n"
     << "The ceiling (bench/overhead_ceiling.h): bare Embree, no shading, replaying every call of "
        "one whole rt::render ("
     << replay.calls.size() << " calls, " << replay.rays.size() << " rays) in the render's own "
     << "order, its " << replay.tileCount()
     << " tiles shared among the threads as rt::render shares them. Its geometry is fixed as rt "
        "traced it at commit 8995596: the ROBUST flag, medium build, tnear FLT_MIN, the spheres as "
        "user geometry running a frozen copy of that commit's sphere routine, the planes tested "
        "beside Embree in double; camera and camera-hit shadow batches as 16-wide packets, the "
        "rest one by one, as that commit traced them (rt now batches each depth's reflected, "
        "refracted and shadow rays into packets too: its gain from that counts as rt's). rt: "
        "rt::render with its defaults (packets on), wall time of the call. "
        "ns per ray: wall time over the rays (at several threads, of all of them together); rt's "
        "own: "
        "rt's minus the ceiling's, paired per repetition. Goal: rt/ceiling ≥ "
     << (opt.scene.find("whitted") != std::string::npos ? "75" : "85") << "%. Medians of "
     << opt.reps
     << " interleaved repetitions; ratios paired per repetition, with bootstrap 95% intervals.\n\n"
     << "| threads | rays | ceiling ns/ray | rt ns/ray | rt's own ns/ray | rt/ceiling | "
        "rt/ceiling by CPU time |\n|---|---|---|---|---|---|---|\n";
  for (int t : opt.threads) {
    const Config* c = rates.find("all", "bare", kCeilingQuery, t);
    const Config* r = rates.find("all", "rt", "render packets on", t);
    if (!c || !r) continue;
    std::vector<double> own;
    for (size_t i = 0; i < r->mrays.size(); ++i)
      own.push_back(1e3 / r->mrays[i] - 1e3 / c->mrays[i]);
    const bench::Interval ownCI = bench::bootstrapMedian(own);
    const auto q = [&](bool cpu) {
      rates.cpu = cpu;
      const std::string s =
          percentCI(rates.ratios("all", "render packets on", "all", kCeilingQuery, t));
      rates.cpu = false;
      return s;
    };
    md << "| " << t << " | " << replay.rays.size() << " | " << fmt("%.1f", 1e3 / median(c->mrays))
       << " | " << fmt("%.1f", 1e3 / median(r->mrays)) << " | " << fmt("%.1f", median(own))
       << fmt(" (%.1f", ownCI.lo) << fmt("–%.1f)", ownCI.hi) << " | " << q(false) << " | "
       << q(true) << " |\n";
    if (r->rays != replay.rays.size())
      md << "| | rt::render traced " << r->rays << " rays, not the replay's | | | | | |\n";
  }
  md << "\n";
}

void perKindTable(std::ostream& md, const Options& opt, const Rates& rates,
                  const std::vector<Row>& rows) {
  md << "## Mrays/s per kind\n\n";
  tableHead(md, opt.threads, "| kind | rays | bare | rt |", rtBareColumns, "|---|---|---|---|",
            "---|---|---|");
  for (const Row& row : rows) {
    if (row.rays == 0) continue;  // a kind the scene does not trace
    md << "| " << row.kind << " | " << row.rays << " | " << row.bareQuery << " | "
       << (*row.rtQuery ? row.rtQuery : "–") << " |";
    for (int t : opt.threads) {
      const double b = rates.rate(row.kind, "bare", row.bareQuery, t);
      const double r = *row.rtQuery ? rates.rate(row.rtKind, "rt", row.rtQuery, t) : std::nan("");
      const std::vector<double> q =
          *row.rtQuery ? rates.ratios(row.rtKind, row.rtQuery, row.kind, row.bareQuery, t)
                       : std::vector<double>{};
      md << ' ' << fmt("%.2f", b) << " | " << (std::isnan(r) ? "–" : fmt("%.2f", r)) << " | "
         << percentCI(q) << " |";
    }
    md << "\n";
  }
}

void wholeRenderTable(std::ostream& md, const Options& opt, const Rates& rates) {
  const std::vector<int>& T = opt.threads;
  md << "\n## Whole render against bare Embree's per-kind rates\n\n"
     << "rt::render's Mrays/s (all its rays, shading included) against bare Embree's throughput on "
        "the same rays "
        "(total rays / Σ per-kind bare time, no shading): the model that preceded the ceiling, "
        "kept "
        "beside it. It leaves out the plane, which rt tests beside Embree, and sums per-kind "
        "rates timed apart.\n\n";
  tableHead(md, T, "| rt | bare mix |", rtBareColumns, "|---|---|", "---|---|---|");
  for (const bool packets : {false, true}) {
    md << "| render packets " << (packets ? "on" : "off") << " | "
       << (packets ? "rtcIntersect16 camera, rtcOccluded16 camera-hit shadow batches, single for "
                     "the rest"
                   : "rtcIntersect1 / rtcOccluded1 for every ray")
       << " |";
    for (int t : T) {
      const double b = rates.bareMix(t, packets, -1);
      const double r =
          rates.rate("all", "rt", packets ? "render packets on" : "render packets off", t);
      md << ' ' << fmt("%.2f", b) << " | " << fmt("%.2f", r) << " | "
         << percentCI(rates.mixRatios(t, packets)) << " |";
    }
    md << "\n";
  }
  md << "\n4×4-block camera packets, rt intersectCoherent (packets on) against bare rtcIntersect16 "
        "(goal ≥ 80%):";
  for (int t : T)
    md << ' ' << t << "t "
       << percentCI(
              rates.ratios("camera", "intersectCoherent packets on", "camera", "rtcIntersect16", t))
       << (t == T.back() ? "." : ";");
}

// The rt/bare ratios again, by CPU time; leaves `rates` per wall second.
void cpuTable(std::ostream& md, const Options& opt, Rates& rates, const std::vector<Row>& rows) {
  const std::vector<int>& T = opt.threads;
  md << "\n\n## The same ratios by CPU time\n\n"
     << "Rays per second of the process's CPU time (all threads; at 2 threads it includes TBB "
        "workers' idle "
        "spinning), which other processes on the machine disturb less than wall time.\n\n";
  tableHead(
      md, T, "| kind | bare | rt |", [](int t) { return " rt/bare " + std::to_string(t) + "t |"; },
      "|---|---|---|", "---|");
  rates.cpu = true;
  for (const Row& row : rows) {
    if (!*row.rtQuery || row.rays == 0) continue;
    md << "| " << row.kind << " | " << row.bareQuery << " | " << row.rtQuery << " |";
    for (int t : T)
      md << ' ' << percentCI(rates.ratios(row.rtKind, row.rtQuery, row.kind, row.bareQuery, t))
         << " |";
    md << "\n";
  }
  for (const bool packets : {false, true}) {
    md << "| all | bare mix, " << (packets ? "packets" : "single") << " | render packets "
       << (packets ? "on" : "off") << " |";
    for (int t : T) md << ' ' << percentCI(rates.mixRatios(t, packets)) << " |";
    md << "\n";
  }
  rates.cpu = false;
}

}  // namespace

void writeCsv(const Options& opt, const std::vector<Config>& configs) {
  std::ofstream csv = bench::openOutput(opt.out);
  csv << "kind,side,query,threads,rays,mrays_median,mrays_min,mrays_max,cpu_mrays_median,passes,"
         "repetitions\n";
  for (const Config& c : configs) {
    const bench::Summary m = bench::summarize(c.mrays);
    csv << c.kind << ',' << c.side << ',' << c.query << ',' << c.threads << ',' << c.rays << ','
        << fmt("%.4g", m.median) << ',' << fmt("%.4g", m.min) << ',' << fmt("%.4g", m.max) << ','
        << fmt("%.4g", median(c.cpuMrays)) << ',' << c.passes << ',' << c.mrays.size() << '\n';
    std::printf("  %-62s %9.2f Mrays/s (min %.2f, max %.2f), %zu rays x %d passes\n",
                c.label().c_str(), m.median, m.min, m.max, c.rays, c.passes);
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + opt.out);
}

double writeMarkdown(const Options& opt, const std::vector<Config>& configs,
                     const ReportContext& context) {
  Rates rates(configs, context.rays);
  const std::vector<Row> rows = kindRows(context.rays);
  std::ostringstream md;
  introduction(md, opt, context);
  ceilingTable(md, opt, rates, context);
  perKindTable(md, opt, rates, rows);
  wholeRenderTable(md, opt, rates);
  cpuTable(md, opt, rates, rows);
  md << "\n## Checks\n\n";
  for (const auto& c : context.checks) md << "- " << c << "\n";
  const double seconds = bench::secondsSince(context.start);
  md << "\nTotal run time " << fmt("%.0f", seconds)
     << " s. Raw figures (median, min, max, passes): " << fs::path(opt.out).filename().string()
     << ".\n";
  std::ofstream mdFile(opt.md);
  mdFile << md.str();
  mdFile.close();
  if (!mdFile) throw std::runtime_error("cannot write " + opt.md);
  return seconds;
}

}  // namespace overhead
