// rt_png_encoding_bench: what PNG's filter and deflate level cost and save on rt's own renders.
//
//   rt_png_encoding_bench [--out FILE.csv] [--reps N] [--data DIR]
//
// Renders whitted.json at 640×480 and 1920×1440 and, where DIR holds it (rt_gen_mesh), the
// million-triangle mesh1m.json at 640×480; encodes each image's 8-bit sRGB rows (rt's
// encodeSrgb8Fast) into memory with libpng under each setting, the chunks rt writes included, and
// times rt's whole PNG writer (the encoding to 8 bits, the deflate and the file) on the same
// images. Repetitions interleaved (bench_stats.h), the first discarded. One CSV row per timed
// encoding: image, setting, rep, seconds, bytes; and beside it a markdown table of medians, each
// setting's time and size against libpng's defaults (every filter tried on every row, level 6),
// paired per repetition with a bootstrap 95% interval.
#include <png.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "bench_cli.h"
#include "bench_report.h"
#include "bench_stats.h"
#include "embree_intersector.h"
#include "image_output.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

struct Setting {
  std::string name;
  int filter;  // PNG_FILTER_* mask, or -1: libpng's default (all five, chosen per row)
  int level;   // zlib's level, or -1: libpng's default (6)
  bool rtWriter = false;
};

struct Image {
  std::string name;
  rt::Framebuffer pixels;
  std::vector<uint8_t> srgb;    // rows of 8-bit RGB, as rt's writer encodes them
  std::vector<png_bytep> rows;  // into srgb
};

void appendBytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}
void noFlush(png_structp) {}

// The image through libpng into memory under `s`, with rt's IHDR and sRGB chunks; its size.
// Only trivially destructible locals: libpng reports errors by longjmp.
size_t encodePng(Image& image, const Setting& s, std::vector<uint8_t>& out) {
  out.clear();
  const int w = image.pixels.width, h = image.pixels.height;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  bool failed = !png || !info;
  if (!failed && setjmp(png_jmpbuf(png))) failed = true;
  if (failed) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng failed");
  }
  png_set_write_fn(png, &out, appendBytes, noFlush);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (s.filter >= 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, s.filter);
  if (s.level >= 0) png_set_compression_level(png, s.level);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  png_write_image(png, image.rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out.size();
}

Image renderImage(const std::string& name, const std::string& path, int width, int height) {
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadScene(path, warnings);
  scene.image.width = width;
  scene.image.height = height;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  rt::EmbreeOptions options;
  options.threads = 2;
  const rt::EmbreeIntersector intersector(scene, options);
  Image image{name, rt::render(scene, intersector).image, {}};
  image.srgb.reserve(image.pixels.pixels.size() * 3);
  for (const rt::Color& c : image.pixels.pixels)
    for (int k = 0; k < 3; ++k) image.srgb.push_back(rt::encodeSrgb8Fast(c[k]));
  for (int y = 0; y < height; ++y)
    image.rows.push_back(image.srgb.data() + size_t(y) * size_t(width) * 3);
  return image;
}

struct Run {
  Image* image;
  const Setting* setting;
};

// The markdown table: per image and setting, the median time and size, and both against libpng's
// defaults on the same repetition.
void writeReport(const std::string& path, const std::vector<Image>& images,
                 const std::vector<Setting>& settings,
                 std::map<std::pair<std::string, std::string>, std::vector<double>>& seconds,
                 std::map<std::pair<std::string, std::string>, size_t>& bytes, int reps) {
  std::ofstream md = bench::openOutput(path);
  md << "# PNG encoding: filter and deflate level\n\n"
     << "Written by `rt_png_encoding_bench` (`make bench`): rt's renders (2 threads) encoded to "
        "PNG "
        "in memory by libpng under each setting, with the chunks rt writes; \"rt's writer\" is "
        "rt's whole PNG output (the encoding to 8 bits, the deflate and the file) on the same "
        "image. Medians of "
     << reps
     << " interleaved repetitions; time and size against libpng's defaults (every filter tried "
        "on every row, deflate level 6), the time paired per repetition with a bootstrap 95% "
        "interval of its median. Load average at the start: "
     << bench::loadAverage() << ".\n\n";
  md << "| image | setting | ms | bytes | time ÷ default | 95% interval | size ÷ default |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const Image& image : images) {
    const std::vector<double>& base = seconds[{image.name, settings[0].name}];
    const size_t baseBytes = bytes[{image.name, settings[0].name}];
    for (const Setting& s : settings) {
      const std::vector<double>& t = seconds[{image.name, s.name}];
      std::vector<double> ratios;
      for (size_t r = 0; r < t.size() && r < base.size(); ++r) ratios.push_back(t[r] / base[r]);
      const bench::Interval interval = bench::bootstrapMedian(ratios);
      const size_t b = bytes[{image.name, s.name}];
      md << "| " << image.name << " | " << s.name << " | "
         << bench::fmt("%.2f", 1e3 * bench::median(t)) << " | " << b << " | "
         << bench::fmt("%.3f", bench::median(ratios)) << " | " << bench::fmt("%.3f", interval.lo)
         << "–" << bench::fmt("%.3f", interval.hi) << " | "
         << bench::fmt("%.3f", double(b) / double(baseBytes)) << " |\n";
    }
  }
}

// rt's writer's files, under the system's temporary directory; removed with everything in it.
struct ScratchDirectory {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("rt_png_encoding_bench_" + std::to_string(getpid()));
  ScratchDirectory() { std::filesystem::create_directories(path); }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

void run(const std::string& out, const std::string& data, int reps) {
  const std::string whitted = std::string(RT_SOURCE_DIR) + "/scenes/whitted.json";
  std::vector<Image> images;
  images.push_back(renderImage("whitted.json 640×480", whitted, 640, 480));
  images.push_back(renderImage("whitted.json 1920×1440", whitted, 1920, 1440));
  const std::string mesh = data + "/mesh1m.json";
  if (std::filesystem::exists(mesh))
    images.push_back(renderImage("mesh1m.json 640×480", mesh, 640, 480));
  else
    std::fprintf(stderr, "rt_png_encoding_bench: %s is absent: mesh1m skipped\n", mesh.c_str());

  const std::vector<Setting> settings = {{"libpng's defaults", -1, -1},
                                         {"every filter, level 4", -1, 4},
                                         {"Sub, level 6", PNG_FILTER_SUB, 6},
                                         {"Sub, level 4", PNG_FILTER_SUB, 4},
                                         {"Sub, level 3", PNG_FILTER_SUB, 3},
                                         {"Sub, level 1", PNG_FILTER_SUB, 1},
                                         {"None, level 4", PNG_FILTER_NONE, 4},
                                         {"Paeth, level 4", PNG_FILTER_PAETH, 4},
                                         {"rt's writer", 0, 0, true}};
  std::vector<Run> runs;
  for (Image& image : images)
    for (const Setting& s : settings) runs.push_back({&image, &s});

  const ScratchDirectory scratch;
  std::ofstream csv = bench::openOutput(out);
  csv << "image,setting,rep,seconds,bytes\n";
  std::map<std::pair<std::string, std::string>, std::vector<double>> seconds;
  std::map<std::pair<std::string, std::string>, size_t> bytes;
  std::vector<uint8_t> buffer;
  int rep = -1;
  bench::interleave(
      runs, reps + 1,
      [&](const Run& r) {
        size_t size = 0;
        const std::filesystem::path file = scratch.path / "image.png";
        if (r.setting->rtWriter) std::filesystem::remove(file);  // rt never overwrites a file
        const auto start = bench::Clock::now();
        if (r.setting->rtWriter)
          rt::writeImage(file, r.image->pixels);
        else
          size = encodePng(*r.image, *r.setting, buffer);
        const double s = bench::secondsSince(start);
        if (r.setting->rtWriter) size = size_t(std::filesystem::file_size(file));
        if (rep < 0) return;
        seconds[{r.image->name, r.setting->name}].push_back(s);
        bytes[{r.image->name, r.setting->name}] = size;
        csv << '"' << r.image->name << "\",\"" << r.setting->name << "\"," << rep << ',' << s << ','
            << size << '\n';
      },
      [&](int) { ++rep; });
  const std::string md = bench::besidePath(out, ".md");
  writeReport(md, images, settings, seconds, bytes, reps);
  std::printf("rt_png_encoding_bench: %s, %s\n", out.c_str(), md.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "bench/results/png_encoding.csv", data = "build/bench-data";
  int reps = 15;
  bench::CommandLine cli("rt_png_encoding_bench",
                         "PNG filters and deflate levels on rt's renders: time and size.");
  cli.text("--out", out, "The CSV to write (the markdown table goes beside it)", "FILE.csv");
  cli.integer("--reps", reps, 1, 100000, "--reps wants a positive integer",
              "Timed repetitions (one more is discarded)");
  cli.text("--data", data, "Where rt_gen_mesh wrote mesh1m.json (skipped when absent)", "DIR");
  cli.parse(argc, argv);
  try {
    run(out, data, reps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_png_encoding_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
