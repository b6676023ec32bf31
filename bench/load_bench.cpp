// rt_load_bench: what loading a million-triangle mesh and building its BVH cost in rt.
//
// rt's loaders and BVH build against bare Embree and bare tinyobjloader, in time and memory, on one
// and two threads.
//
//   rt_load_bench --data DIR [--name mesh1m] [--reps N] [--out FILE.csv] [--md FILE.md]
//
// DIR holds what rt_gen_mesh wrote: NAME.glb, NAME.obj and NAME.json (a scene naming the OBJ).
//
// Every measurement runs in a child process of its own (this program re-executed with --child), so
// each starts from the same baseline: resident memory is read from /proc/self/status (VmRSS) at
// the child's start, after loading and after the build, and the peak (VmHWM) is reset between the
// phases by writing "5" to /proc/self/clear_refs (Linux ≥ 4.0). Memory figures are those
// differences divided by the triangle count. The runs:
//
//   gltf     rt::loadGltf(NAME.glb), then rt::EmbreeIntersector over the scene (default options:
//            medium build quality, not robust; threads = N, as `rt render --threads N` sets it);
//            also the intersector's memoryBytes()
//   bare     NAME.glb loaded by rt and its triangles copied out, untimed; the copy is the baseline.
//            Timed: rtcNewDevice("threads=N,verbose=0"), one RTC_GEOMETRY_TYPE_TRIANGLE geometry
//            with shared vertex and index buffers (as rt shares its arrays), rtcCommitScene at
//            RTC_BUILD_QUALITY_MEDIUM: the same calls rt's intersector makes, nothing else
//   obj      rt::loadScene(NAME.json): the JSON scene and its OBJ mesh, as `rt render` loads it
//   obj-mesh rt::loadObj(NAME.obj) and rt::removeInvalidTriangles, the mesh part of the above
//   tinyobj  tinyobj::ObjReader::ParseFromFile(NAME.obj), no triangulation: tinyobjloader's parse
//   alone
//
// Threads: every child runs under tbb::global_control(max_allowed_parallelism, N), as `rt render
// --threads N` does; both devices (rt's through EmbreeOptions::threads) get "threads=N". Loading is
// serial in rt; the builds run at N = 1 and 2. Repetitions are interleaved (each round runs every
// configuration once, the starting one rotating), after one discarded warm-up round; medians,
// minima and maxima.
#include <malloc.h>
//
// This file is the parent: it runs the children (load_child.cpp), interleaved, and writes the CSV
// and the markdown.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "bench_report.h"
#include "bench_stats.h"
#include "load_bench.h"

namespace load {

namespace {

using bench::fmt;

struct Options {
  fs::path data;
  std::string name = "mesh1m";
  int reps = 11;
  std::string out = RT_SOURCE_DIR "/bench/results/load.csv";
  std::string md = RT_SOURCE_DIR "/bench/results/load.md";
  std::string child;  // a child's measurement (runChild passes it), or "" in the parent
  int threads = 0;    // a child's thread count
};

Options parseOptions(int argc, char** argv) {
  Options o;
  std::string data;
  bench::CommandLine cli(
      "rt_load_bench",
      "Loading a million-triangle mesh: rt's loaders and BVH build against bare Embree and "
      "tinyobjloader, in time and memory, on one and two threads.");
  cli.text("--data", data, "What rt_gen_mesh wrote: NAME.glb, NAME.obj and NAME.json", "DIR")
      ->required();
  cli.text("--name", o.name, "The files' stem", "NAME");
  cli.integer("--reps", o.reps, 1, 100, "--reps wants an integer from 1 to 100",
              "Rounds after the warm-up");
  cli.text("--out", o.out, "The CSV to write", "FILE.csv");
  cli.text("--md", o.md, "The markdown to write", "FILE.md");
  // What the parent passes its children (this program re-executed); not for the command line.
  cli.text("--child", o.child, "")->group("");
  cli.integer("--threads", o.threads, 1, 100, "--threads wants an integer from 1 to 100", "")
      ->group("");
  cli.parse(argc, argv);
  o.data = data;
  return o;
}

struct Config {
  std::string kind;
  int threads;
  std::map<std::string, std::vector<double>> samples;
};

// Runs this program as a child measuring `kind` and returns its key-value lines.
std::map<std::string, double> runChild(const Options& o, const std::string& kind, int threads) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const std::string threadText = std::to_string(threads), dataText = o.data.string();
  std::vector<std::string> args = {"rt_load_bench", "--child", kind,     "--threads", threadText,
                                   "--data",        dataText,  "--name", o.name};
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the " + kind + " child (" + threadText + " threads) failed");
  std::map<std::string, double> values;
  std::istringstream in(text);
  std::string key;
  double v;
  while (in >> key >> v) values[key] = v;
  return values;
}

// One warm-up round (discarded: page cache, CPU frequency), then o.reps rounds, each running every
// configuration once in a child, the starting one rotating.
void runRounds(const Options& o, std::vector<Config>& configs) {
  bench::forEachRotated(configs, 0, [&](Config& c) { runChild(o, c.kind, c.threads); });
  bench::interleave(
      configs, o.reps,
      [&](Config& c) {
        for (const auto& [k, v] : runChild(o, c.kind, c.threads)) c.samples[k].push_back(v);
      },
      [&](int rep) {
        std::printf("  round %d of %d done\n", rep + 1, o.reps), std::fflush(stdout);
      });
}

// The measurements by run, thread count and figure: medians, ranges and per-triangle figures.
class Results {
 public:
  explicit Results(std::vector<Config>& configs) : configs_(configs) {
    triangles = med("gltf", 2, "triangles");
    vertices = med("gltf", 2, "vertices");
    for (const Config& c : configs_) {
      const auto it = c.samples.find("triangles");
      if (it == c.samples.end() || bench::minOf(it->second) != triangles ||
          bench::maxOf(it->second) != triangles)
        throw std::runtime_error(c.kind + " saw a different triangle count");
    }
    for (Config& c : configs_)
      for (double v : c.samples["peak_reset_ok"]) peakOk = peakOk && v == 1;
  }

  std::vector<double>& samples(const std::string& kind, int threads, const std::string& key) {
    for (Config& c : configs_)
      if (c.kind == kind && c.threads == threads) return c.samples[key];
    throw std::logic_error("no configuration " + kind);
  }
  double med(const std::string& kind, int threads, const std::string& key) {
    return bench::median(samples(kind, threads, key));
  }
  double least(const std::string& kind, int threads, const std::string& key) {
    return bench::minOf(samples(kind, threads, key));
  }
  // "median (min–max)".
  std::string range(const std::string& kind, int threads, const std::string& key,
                    const char* format) {
    const std::vector<double>& v = samples(kind, threads, key);
    return fmt(format, bench::median(v)) + " (" + fmt(format, bench::minOf(v)) + "–" +
           fmt(format, bench::maxOf(v)) + ")";
  }
  // The median in bytes per triangle.
  std::string perTri(const std::string& kind, int threads, const std::string& key) {
    return fmt("%.1f", med(kind, threads, key) / triangles);
  }

  double triangles = 0.0, vertices = 0.0;
  bool peakOk = true;

 private:
  std::vector<Config>& configs_;
};

// The CSV: one row per configuration and figure.
void writeCsv(const Options& o, const std::vector<Config>& configs, double triangles) {
  std::ofstream csv = bench::openOutput(o.out);
  csv << "run,threads,figure,median,min,max,repetitions,per_triangle_median\n";
  for (const Config& c : configs) {
    for (const auto& [key, v] : c.samples) {
      if (key == "triangles" || key == "peak_reset_ok" || key == "rss_base" || key == "warnings" ||
          key == "vertices")
        continue;
      const bool bytes = !key.ends_with("_s");
      const bench::Summary s = bench::summarize(v);
      csv << c.kind << "," << c.threads << "," << key << "," << fmt("%.6g", s.median) << ","
          << fmt("%.6g", s.min) << "," << fmt("%.6g", s.max) << "," << v.size() << ","
          << (bytes ? fmt("%.2f", s.median / triangles) : "") << "\n";
    }
  }
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + o.out);
}

// A table row "| label | cell(1) | cell(2) |": one cell per thread count.
std::string row(const std::string& label, const std::function<std::string(int)>& cell) {
  return "| " + label + " | " + cell(1) + " | " + cell(2) + " |\n";
}

// rt's load and build against bare Embree's build, in seconds and as ratios.
void glbSection(std::ostream& md, Results& r) {
  const auto seconds = [&](const std::string& kind, const std::string& key) {
    return [&r, kind, key](int t) { return r.range(kind, t, key, "%.3f"); };
  };
  const auto ratio = [&](const std::string& rtKey, const std::string& bareKey) {
    return [&r, rtKey, bareKey](int t) {
      return fmt("%.2f", r.med("gltf", t, rtKey) / r.med("bare", t, bareKey));
    };
  };
  md << "## GLB: rt's load and build against a bare Embree build\n\n"
     << "Seconds. Bare Embree: `rtcNewDevice(\"threads=N\")`, one triangle geometry over shared "
        "buffers of the same "
        "triangles, `rtcCommitScene` at medium quality (what rt's intersector calls, without rt's "
        "loader).\n\n"
     << "| | 1 thread | 2 threads |\n|---|---|---|\n"
     << row("rt `loadGltf`", seconds("gltf", "load_s"))
     << row("rt `EmbreeIntersector` build", seconds("gltf", "build_s"))
     << row("rt load + build", seconds("gltf", "load_build_s"))
     << row("bare Embree: device + geometry + commit", seconds("bare", "bare_s"))
     << row("of which `rtcCommitScene`", seconds("bare", "commit_s"))
     << row("**(load + build) / bare** (goal ≤ 1.5)",
            [&](int t) { return "**" + ratio("load_build_s", "bare_s")(t) + "**"; })
     << row("the same ratio from the fastest runs",
            [&](int t) {
              return fmt("%.2f", r.least("gltf", t, "load_build_s") / r.least("bare", t, "bare_s"));
            })
     << row("the same ratio in CPU seconds (all threads; robust to other load, blind to scaling)",
            ratio("load_build_cpu_s", "bare_cpu_s"))
     << row("the same ratio in user CPU seconds (without the kernel's page-fault time)",
            ratio("load_build_user_s", "bare_user_s"))
     << row("build / bare", ratio("build_s", "bare_s"))
     << row("load / bare", ratio("load_s", "bare_s")) << "\n";
}

// Millions of triangles per second of the build at 1 and 2 threads, and where the time goes.
void scalingSection(std::ostream& md, Results& r) {
  const auto speed = [&](const std::string& label, const std::function<double(int)>& seconds) {
    return "| " + label + " | " + fmt("%.2f", r.triangles / seconds(1) * 1e-6) + " | " +
           fmt("%.2f", r.triangles / seconds(2) * 1e-6) + " | " +
           fmt("%.2f", seconds(1) / seconds(2)) + "× |\n";
  };
  const auto cpuPerWall = [&](const std::string& kind, const std::string& cpuKey,
                              const std::string& key, int t) {
    return fmt("%.2f", r.med(kind, t, cpuKey) / r.med(kind, t, key));
  };
  md << "## Thread scaling of the build, 1 → 2 threads\n\n"
     << "| | 1 thread (M triangles/s) | 2 threads (M triangles/s) | speed-up |\n|---|---|---|---|\n"
     << speed("rt `EmbreeIntersector`", [&](int t) { return r.med("gltf", t, "build_s"); })
     << speed("bare `rtcCommitScene`", [&](int t) { return r.med("bare", t, "commit_s"); })
     << speed("rt `EmbreeIntersector`, fastest run",
              [&](int t) { return r.least("gltf", t, "build_s"); })
     << speed("bare `rtcCommitScene`, fastest run",
              [&](int t) { return r.least("bare", t, "commit_s"); })
     << "\n"
     << "CPU seconds per wall second during the build (median; 2.0 would be both threads busy "
        "throughout): rt "
     << cpuPerWall("gltf", "build_cpu_s", "build_s", 1) << " and "
     << cpuPerWall("gltf", "build_cpu_s", "build_s", 2) << ", bare "
     << cpuPerWall("bare", "commit_cpu_s", "commit_s", 1) << " and "
     << cpuPerWall("bare", "commit_cpu_s", "commit_s", 2)
     << " at 1 and 2 threads. Under a load average above the core count, the wall-clock figures "
        "measure the "
        "machine's other work as much as ours; the fastest runs are the least disturbed.\n\n"
     << "Kernel (system) CPU seconds during the build, median (min–max): rt "
     << r.range("gltf", 1, "build_sys_s", "%.3f") << " and "
     << r.range("gltf", 2, "build_sys_s", "%.3f") << ", bare "
     << r.range("bare", 1, "commit_sys_s", "%.3f") << " and "
     << r.range("bare", 2, "commit_sys_s", "%.3f")
     << " at 1 and 2 threads; page faults during the build: rt "
     << fmt("%.0f", r.med("gltf", 1, "build_page_faults")) << ", bare "
     << fmt("%.0f", r.med("bare", 1, "commit_page_faults"))
     << ". Embree asks for transparent huge pages for its BVH memory (madvise), so most of those "
        "faults each zero "
        "a 2 MB page; a build far above its fastest run spends the difference there, in the "
        "kernel, not in Embree's "
        "or rt's code.\n\n";
}

// rt's OBJ loading against tinyobjloader's parse alone.
void objSection(std::ostream& md, Results& r) {
  const auto versusTinyobj = [&](const std::string& kind) {
    return fmt("%.2f", r.med(kind, 2, "load_s") / r.med("tinyobj", 2, "parse_s"));
  };
  md << "## OBJ: rt's load against tinyobjloader's parse\n\n"
     << "Seconds, 2 threads (loading is serial).\n\n"
     << "| | seconds | × tinyobjloader |\n|---|---|---|\n"
     << "| rt `loadScene` (the JSON scene and its OBJ mesh: what `rt render` loads) | "
     << r.range("obj", 2, "load_s", "%.3f") << " | " << versusTinyobj("obj") << " |\n"
     << "| rt `loadObj` + `removeInvalidTriangles` | " << r.range("obj-mesh", 2, "load_s", "%.3f")
     << " | " << versusTinyobj("obj-mesh") << " |\n"
     << "| tinyobjloader `ObjReader::ParseFromFile` alone | "
     << r.range("tinyobj", 2, "parse_s", "%.3f") << " | 1 |\n\n";
}

// Resident memory per triangle held and at the peaks, rt against bare Embree and tinyobjloader.
void memorySection(std::ostream& md, Results& r) {
  const auto perTri = [&](const std::string& kind, const std::string& key) {
    return [&r, kind, key](int t) { return r.perTri(kind, t, key); };
  };
  const auto twoThreads = [&](const std::string& label, const std::string& kind,
                              const std::string& key) {
    return "| " + label + " | | " + r.perTri(kind, 2, key) + " |\n";
  };
  md << "## Memory, bytes per triangle\n\n"
     << "Resident memory (VmRSS) above the process's baseline before loading; peaks from VmHWM, "
        "reset between "
        "the phases"
     << (r.peakOk ? ""
                  : " (**the reset failed in some runs: those peaks are the whole process's**)")
     << ". The mesh's "
     << "own arrays (positions and indices) are "
     << fmt("%.1f", (12.0 * r.vertices + 12.0 * r.triangles) / r.triangles)
     << " bytes per triangle.\n\n"
     << "| | 1 thread | 2 threads |\n|---|---|---|\n"
     << row("rt: held after load (the scene)", perTri("gltf", "held_after_load"))
     << row("**rt: held after load + build** (goal ≤ 100)",
            [&](int t) {
              const std::string v = r.perTri("gltf", t, "held_after_build");
              return t == 2 ? "**" + v + "**" : v;
            })
     << row("rt: the same once `malloc_trim(0)` has returned the allocator's free pages (a "
            "diagnostic)",
            perTri("gltf", "held_after_build_trimmed"))
     << row("rt: peak during `loadGltf`", perTri("gltf", "peak_load"))
     << row("rt: peak during the build", perTri("gltf", "peak_build"))
     << row("rt: Embree `memoryBytes()`", perTri("gltf", "embree_bytes"))
     << row("bare Embree: held after the build (its BVH; the triangles are the baseline)",
            perTri("bare", "held_after_build"))
     << row("bare Embree: peak during the build", perTri("bare", "peak_build"))
     << row("bare Embree: memory monitor", perTri("bare", "embree_bytes"))
     << twoThreads("rt `loadScene` (OBJ): held after load", "obj", "held_after_load")
     << twoThreads("rt `loadScene` (OBJ): peak during load", "obj", "peak_load")
     << twoThreads("tinyobjloader: held after parse", "tinyobj", "held_after_load")
     << twoThreads("tinyobjloader: peak during parse", "tinyobj", "peak_load") << "\n";
}

std::string markdown(const Options& o, Results& r, const std::string& loadBefore, double total) {
  const fs::path glb = o.data / (o.name + ".glb"), obj = o.data / (o.name + ".obj");
  const double ratio2 = r.med("gltf", 2, "load_build_s") / r.med("bare", 2, "bare_s");
  const double held2 = r.med("gltf", 2, "held_after_build") / r.triangles;
  std::ostringstream md;
  md << "# Loading a 1M-triangle mesh\n\n"
     << "Written by `rt_load_bench` (bench/load_bench.cpp) from `rt_gen_mesh`'s closed cube-sphere "
        "of "
     << fmt("%.0f", r.triangles) << " triangles and " << fmt("%.0f", r.vertices)
     << " vertices (GLB " << fmt("%.1f", double(fs::file_size(glb)) / 1e6) << " MB, OBJ "
     << fmt("%.1f", double(fs::file_size(obj)) / 1e6)
     << " MB). Each figure is the median (minimum–maximum) of " << o.reps
     << " interleaved runs, each run a fresh process; " << std::thread::hardware_concurrency()
     << " hardware threads, load average " << loadBefore << " before and " << bench::loadAverage()
     << " after (" << fmt("%.0f", total) << " s in all).\n\n";
  glbSection(md, r);
  scalingSection(md, r);
  objSection(md, r);
  memorySection(md, r);
  md << "Goals at 2 threads: (load + build) / bare = " << fmt("%.2f", ratio2)
     << (ratio2 <= 1.5 ? " (met)" : " (**missed**)") << "; held " << fmt("%.1f", held2)
     << " bytes per triangle" << (held2 <= 100 ? " (met)" : " (**missed**)") << ".\n";
  return md.str();
}

int parentMain(const Options& o) {
  const fs::path glb = o.data / (o.name + ".glb"), obj = o.data / (o.name + ".obj"),
                 json = o.data / (o.name + ".json");
  for (const fs::path& p : {glb, obj, json})
    if (!fs::is_regular_file(p))
      throw std::runtime_error(p.string() + " is missing (run rt_gen_mesh first)");

  std::vector<Config> configs = {{"gltf", 1, {}},   {"gltf", 2, {}}, {"bare", 1, {}},
                                 {"bare", 2, {}},   {"obj", 2, {}},  {"obj-mesh", 2, {}},
                                 {"tinyobj", 2, {}}};
  const std::string loadBefore = bench::loadAverage();
  const auto totalStart = bench::Clock::now();
  std::printf("rt_load_bench: %s, %d repetitions after one warm-up round, %zu configurations\n",
              o.data.c_str(), o.reps, configs.size());
  std::fflush(stdout);
  runRounds(o, configs);
  const double total = bench::secondsSince(totalStart);

  Results results(configs);
  writeCsv(o, configs, results.triangles);
  const std::string md = markdown(o, results, loadBefore, total);
  std::ofstream mdFile(o.md);
  mdFile << md;
  mdFile.close();
  if (!mdFile) throw std::runtime_error("cannot write " + o.md);
  std::fputs(md.c_str(), stdout);
  std::printf("\nwrote %s and %s\n", o.out.c_str(), o.md.c_str());
  return 0;
}

}  // namespace

}  // namespace load

int main(int argc, char** argv) {
  const load::Options o = load::parseOptions(argc, argv);
  try {
    if (!o.child.empty())
      return load::childMain(o.child, o.threads > 0 ? o.threads : 1, o.data, o.name);
    return load::parentMain(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_load_bench: %s\n", e.what());
    return 1;
  }
}
